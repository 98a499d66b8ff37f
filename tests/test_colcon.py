"""The colcon workspace ros_ws/ (native ROS 2 Jazzy build of the same packages).

Three levels:

* always: the workspace's static shape -- package.xml (strict XML, format 3,
  ament_python), setup.py/setup.cfg, resource markers, the symlinks to the
  top-level package folders, an acyclic dependency graph, console_scripts that
  resolve to real functions, and the launch file: it parses, names only
  existing executables, and its node set-up (run with stand-in ``launch`` /
  ``launch_ros`` modules, which PyPI does not have) gives every node the
  parameters the nodes declare;
* when colcon is available (``colcon`` on PATH, or ``LTV_COLCON=/path/to/colcon``;
  tools/check_colcon.sh makes a throwaway one): ``colcon build`` of the workspace
  in a temporary directory, and what it installs;
* with it (marker ``ros``): the installed executables, started with the launch
  file's own node list and parameters and the workspace's ``setup.bash``,
  fly a short scenario to touchdown.

A real ``ros2 launch`` needs a native ROS 2 installation; see ros_ws/README.md.
"""
from __future__ import annotations

import ast
import configparser
import importlib
import importlib.util
import os
import shutil
import subprocess
import sys
import types
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
WS_SRC = ROOT / "ros_ws" / "src"
LAUNCH_FILE = WS_SRC / "ltv_bringup" / "launch" / "sil.launch.py"

# package -> console_scripts it must provide (executable -> "module:function")
PACKAGES = {
    "ltv_msgs_py": {},
    "ltv_plant": {"plant": "ltv_nodes.plant:main", "sensors": "ltv_nodes.sensors:main"},
    "ltv_gnc": {"gnc": "ltv_nodes.gnc:main"},
    "ltv_rcs": {"rcs": "ltv_nodes.rcs:main"},
    "ltv": {"recorder": "ltv_nodes.recorder:main", "ltv": "ltv.cli:main"},
    "ltv_bringup": {},
}
PYTHON_PACKAGES = [p for p in PACKAGES if p != "ltv_bringup"]  # each a symlink to ROOT/<pkg>
NODE_SOURCES = ["ltv/ros/base.py", "ltv/ros/recorder.py", "ltv_plant/ros_plant.py"]
ROS_TIME_PARAMETERS = {"use_sim_time"}  # declared by rclpy itself


# --------------------------------------------------------------------------- helpers
def package_xml(pkg: str) -> ET.Element:
    # ElementTree is a strict parser: e.g. "--" inside a comment is an error.  catkin_pkg
    # refuses such a file too, and colcon then silently treats the folder as a plain
    # Python package (no ament index entry, no AMENT_PREFIX_PATH hook).
    return ET.parse(WS_SRC / pkg / "package.xml").getroot()


def exec_depends(pkg: str) -> set[str]:
    return {e.text.strip() for e in package_xml(pkg).iter("exec_depend")}


def console_scripts(pkg: str) -> dict[str, str]:
    """console_scripts of ros_ws/src/<pkg>/setup.py, read from its syntax tree."""
    tree = ast.parse((WS_SRC / pkg / "setup.py").read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == "entry_points":
            eps = ast.literal_eval(node.value)
            out = {}
            for spec in eps.get("console_scripts", []):
                name, _, target = spec.partition("=")
                out[name.strip()] = target.strip()
            return out
    return {}


def declared_parameters() -> set[str]:
    names = set()
    for rel in NODE_SOURCES:
        for node in ast.walk(ast.parse((ROOT / rel).read_text())):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                    and node.func.attr == "declare_parameter" and node.args
                    and isinstance(node.args[0], ast.Constant)):
                names.add(node.args[0].value)
    return names


class _Recorder:
    """Stand-in for a launch action/substitution class: keeps its arguments."""

    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs

    def __getattr__(self, name):
        try:
            return self.kwargs[name]
        except KeyError:
            raise AttributeError(name) from None


