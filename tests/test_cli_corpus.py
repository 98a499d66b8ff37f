"""A corpus of bad inputs to the command line (issue 11): every one exits 2, names the field,
prints no traceback, never hangs and leaves no folder behind.

Each case runs ``ltv.cli.main`` in this process (so a traceback is an uncaught exception, and
a hang is caught by an alarm after 5 s of this process's CPU time, or 120 s on the wall clock for a
hang that waits without computing: a loaded machine slows an answer, it does not make it a hang),
in a fresh working folder, with ``--out`` pointing at a
folder that must not exist afterwards.  A few cases also run the real ``ltv`` executable.
"""
from __future__ import annotations

import contextlib
import fcntl
import io
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CASE1 = ROOT / "scenarios" / "case1.yaml"
CASE2 = ROOT / "scenarios" / "case2.yaml"
LTV = ROOT / ".venv" / "bin" / "ltv"
HANG_S = 5  # CPU seconds of this process (signal.ITIMER_PROF)
HANG_WALL_S = 120  # wall-clock seconds: a hang that blocks without computing

LAUGHS = "a: &a ['lol','lol','lol','lol','lol','lol','lol','lol','lol']\n" + "".join(
    f"{c}: &{c} [*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p}]\n" for p, c in zip("abcdefgh", "bcdefghi"))


def _files(d: Path) -> dict[str, Path]:
    """The bad scenario files of the corpus (name -> path)."""
    f = {}

    def put(name, data: bytes | str):
        p = d / name
        p.write_bytes(data if isinstance(data, bytes) else data.encode())
        f[name] = p

    put("binary.yaml", bytes(range(256)) * 4)
    put("latin1.yaml", "name: caf\xe9\nmission:\n  speed_mps: 10\n".encode("latin-1"))
    put("utf16.yaml", "mission:\n  speed_mps: 10\n".encode("utf-16"))
    put("deep_list.yaml", "mission:\n  speed_mps: " + "[" * 5000 + "]" * 5000 + "\n")
    put("deep_map.yaml", "".join("  " * 0 + "{a: " for _ in range(3000)) + "1" + "}" * 3000 + "\n")
    put("laughs_name.yaml", LAUGHS.replace("i: &i", "name: &i"))
    put("laughs_speed.yaml", LAUGHS + "mission:\n  speed_mps: *i\n")
    put("list_top.yaml", "- 1\n- 2\n")
    put("unknown_top.yaml", "mision:\n  speed_mps: 5\n")
    put("unknown_key.yaml", "mission:\n  sped_mps: 5\n")
    put("long_key.yaml", "mission:\n  " + "k" * 1000 + ": 5\n")
    put("string_speed.yaml", "mission:\n  speed_mps: fast\n")
    put("range_speed.yaml", "mission:\n  speed_mps: 400\n")
    put("nan_speed.yaml", "mission:\n  speed_mps: .nan\n")
    put("inf_alt.yaml", "mission:\n  altitude_m: .inf\n")
    put("huge_int.yaml", "mission:\n  altitude_m: " + "9" * 400 + "\n")
    put("vec3_short.yaml", "initial:\n  position_m: [0, 1]\n")
    put("bool_float.yaml", "vehicle:\n  isp_s: true\n")
    put("name_slash.yaml", "name: ../../etc/x\n")
    put("name_long.yaml", "name: " + "n" * 500 + "\n")
    put("name_list.yaml", "name: [1, 2]\n")
    put("desc_huge.yaml", "description: " + "d" * 10000 + "\n")
    put("syntax.yaml", "mission: [1, 2\n")
    put("tabs.yaml", "mission:\n\tspeed_mps: 5\n")
    put("python_tag.yaml", "mission:\n  speed_mps: !!python/object/apply:os.system ['true']\n")
    put("big.yaml", "# " + "x" * (1 << 20) + "\n")
    put("rates_sens.yaml", "rates:\n  sensors_hz: 25\n  gnc_hz: 50\n")
    put("rates_div.yaml", "rates:\n  gnc_hz: 30\n")
    put("propellant.yaml", "vehicle:\n  mass_initial_kg: 50\n  propellant_kg: 60\n")
    put("pwpf.yaml", "rcs:\n  u_on: 0.1\n  u_off: 0.2\n")
    put("braking.yaml", "mission:\n  altitude_m: 10\n  braking_altitude_m: 20\n")
    put("layer.yaml", "environment:\n  turbulence_layer_m: [300, 200]\n")
    put("horizontal.yaml", "mission:\n  kind: horizontal\n  distance_m: 0\n")
    put("seed_neg.yaml", "run:\n  seed: -1\n")
    put("timeout0.yaml", "run:\n  timeout_s: 0\n")
    put("record0.yaml", "run:\n  record_every: 0\n")
    put("section_scalar.yaml", "mission: 5\n")
    put("numeric_key.yaml", "mission:\n  1: 2\n")
    put("kind_bad.yaml", "mission:\n  kind: sideways\n")
    put("recursive.yaml", "mission:\n  speed_mps: &r [*r]\n")
    return f


