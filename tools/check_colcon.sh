#!/usr/bin/env bash
# Check the colcon workspace ros_ws/ without a ROS installation (for CI).
#
#   tools/check_colcon.sh [VENV_DIR]   (default $LTV_COLCON_VENV, else /tmp/ltv-colcon-venv)
#
# Two checks running at once on one machine (e.g. CI and a developer) should pass
# different venvs: the venv is deleted and re-created when the pins below change.
#
# 1. a throwaway venv (never the project's .venv) with pinned colcon packages
#    from PyPI; re-created only when the pins below change;
# 2. `colcon build` of ros_ws/src, plain and with --symlink-install, into a
#    temporary directory (nothing is written into the repository);
# 3. tests/test_colcon.py with LTV_COLCON pointing to that colcon, run by the
#    project's interpreter (.venv, which has rclpy): the plain build (reused,
#    LTV_COLCON_PREBUILT) and a build up to ltv_nodes, what they
#    installs, and the nodes of `--packages-up-to ltv_nodes` flying a short scenario.
#
# What this cannot check: `ros2 launch` itself (launch/launch_ros are not on
# PyPI), rosdep keys, and a build against /opt/ros/jazzy.  See ros_ws/README.md.
# Takes a few minutes (~10 colcon package builds x 3 plus a short flight); the venv
# is reused while the pins stay the same.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
VENV=${1:-${LTV_COLCON_VENV:-/tmp/ltv-colcon-venv}}
PROJECT_PY=${LTV_PYTHON:-$ROOT/.venv/bin/python}
# The colcon venv uses the project's base interpreter, so that the install tree's
# lib/pythonX.Y/site-packages matches the interpreter that runs the nodes.
if [ -x "$PROJECT_PY" ]; then
    BASE_PY=$("$PROJECT_PY" -c 'import sys; print(sys._base_executable)')
else
    BASE_PY=${PYTHON:-python3}
fi

# colcon-common-extensions and its dependencies as resolved on PyPI, plus the
# setuptools of Ubuntu 24.04 (python3-setuptools 68.1.2), which a native Jazzy build uses.
PINS='setuptools==68.1.2
colcon-common-extensions==0.3.0
colcon-core==0.21.3
colcon-ros==0.5.0
colcon-python-setup-py==0.2.9
colcon-argcomplete==0.3.3
colcon-bash==0.5.0
colcon-cd==0.1.1
colcon-cmake==0.2.30
colcon-defaults==0.2.9
colcon-devtools==0.3.0
colcon-library-path==0.2.1
colcon-metadata==0.3.1
colcon-notification==0.3.3
colcon-output==0.2.15
colcon-package-information==0.4.1
colcon-package-selection==0.2.10
colcon-parallel-executor==0.4.0
colcon-pkg-config==0.1.0
colcon-powershell==0.5.0
colcon-recursive-crawl==0.2.3
colcon-test-result==0.3.8
colcon-zsh==0.5.0
catkin-pkg==1.1.1
argcomplete==3.9.1
coverage==7.18.0
distlib==0.4.5
docutils==0.23.1
empy==4.2.1
iniconfig==2.3.1
notify2==0.3.1
packaging==26.4
pluggy==1.7.0
Pygments==2.21.0
pyparsing==3.3.3
pytest==9.2.0
pytest-cov==7.1.0
pytest-repeat==0.9.4
pytest-rerunfailures==16.7
python-dateutil==4.0.0
PyYAML==6.0.4
tzdata==2026.6'

t0=$SECONDS
if [ ! -x "$VENV/bin/colcon" ] || [ "$(cat "$VENV/.ltv-pins" 2>/dev/null)" != "$PINS" ]; then
    echo "check_colcon: creating $VENV ($BASE_PY)"
    rm -rf "$VENV"
    "$BASE_PY" -m venv "$VENV"
    printf '%s\n' "$PINS" > "$VENV/requirements.txt"
    "$VENV/bin/python" -m pip install -q --disable-pip-version-check --no-deps -r "$VENV/requirements.txt"
    "$VENV/bin/python" -m pip check --disable-pip-version-check
    printf '%s' "$PINS" > "$VENV/.ltv-pins"
fi
COLCON="$VENV/bin/colcon"
echo "check_colcon: $("$VENV/bin/python" -m pip --disable-pip-version-check list 2>/dev/null | grep -E '^colcon-(core|ros) ' | tr -s ' ' | paste -sd, -) ($((SECONDS - t0)) s)"

WORK=$(mktemp -d /tmp/ltv-colcon.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
export COLCON_HOME="$WORK/colcon_home"

"$COLCON" --log-base "$WORK/log" list --base-paths "$ROOT/ros_ws/src"
for variant in plain symlink; do
    flags=()
    [ "$variant" = symlink ] && flags=(--symlink-install)
    (cd "$WORK" && "$COLCON" --log-base "$WORK/log-$variant" build "${flags[@]}" \
        --base-paths "$ROOT/ros_ws/src" \
        --build-base "$WORK/build-$variant" --install-base "$WORK/install-$variant" \
        --event-handlers console_cohesion- summary+ status-) | tee "$WORK/build-$variant.log"
    for exe in ltv_nodes/plant ltv_nodes/sensors ltv_nodes/gnc ltv_nodes/rcs ltv_nodes/recorder ltv/ltv; do
        test -x "$WORK/install-$variant/${exe%/*}/lib/${exe%/*}/${exe#*/}" \
            || { echo "check_colcon: $variant build lacks lib/${exe%/*}/${exe#*/}" >&2; exit 1; }
    done
    test -f "$WORK/install-$variant/ltv_bringup/share/ltv_bringup/launch/sil.launch.py"
    echo "check_colcon: $variant build ok ($((SECONDS - t0)) s)"
done
if [ -n "$(find "$ROOT/ros_ws" -name '*.egg-info' -o -path "$ROOT/ros_ws/build" -o -path "$ROOT/ros_ws/install" -o -path "$ROOT/ros_ws/log")" ]; then
    echo "check_colcon: the build wrote into ros_ws/" >&2
    exit 1
fi

if [ -x "$PROJECT_PY" ]; then
    # the tests reuse the plain build above (LTV_COLCON_PREBUILT) rather than build it again
    (cd "$ROOT" && LTV_COLCON="$COLCON" LTV_COLCON_PREBUILT="$WORK" ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST \
        FASTRTPS_DEFAULT_PROFILES_FILE="$ROOT/src/2_contract/ltv_msgs_py/fastdds_localhost.xml" \
        "$PROJECT_PY" -m pytest -q -p no:cacheprovider tests/test_colcon.py)
else
    echo "check_colcon: no project interpreter at $PROJECT_PY: tests/test_colcon.py not run"
fi
echo "check_colcon: done in $((SECONDS - t0)) s"