def _stub_modules(share_dir: Path) -> dict[str, types.ModuleType]:
    mods = {}

    def mod(name, **attrs):
        m = types.ModuleType(name)
        m.__dict__.update(attrs)
        mods[name] = m
        return m

    kinds = {}
    for name in ("LaunchDescription", "DeclareLaunchArgument", "EmitEvent", "LogInfo", "OpaqueFunction",
                 "RegisterEventHandler", "OnProcessExit", "Shutdown", "Node", "IncludeLaunchDescription",
                 "ExecuteProcess", "SetEnvironmentVariable", "GroupAction", "TimerAction",
                 "LaunchConfiguration", "PythonExpression", "IfCondition", "UnlessCondition"):
        kinds[name] = type(name, (_Recorder,), {})
    mod("launch", LaunchDescription=kinds["LaunchDescription"])
    mod("launch.actions", **{k: kinds[k] for k in ("DeclareLaunchArgument", "EmitEvent", "LogInfo",
                                                    "OpaqueFunction", "RegisterEventHandler", "ExecuteProcess",
                                                    "IncludeLaunchDescription", "SetEnvironmentVariable",
                                                    "GroupAction", "TimerAction")})
    mod("launch.event_handlers", OnProcessExit=kinds["OnProcessExit"])
    mod("launch.events", Shutdown=kinds["Shutdown"])
    mod("launch.substitutions", LaunchConfiguration=kinds["LaunchConfiguration"],
        PythonExpression=kinds["PythonExpression"])
    mod("launch.conditions", IfCondition=kinds["IfCondition"], UnlessCondition=kinds["UnlessCondition"])
    mod("launch_ros")
    mod("launch_ros.actions", Node=kinds["Node"])

    def get_package_share_directory(name):
        assert name == "ltv_bringup", name
        return str(share_dir)

    mod("ament_index_python")
    mod("ament_index_python.packages", get_package_share_directory=get_package_share_directory)
    return mods


def evaluate_launch(monkeypatch, tmp_path: Path, share_dir: Path | None = None, **arguments):
    """Run sil.launch.py's description and node set-up with stand-in launch modules.

    Returns (launch module, declared argument defaults, actions of the set-up)."""
    if share_dir is None:  # what colcon installs: share/ltv_bringup/scenarios/*.yaml
        share_dir = tmp_path / "share"
        (share_dir / "scenarios").mkdir(parents=True, exist_ok=True)
        for f in (ROOT / "scenarios").glob("*.yaml"):
            shutil.copy(f, share_dir / "scenarios" / f.name)
    for name, module in _stub_modules(share_dir).items():
        monkeypatch.setitem(sys.modules, name, module)
    spec = importlib.util.spec_from_file_location("ltv_sil_launch", LAUNCH_FILE)
    launch = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(launch)
    description = launch.generate_launch_description()
    entities = description.args[0]
    defaults = {e.kwargs["name"] if "name" in e.kwargs else e.args[0]: e.kwargs["default_value"]
                for e in entities if type(e).__name__ == "DeclareLaunchArgument"}
    setups = [e for e in entities if type(e).__name__ == "OpaqueFunction"]
    assert len(setups) == 1
    config = dict(defaults)
    config.update({k: str(v) for k, v in arguments.items()})
    context = types.SimpleNamespace(launch_configurations=config)
    monkeypatch.chdir(tmp_path)
    actions = setups[0].kwargs["function"](context)
    return launch, defaults, actions


def node_specs(actions) -> list[tuple[str, str, dict]]:
    out = []
    for a in actions:
        if type(a).__name__ == "Node":
            params = {}
            for p in a.kwargs["parameters"]:
                params.update(p)
            out.append((a.kwargs["package"], a.kwargs["executable"], params))
    return out


# --------------------------------------------------------------------------- static shape
@pytest.mark.parametrize("pkg", list(PACKAGES))
def test_package_is_a_format3_ament_python_package(pkg):
    root = package_xml(pkg)
    assert root.tag == "package" and root.get("format") == "3"
    assert root.findtext("name") == pkg
    assert root.findtext("export/build_type") == "ament_python"
    for field in ("version", "description", "maintainer", "license"):
        assert (root.findtext(field) or "").strip(), field
    assert (WS_SRC / pkg / "resource" / pkg).is_file(), "ament index marker resource/<pkg>"
    cfg = configparser.ConfigParser(interpolation=None)
    cfg.read(WS_SRC / pkg / "setup.cfg")
    assert cfg["develop"]["script_dir"] == f"$base/lib/{pkg}"
    assert cfg["install"]["install_scripts"] == f"$base/lib/{pkg}"
    setup_py = (WS_SRC / pkg / "setup.py").read_text()
    assert f"package_name = '{pkg}'" in setup_py
    assert "'share/ament_index/resource_index/packages', ['resource/' + package_name]" in setup_py