def _cases(d: Path, f: dict[str, Path]) -> list[tuple[str, list[str], str, dict]]:
    """(id, argv, a word the message must contain, extra environment)."""
    out = str(d / "out")
    run = lambda scen, *a: ["run", str(scen), "--engine", "inprocess", "--quiet", "--out", out, *a]  # noqa: E731
    c = [
        ("binary", run(f["binary.yaml"]), "binary", {}),
        ("latin1", run(f["latin1.yaml"]), "UTF-8", {}),
        ("utf16", run(f["utf16.yaml"]), "UTF-16", {}),
        ("deep-list", run(f["deep_list.yaml"]), "nested", {}),
        ("deep-map", run(f["deep_map.yaml"]), "nested", {}),
        ("laughs-name", run(f["laughs_name.yaml"]), "aliases", {}),
        ("laughs-speed", run(f["laughs_speed.yaml"]), "aliases", {}),
        ("fifo", run(d / "fifo.yaml"), "fifo.yaml", {}),
        ("folder", run(d), "no such scenario file", {}),
        ("missing", run(d / "nope.yaml"), "nope.yaml", {}),
        ("empty-path", run(""), "no such scenario file", {}),
        ("list-top", run(f["list_top.yaml"]), "mapping", {}),
        ("unknown-top", run(f["unknown_top.yaml"]), "mision", {}),
        ("unknown-key", run(f["unknown_key.yaml"]), "mission.sped_mps", {}),
        ("long-key", run(f["long_key.yaml"]), "unknown key", {}),
        ("string-speed", run(f["string_speed.yaml"]), "mission.speed_mps", {}),
        ("range-speed", run(f["range_speed.yaml"]), "mission.speed_mps", {}),
        ("nan-speed", run(f["nan_speed.yaml"]), "mission.speed_mps", {}),
        ("inf-alt", run(f["inf_alt.yaml"]), "mission.altitude_m", {}),
        ("huge-int", run(f["huge_int.yaml"]), "mission.altitude_m", {}),
        ("vec3-short", run(f["vec3_short.yaml"]), "initial.position_m", {}),
        ("bool-float", run(f["bool_float.yaml"]), "vehicle.isp_s", {}),
        ("name-slash", run(f["name_slash.yaml"]), "name", {}),
        ("name-long", run(f["name_long.yaml"]), "name", {}),
        ("name-list", run(f["name_list.yaml"]), "name", {}),
        ("desc-huge", run(f["desc_huge.yaml"]), "description", {}),
        ("syntax", run(f["syntax.yaml"]), "not valid YAML", {}),
        ("tabs", run(f["tabs.yaml"]), "not valid YAML", {}),
        ("python-tag", run(f["python_tag.yaml"]), "python/object", {}),
        ("big-file", run(f["big.yaml"]), "bytes", {}),
        ("rates-sensors", run(f["rates_sens.yaml"]), "rates.sensors_hz", {}),
        ("rates-divide", run(f["rates_div.yaml"]), "rates.gnc_hz", {}),
        ("propellant", run(f["propellant.yaml"]), "vehicle.propellant_kg", {}),
        ("pwpf", run(f["pwpf.yaml"]), "rcs.u_off", {}),
        ("braking", run(f["braking.yaml"]), "mission.braking_altitude_m", {}),
        ("layer", run(f["layer.yaml"]), "environment.turbulence_layer_m", {}),
        ("horizontal", run(f["horizontal.yaml"]), "mission.distance_m", {}),
        ("seed-neg", run(f["seed_neg.yaml"]), "run.seed", {}),
        ("timeout0", run(f["timeout0.yaml"]), "run.timeout_s", {}),
        ("record0", run(f["record0.yaml"]), "run.record_every", {}),
        ("section-scalar", run(f["section_scalar.yaml"]), "mission", {}),
        ("numeric-key", run(f["numeric_key.yaml"]), "mission.1", {}),
        ("kind-bad", run(f["kind_bad.yaml"]), "mission.kind", {}),
        ("recursive", run(f["recursive.yaml"]), "mission.speed_mps", {}),
        # --set
        ("set-open-list", run(CASE1, "--set", "x=[1,2"), "--set", {}),
        ("set-open-map", run(CASE1, "--set", "x={"), "--set", {}),
        ("set-python-name", run(CASE1, "--set", "x=!!python/name:os.system"), "--set", {}),
        ("set-section-python", run(CASE1, "--set", "mission.speed_mps=!!python/name:os.system"), "mission.speed_mps", {}),
        ("set-no-equals", run(CASE1, "--set", "mission.speed_mps"), "section.key=value", {}),
        ("set-no-key", run(CASE1, "--set", "=5"), "section.key=value", {}),
        ("set-no-section", run(CASE1, "--set", ".speed_mps=5"), "section.key=value", {}),
        ("set-empty-key", run(CASE1, "--set", "mission.=5"), "section.key=value", {}),
        ("set-word", run(CASE1, "--set", "mission.speed_mps=abc"), "mission.speed_mps", {}),
        ("set-overflow", run(CASE1, "--set", "mission.speed_mps=1e999"), "mission.speed_mps", {}),
        ("set-nan", run(CASE1, "--set", "mission.speed_mps=.nan"), "mission.speed_mps", {}),
        ("set-nested-list", run(CASE1, "--set", "mission.speed_mps=[[1]]"), "mission.speed_mps", {}),
        ("set-map", run(CASE1, "--set", "mission.speed_mps={a: 1}"), "mission.speed_mps", {}),
        ("set-unknown-key", run(CASE1, "--set", "mission.nosuch=1"), "mission.nosuch", {}),
        ("set-unknown-section", run(CASE1, "--set", "nosuch.key=1"), "nosuch", {}),
        ("set-recursive", run(CASE1, "--set", "mission.speed_mps=&a [*a]"), "mission.speed_mps", {}),
        ("set-laughs", run(CASE1, "--set", "mission.speed_mps=" + LAUGHS.replace("\n", " ")), "--set", {}),
        ("set-rates", run(CASE1, "--set", "rates.sensors_hz=25"), "rates.sensors_hz", {}),
        ("set-seed", run(CASE1, "--set", "run.seed=-1"), "run.seed", {}),
        ("set-huge", run(CASE1, "--set", "mission.speed_mps=" + "1" * 20000), "--set", {}),
        # options of run
        ("gnc-timeout-neg", run(CASE1, "--gnc-timeout", "-1"), "--gnc-timeout", {}),
        ("gnc-timeout-zero", run(CASE1, "--gnc-timeout", "0"), "--gnc-timeout", {}),
        ("gnc-timeout-nan", run(CASE1, "--gnc-timeout", "nan"), "--gnc-timeout", {}),
        ("gnc-timeout-inf", run(CASE1, "--gnc-timeout", "inf"), "--gnc-timeout", {}),
        ("gnc-timeout-word", run(CASE1, "--gnc-timeout", "abc"), "--gnc-timeout", {}),
        ("gnc-wait-neg", run(CASE1, "--gnc-wait", "-5"), "--gnc-wait", {}),
        ("gnc-wait-nan", run(CASE1, "--gnc-wait", "nan"), "--gnc-wait", {}),
        ("seed-neg-opt", run(CASE1, "--seed", "-1"), "--seed", {}),
        ("seed-huge", run(CASE1, "--seed", str(2 ** 63)), "--seed", {}),
        ("seed-word", run(CASE1, "--seed", "abc"), "--seed", {}),
        ("engine", run(CASE1, "--engine", "warp"), "--engine", {}),
        ("mode", ["run", str(CASE1), "--mode", "fast", "--out", out], "--mode", {}),
        ("out-file", ["run", str(CASE1), "--engine", "inprocess", "--out", str(d / "afile")], "--out", {}),
        ("out-under-file", ["run", str(CASE1), "--engine", "inprocess", "--out", str(d / "afile" / "x")], "--out", {}),
        ("out-proc", ["run", str(CASE1), "--engine", "inprocess", "--out", "/proc/ltv-run"], "--out", {}),
        ("assert-number", run(CASE1, "--assert", "landing_error_m<=abc"), "--assert", {}),
        ("assert-path", run(CASE1, "--assert", "nosuch<=1"), "nosuch", {}),
        ("assert-op", run(CASE1, "--assert", "landing_error_m=<1"), "--assert", {}),
        ("external-inprocess", run(CASE1, "--gnc", "external"), "--engine ros", {}),
        ("unclipped-ros", ["run", str(CASE1), "--engine", "ros", "--quiet", "--out", out, "--set",
                           "actuators.throttle_lag=unclipped"], "actuators.throttle_lag", {}),
        ("lock-dir-file", ["run", str(CASE1), "--quiet", "--out", out], "lock folder",
         {"LTV_LOCK_DIR": str(d / "afile")}),
        # replay
        ("replay-rate-neg", ["replay", str(d / "run.mcap"), "--ros", "--rate", "-1"], "--rate", {}),
        ("replay-rate-nan", ["replay", str(d / "run.mcap"), "--ros", "--rate", "nan"], "--rate", {}),
        ("replay-tolerance-neg", ["replay", str(d / "run.mcap"), "--gnc-check", "--tolerance", "-1"], "--tolerance", {}),
        ("replay-tolerance-nan", ["replay", str(d / "run.mcap"), "--gnc-check", "--tolerance", "nan"], "--tolerance", {}),
        ("replay-tick-timeout", ["replay", str(d / "run.mcap"), "--gnc-check", "--tick-timeout", "0"], "--tick-timeout",
         {}),
        ("replay-wait-subs", ["replay", str(d / "run.mcap"), "--ros", "--wait-subscribers", "-1"], "--wait-subscribers",
         {}),
        ("replay-missing", ["replay", str(d / "none.mcap"), "--ros"], "none.mcap", {}),
        ("replay-not-mcap", ["replay", str(f["syntax.yaml"]), "--ros"], "syntax.yaml", {}),
        ("replay-json-mcap", ["replay", str(d / "json.mcap"), "--ros"], "json.mcap", {}),
        ("replay-no-action", ["replay", str(d / "run.mcap")], "--ros", {}),
        # mc
        ("mc-runs-zero", ["mc", str(CASE1), "--runs", "0", "--out", out], "--runs", {}),
        ("mc-runs-neg", ["mc", str(CASE1), "--runs", "-5", "--out", out], "--runs", {}),
        ("mc-seed-neg", ["mc", str(CASE1), "--runs", "2", "--seed", "-1", "--out", out], "--seed", {}),
        ("mc-workers", ["mc", str(CASE1), "--runs", "2", "--workers", "0", "--out", out], "--workers", {}),
        ("mc-batch", ["mc", str(CASE1), "--runs", "2", "--batch-size", "0", "--out", out], "--batch-size", {}),
        ("mc-only", ["mc", str(CASE1), "--runs", "2", "--only", "5", "--out", out], "--only", {}),
        ("mc-out-file", ["mc", str(CASE1), "--runs", "2", "--out", str(d / "afile")], "--out", {}),
        ("mc-scenario", ["mc", str(f["laughs_speed.yaml"]), "--runs", "2", "--out", out], "aliases", {}),
        ("mc-set", ["mc", str(CASE1), "--runs", "2", "--set", "x={", "--out", out], "--set", {}),
        ("mc-unclipped-ros", ["mc", str(CASE1), "--runs", "2", "--engine", "ros", "--set",
                              "actuators.throttle_lag=unclipped", "--out", out], "actuators.throttle_lag", {}),
        ("mc-unclipped-only", ["mc", str(CASE1), "--runs", "2", "--only", "1", "--set",
                               "actuators.throttle_lag=unclipped", "--out", out], "actuators.throttle_lag", {}),
        ("mc-assert", ["mc", str(CASE1), "--runs", "2", "--assert", "X.std<=", "--out", out], "--assert", {}),
        # envelope
        ("env-speeds-word", ["envelope", str(CASE1), "--speeds", "abc", "--out", out], "--speeds", {}),
        ("env-speeds-huge", ["envelope", str(CASE1), "--speeds", "1:40:1e-9", "--out", out], "--speeds", {}),
        ("env-speeds-nan", ["envelope", str(CASE1), "--speeds", "nan", "--out", out], "--speeds", {}),
        ("env-speeds-range", ["envelope", str(CASE1), "--speeds", "100", "--out", out], "--speeds", {}),
        ("env-candidates", ["envelope", str(CASE1), "--candidates", "1", "--out", out], "--candidates", {}),
        ("env-rounds", ["envelope", str(CASE1), "--rounds", "0", "--out", out], "--rounds", {}),
        ("env-braking-nan", ["envelope", str(CASE1), "--braking", "decel:nan", "--out", out], "--braking", {}),
        ("env-braking-word", ["envelope", str(CASE1), "--braking", "soft", "--out", out], "--braking", {}),
        ("env-altitudes", ["envelope", str(CASE2), "--altitudes", "1:2:0", "--out", out], "--altitudes", {}),
        ("env-workers", ["envelope", str(CASE1), "--workers", "0", "--out", out], "--workers", {}),
        ("env-out-file", ["envelope", str(CASE1), "--speeds", "10", "--out", str(d / "afile")], "--out", {}),
    ]
    return c


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    d = tmp_path_factory.mktemp("corpus")
    f = _files(d)
    os.mkfifo(d / "fifo.yaml")
    (d / "afile").write_text("not a folder\n")
    (d / "run.mcap").write_bytes(b"")  # the option checks come before the recording is read
    from mcap.writer import Writer

    with open(d / "json.mcap", "wb") as fh:  # a valid MCAP, but JSON, not a ROS 2 recording
        w = Writer(fh)
        w.start()
        schema = w.register_schema("x", "jsonschema", b"{}")
        ch = w.register_channel("/ltv/truth/state", "json", schema)
        w.add_message(ch, log_time=0, data=b"{}", publish_time=0)
        w.finish()
    return d, _cases(d, f)


def test_corpus_is_large_enough(corpus):
    _, cases = corpus
    assert len(cases) >= 80
    assert len({c[0] for c in cases}) == len(cases)


class _Hang(Exception):
    pass


def _run_cli(argv, cwd: Path, env: dict, monkeypatch) -> tuple[int, str]:
    from ltv.cli import main

    for k, v in env.items():
        monkeypatch.setenv(k, v)
    monkeypatch.chdir(cwd)
    buf = io.StringIO()

    def alarm(signum, frame):  # noqa: ARG001
        clock = "CPU" if signum == signal.SIGPROF else "wall-clock"
        raise _Hang(f"no answer within {HANG_S if signum == signal.SIGPROF else HANG_WALL_S} {clock} s")

    old_wall = signal.signal(signal.SIGALRM, alarm)
    old_cpu = signal.signal(signal.SIGPROF, alarm)
    signal.setitimer(signal.ITIMER_PROF, HANG_S)
    signal.alarm(HANG_WALL_S)
    try:
        with contextlib.redirect_stderr(buf), contextlib.redirect_stdout(buf):
            try:
                code = main(argv)
            except SystemExit as exc:  # argparse
                code = exc.code
    finally:
        signal.alarm(0)
        signal.setitimer(signal.ITIMER_PROF, 0)
        signal.signal(signal.SIGALRM, old_wall)
        signal.signal(signal.SIGPROF, old_cpu)
    return code, buf.getvalue()