@pytest.mark.parametrize("pkg", PYTHON_PACKAGES)
def test_sources_are_symlinks_to_the_top_level_packages(pkg):
    link = WS_SRC / pkg / pkg
    assert link.is_symlink(), f"{link} must be a symlink, not a copy"
    target = os.readlink(link)
    assert not os.path.isabs(target), "relative, so that the checkout can move"
    assert link.resolve() == (ROOT / pkg).resolve()
    assert (link / "__init__.py").is_file()


def test_bringup_installs_the_repository_scenarios():
    link = WS_SRC / "ltv_bringup" / "scenarios"
    assert link.is_symlink() and not os.path.isabs(os.readlink(link))
    assert link.resolve() == (ROOT / "scenarios").resolve()
    assert (link / "case1.yaml").is_file()


def test_dependency_graph_is_acyclic_and_bringup_depends_on_everything():
    deps = {p: exec_depends(p) & set(PACKAGES) for p in PACKAGES}
    state: dict[str, int] = {}

    def visit(p, path):
        if state.get(p) == 1:
            raise AssertionError(f"dependency cycle: {' -> '.join(path + [p])}")
        if state.get(p) == 2:
            return
        state[p] = 1
        for d in deps[p]:
            visit(d, path + [p])
        state[p] = 2

    for p in PACKAGES:
        visit(p, [])
    assert deps["ltv_bringup"] == set(PACKAGES) - {"ltv_bringup"}
    # ltv imports ltv_plant, ltv_gnc, ltv_rcs (ltv_assembly.build); the reverse import of the nodes
    # (ltv_nodes.runtime) is the one left undeclared, see ros_ws/README.md
    assert {"ltv_msgs_py", "ltv_plant", "ltv_gnc", "ltv_rcs"} <= deps["ltv"]
    for msg_pkg in ("rclpy", "std_msgs", "sensor_msgs", "geometry_msgs", "rosgraph_msgs"):
        assert msg_pkg in exec_depends("ltv_msgs_py")
    assert {"launch", "launch_ros"} <= exec_depends("ltv_bringup")


@pytest.mark.parametrize("pkg", list(PACKAGES))
def test_console_scripts_resolve_to_functions(pkg):
    scripts = console_scripts(pkg)
    assert scripts == PACKAGES[pkg]
    for name, target in scripts.items():
        module, _, func = target.partition(":")
        assert module.split(".")[0] == pkg, f"{name}: {target} is not in package {pkg}"
        assert callable(getattr(importlib.import_module(module), func)), target


def test_launch_file_parses_and_names_existing_executables():
    tree = ast.parse(LAUNCH_FILE.read_text(), filename=str(LAUNCH_FILE))
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in functions
    graph = next(ast.literal_eval(n.value) for n in tree.body
                 if isinstance(n, ast.Assign) and getattr(n.targets[0], "id", None) == "GRAPH_NODES")
    assert [exe for _, exe in graph] == ["recorder", "sensors", "rcs", "gnc", "plant"]
    assert graph[-1] == ("ltv_plant", "plant"), "the plant starts last, as with ltv run"
    for package, executable in graph:
        assert executable in console_scripts(package), f"{package} has no executable {executable}"


def test_launch_setup_gives_the_nodes_their_parameters(monkeypatch, tmp_path):
    launch, defaults, actions = evaluate_launch(monkeypatch, tmp_path)
    assert defaults["scenario"] == "case1" and defaults["mode"] == "lockstep" and defaults["gnc"] == "builtin"
    specs = node_specs(actions)
    assert [(p, e) for p, e, _ in specs] == list(launch.GRAPH_NODES)
    declared = declared_parameters() | ROS_TIME_PARAMETERS
    for package, executable, params in specs:
        assert set(params) <= declared, f"{executable}: undeclared {set(params) - declared}"
        assert Path(params["scenario"]).name == "case1.yaml" and Path(params["scenario"]).is_file()
        assert params["mode"] == "lockstep" and params["use_sim_time"] is True
        assert isinstance(params["seed"], int) and isinstance(params["disperse"], bool)
        assert Path(params["run_dir"]).is_dir() and Path(params["run_dir"]).is_relative_to(tmp_path)
    plant = specs[-1][2]
    assert isinstance(plant["gnc_timeout_s"], float) and isinstance(plant["startup_timeout_s"], float)
    plant_node = [a for a in actions if type(a).__name__ == "Node"][-1]
    handlers = [a.args[0] for a in actions if type(a).__name__ == "RegisterEventHandler"]
    assert any(h.kwargs["target_action"] is plant_node
               and type(h.kwargs["on_exit"][0].kwargs["event"]).__name__ == "Shutdown" for h in handlers), \
        "the launch must end when the plant exits"


def test_launch_setup_external_gnc_and_explicit_scenario(monkeypatch, tmp_path):
    scenario = ROOT / "scenarios" / "case2.yaml"
    _, _, actions = evaluate_launch(monkeypatch, tmp_path, gnc="external", mode="realtime", seed=7,
                                    scenario=scenario, run_dir=tmp_path / "r")
    specs = node_specs(actions)
    assert "gnc" not in [e for _, e, _ in specs]
    for _, _, params in specs:
        assert params["gnc"] == "external" and params["mode"] == "realtime" and params["use_sim_time"] is False
        assert params["seed"] == 7 and params["scenario"] == str(scenario)
        assert params["run_dir"] == str(tmp_path / "r")
    with pytest.raises(RuntimeError, match="scenario"):
        evaluate_launch(monkeypatch, tmp_path, scenario="no_such_case")


# --------------------------------------------------------------------------- colcon build
def colcon_executable() -> str | None:
    return os.environ.get("LTV_COLCON") or shutil.which("colcon")


needs_colcon = pytest.mark.skipif(
    colcon_executable() is None,
    reason="colcon not installed (PyPI: colcon-common-extensions); run tools/check_colcon.sh, "
           "or set LTV_COLCON=/path/to/colcon")