def test_the_hang_alarm_catches_a_command_that_computes_forever(tmp_path, monkeypatch):
    import ltv.cli

    def spin(argv):  # noqa: ARG001
        while True:
            pass

    monkeypatch.setattr(ltv.cli, "main", spin)
    with pytest.raises(_Hang, match="CPU"):
        _run_cli(["run"], tmp_path, {}, monkeypatch)


class _AnyFile(dict):
    def __missing__(self, key):
        return Path("/corpus") / key


NAMES = [c[0] for c in _cases(Path("/corpus"), _AnyFile())]


@pytest.mark.parametrize("name", NAMES)
def test_bad_input_exits_2_names_the_field_and_leaves_nothing(corpus, name, tmp_path, monkeypatch):
    d, cases = corpus
    _, argv, field, env = next(c for c in cases if c[0] == name)
    code, text = _run_cli(argv, tmp_path, env, monkeypatch)
    assert code == 2, (name, code, text[-600:])
    assert "Traceback" not in text, (name, text)
    assert field in text, (name, field, text[-600:])
    for line in text.splitlines():  # short excerpts: no line carries a whole huge value
        assert len(line) < 800, (name, line[:200])
    assert not (d / "out").exists(), name
    assert not (tmp_path / "runs").exists(), name
    leftovers = [p.name for p in tmp_path.iterdir()]
    assert leftovers == [], (name, leftovers)