@pytest.fixture(scope="module")
def colcon_install(tmp_path_factory):
    base = tmp_path_factory.mktemp("colcon")
    colcon = colcon_executable()
    env = dict(os.environ, COLCON_HOME=str(base / "colcon_home"))
    listing = subprocess.run([colcon, "--log-base", str(base / "log"), "list", "--base-paths", str(WS_SRC)],
                             cwd=base, env=env, capture_output=True, text=True, timeout=120)
    assert listing.returncode == 0, listing.stderr
    build = subprocess.run(
        [colcon, "--log-base", str(base / "log"), "build", "--base-paths", str(WS_SRC),
         "--build-base", str(base / "build"), "--install-base", str(base / "install"),
         "--event-handlers", "console_direct-"],
        cwd=base, env=env, capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, f"colcon build failed:\n{build.stdout}\n{build.stderr}"
    return types.SimpleNamespace(base=base, install=base / "install", listing=listing.stdout, log=build.stdout)


@needs_colcon
def test_colcon_identifies_every_package_as_ament_python(colcon_install):
    types_ = dict(line.split("\t")[0::2] for line in colcon_install.listing.splitlines() if line.strip())
    assert types_ == {p: "(ros.ament_python)" for p in PACKAGES}


@needs_colcon
def test_colcon_build_installs_executables_index_and_launch(colcon_install):
    inst = colcon_install.install
    assert "6 packages finished" in colcon_install.log
    for pkg, scripts in PACKAGES.items():
        assert (inst / pkg / "share" / "ament_index" / "resource_index" / "packages" / pkg).is_file()
        assert (inst / pkg / "share" / pkg / "package.xml").is_file()
        for exe in scripts:
            assert os.access(inst / pkg / "lib" / pkg / exe, os.X_OK), f"lib/{pkg}/{exe}"
    share = inst / "ltv_bringup" / "share" / "ltv_bringup"
    assert (share / "launch" / "sil.launch.py").is_file()
    assert sorted(p.name for p in (share / "scenarios").iterdir()) == sorted(
        p.name for p in (ROOT / "scenarios").glob("*.yaml"))
    # real copies in the install tree (not links back into the repository)
    site = next((inst / "ltv_msgs_py" / "lib").glob("python3*/site-packages"))
    assert (site / "ltv_msgs_py" / "fastdds_localhost.xml").is_file()
    assert not (site / "ltv_msgs_py").is_symlink()


def sourced_environment(install: Path) -> dict[str, str]:
    """The environment after ``source install/setup.bash`` (as a user would)."""
    out = subprocess.run(["bash", "-c", f"source '{install}/setup.bash' && env -0"], capture_output=True,
                         timeout=60, env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"})
    assert out.returncode == 0, out.stderr
    return dict(item.split("=", 1) for item in out.stdout.decode().split("\0") if "=" in item)


@needs_colcon
def test_installed_packages_import_from_the_install_tree(colcon_install):
    env = sourced_environment(colcon_install.install)
    ament = env["AMENT_PREFIX_PATH"].split(os.pathsep)
    for pkg in PACKAGES:
        assert str(colcon_install.install / pkg) in ament, f"{pkg} missing from AMENT_PREFIX_PATH"
    code = ("import importlib, json, sys; mods = sys.argv[1:]; "
            "print(json.dumps({m: importlib.import_module(m).__file__ for m in mods}))")
    mods = ["ltv_msgs_py.ros", "ltv_nodes.plant", "ltv_nodes.sensors", "ltv_nodes.gnc",
            "ltv_nodes.rcs", "ltv_nodes.recorder", "ltv.cli"]
    out = subprocess.run([sys.executable, "-c", code, *mods], env=env, cwd=colcon_install.base,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    import json

    for mod, path in json.loads(out.stdout).items():
        assert Path(path).is_relative_to(colcon_install.install), f"{mod} imported from {path}"


SHORT_SCENARIO = """\
name: colcon_smoke
description: "vertical hop to 15 m (smoke test of the installed graph)"
mission:
  kind: vertical
  speed_mps: 5.0
  altitude_m: 15.0
  braking_altitude_m: 5.0
sensors:
  enabled: false
"""


@needs_colcon
@pytest.mark.ros
def test_installed_graph_flies_as_the_launch_file_starts_it(colcon_install, monkeypatch, tmp_path):
    """What ``ros2 launch ltv_bringup sil.launch.py`` would start, without ros2 launch: the
    launch file's own node list and parameters, the installed executables (run with this
    interpreter, which has rclpy), the environment of install/setup.bash."""
    import json

    scenario = tmp_path / "short.yaml"
    scenario.write_text(SHORT_SCENARIO)
    share = colcon_install.install / "ltv_bringup" / "share" / "ltv_bringup"
    _, _, actions = evaluate_launch(monkeypatch, tmp_path, share_dir=share, scenario=scenario,
                                    run_dir=tmp_path / "run", startup_timeout_s=60.0)
    specs = node_specs(actions)
    env = sourced_environment(colcon_install.install)
    domain = os.environ.get("LTV_TEST_DOMAIN_ID") or str(131 + os.getpid() % 30)
    env.update(ROS_DOMAIN_ID=domain, ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
               FASTRTPS_DEFAULT_PROFILES_FILE=str(ROOT / "src" / "2_contract" / "ltv_msgs_py" / "fastdds_localhost.xml"))
    run_dir = tmp_path / "run"
    procs = {}
    try:
        for package, executable, params in specs:
            argv = [sys.executable, str(colcon_install.install / package / "lib" / package / executable),
                    "--ros-args"]
            for k, v in params.items():
                argv += ["-p", f"{k}:={str(v).lower() if isinstance(v, bool) else v}"]
            log = open(run_dir / f"{executable}.log", "wb")
            procs[executable] = subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT, cwd=tmp_path)
            log.close()
        assert procs["plant"].wait(timeout=120) == 0, (run_dir / "plant.log").read_text()[-3000:]
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.send_signal(2)  # SIGINT: the nodes flush and write node-<role>.json
        for name, p in procs.items():
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
    plant = json.loads((run_dir / "node-plant.json").read_text())
    assert plant["landed"] and plant["touchdown"] is not None, plant
    assert (run_dir / "run.mcap").stat().st_size > 10_000
    for role in ("recorder", "sensors", "rcs", "gnc"):
        assert (run_dir / f"node-{role}.json").is_file(), role