def test_exhausted_domain_lease_exits_2_without_a_run_folder(tmp_path):
    """Every ROS_DOMAIN_ID of the lease held (by this test): ``ltv run`` exits 2, leaves no run folder."""
    from ltv_engines.orchestrator import DOMAIN_RANGE

    locks = tmp_path / "locks"
    locks.mkdir(mode=0o700)
    held = []
    for domain in range(*DOMAIN_RANGE):
        fh = open(locks / f"{domain}.lock", "w")
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        held.append(fh)
    try:
        env = {**os.environ, "LTV_LOCK_DIR": str(locks)}
        p = subprocess.run([str(LTV), "run", str(CASE1), "--quiet", "--out", str(tmp_path / "out")], env=env,
                           capture_output=True, text=True, timeout=60, cwd=tmp_path)
    finally:
        for fh in held:
            fh.close()
    assert p.returncode == 2, p.stderr
    assert "ROS_DOMAIN_ID" in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "out").exists() and not (tmp_path / "runs").exists()


def test_lock_folder_is_per_user_and_private(tmp_path, monkeypatch):
    from ltv_engines.orchestrator import DomainLease, lock_dir

    monkeypatch.delenv("LTV_LOCK_DIR", raising=False)
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(tmp_path))
    path = lock_dir()
    assert path == tmp_path / "ltv-domains"
    assert (os.stat(path).st_mode & 0o777) == 0o700
    lease = DomainLease()
    try:
        assert (path / f"{lease.domain}.lock").exists()
    finally:
        lease.release()


@pytest.mark.parametrize("argv,field", [
    (["run", "BINARY", "--engine", "inprocess"], "binary"),
    (["run", str(CASE1), "--engine", "inprocess", "--set", "x=[1,2"], "--set"),
    (["replay", "NOWHERE.mcap", "--ros", "--rate", "nan"], "--rate"),
])
def test_real_executable_exits_2(argv, field, tmp_path):
    (tmp_path / "b.yaml").write_bytes(bytes(range(256)))
    argv = [str(tmp_path / "b.yaml") if a == "BINARY" else a for a in argv]
    extra = ["--out", str(tmp_path / "o")] if argv[0] == "run" else []
    p = subprocess.run([str(LTV), *argv, *extra], capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert field in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "o").exists()
