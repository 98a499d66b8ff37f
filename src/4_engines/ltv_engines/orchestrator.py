"""Orchestrator of the ROS 2 engine: one process per node, a fresh domain, a clean stop.

``run_graph`` starts the recorder, the sensors/wind node, the GNC (built-in,
none for ``gnc='external'``, or a user command), the RCS driver and the plant,
each as its own process with its own log under ``RUN_DIR/logs/``, on a
ROS_DOMAIN_ID that no other run on this machine holds, with localhost-only
discovery and the project's Fast DDS profile (shared memory + UDPv4 on
127.0.0.1).  The plant waits for the graph by discovery; the orchestrator
watches the processes, shows progress, and stops everything in order (the
plant finishes, the other nodes flush, the recorder drains and closes
``run.mcap``).  If a node dies the run stops, the recording is closed and the
summary names the node.
"""
from __future__ import annotations

import fcntl
import json
import os
import random
import shlex
import signal
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from ltv_assembly.names import GncSource, RunMode
from ltv_assembly.scenario import ScenarioError
from ltv_msgs_py import contract

FASTDDS_PROFILE = Path(contract.__file__).with_name("fastdds_localhost.xml")

NODE_MODULES = {
    "recorder": "ltv_nodes.recorder",
    "sensors": "ltv_nodes.sensors",
    "gnc": "ltv_nodes.gnc",
    "rcs": "ltv_nodes.rcs",
    "plant": "ltv_nodes.plant",
}
DOMAIN_RANGE = (1, 100)
_EXTRA_NODES: dict = {}  # registered by extra_nodes(): observers started by every run_graph meanwhile


@contextmanager
def extra_nodes(nodes: dict):
    """Within the block, :func:`run_graph` also starts ``nodes`` (see its ``extra_nodes``); used by
    ``ltv run --rerun`` to add the Rerun bridge to a run started through :func:`ltv.api.fly`.
    """
    saved = dict(_EXTRA_NODES)
    _EXTRA_NODES.update(nodes)
    try:
        yield
    finally:
        _EXTRA_NODES.clear()
        _EXTRA_NODES.update(saved)


class LeaseError(ScenarioError):
    """No ROS_DOMAIN_ID could be leased (all held, or the lock folder is unusable): bad input, exit 2."""


def lock_dir() -> Path:
    """The per-user folder of the domain locks: $XDG_RUNTIME_DIR/ltv-domains, else
    <tmp>/ltv-domains-<uid>; created with mode 0700 and refused when another user owns it or
    others can write to it (one local user must not be able to block another's runs).
    """
    override = os.environ.get("LTV_LOCK_DIR")
    xdg = os.environ.get("XDG_RUNTIME_DIR")
    if override:
        path = Path(override)
    elif xdg and os.path.isdir(xdg):
        path = Path(xdg) / "ltv-domains"
    else:
        path = Path(tempfile.gettempdir()) / f"ltv-domains-{os.getuid()}"
    try:
        path.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = os.lstat(path)
    except OSError as exc:
        raise LeaseError(f"domain lock folder {path}: {exc.strerror or exc}") from None
    import stat

    if not stat.S_ISDIR(st.st_mode):
        raise LeaseError(f"domain lock folder {path}: exists and is not a folder")
    if st.st_uid != os.getuid():
        raise LeaseError(f"domain lock folder {path}: owned by another user (uid {st.st_uid})")
    if st.st_mode & 0o022:
        try:
            os.chmod(path, 0o700)
        except OSError as exc:
            raise LeaseError(f"domain lock folder {path}: writable by others and cannot be fixed: {exc}") from None
    return path


LEASE_STAMP_FORMAT = "{:020.6f}"
"""The time (Unix seconds) a lease writes into its lock file when it takes the domain and again when it
releases it: fixed width, one write, no truncation, so a reader never sees half of it."""


def released_at(path: Path) -> float:
    """When the domain of a lock file was last held (0 for a domain never leased or an unreadable file)."""
    try:
        return float(path.read_text() or 0.0)
    except (OSError, ValueError):
        return 0.0


class DomainLease:
    """An exclusive ROS_DOMAIN_ID for this run, held by a file lock (released when the run ends).

    Of the free domains the one released longest ago is taken (never leased first, ties in random
    order): a process the last run on a domain did not start or stop (a GNC started by hand, which
    leaves within contract.END_GRACE_S of the end of run) may still be on it for a moment after the
    release, and the next run there would see its publishers as an intrusion.  A domain released a
    moment ago is taken only when every other one is held.  The time is written when the domain is
    taken too: a run whose orchestrator was killed (its lock freed by the kernel, its nodes ending
    on their death signal) leaves the time it started.
    """

    def __init__(self, preferred: int | None = None):
        folder = lock_dir()
        ids = list(range(*DOMAIN_RANGE))
        random.Random(os.getpid() ^ time.time_ns()).shuffle(ids)
        ids.sort(key=lambda d: released_at(folder / f"{d}.lock"))
        if preferred is not None:
            ids.insert(0, preferred)
        errors = []
        for domain in ids:
            try:
                fd = os.open(folder / f"{domain}.lock", os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o600)
            except OSError as exc:
                errors.append(f"{domain}.lock: {exc.strerror}")
                continue
            fh = os.fdopen(fd, "r+")
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                fh.close()
                continue
            self.domain, self._fh = domain, fh
            self._stamp()
            return
        detail = f" ({errors[0]})" if errors else ""
        raise LeaseError(f"no free ROS_DOMAIN_ID in {DOMAIN_RANGE[0]}..{DOMAIN_RANGE[1] - 1}: every one is held by "
                         f"another run of this user (locks in {folder}){detail}")

    def _stamp(self) -> None:
        try:
            os.pwrite(self._fh.fileno(), LEASE_STAMP_FORMAT.format(time.time()).encode(), 0)
        except OSError:
            pass  # the domain is leased all the same; it only loses its place in the order

    def release(self) -> None:
        """Write the release time into the lock file (see the class), then unlock it."""
        try:
            self._stamp()
            fcntl.flock(self._fh, fcntl.LOCK_UN)
        finally:
            self._fh.close()


def ros_environment(domain: int) -> dict:
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_STATIC_PEERS", None)
    env["FASTRTPS_DEFAULT_PROFILES_FILE"] = os.environ.get("LTV_FASTDDS_PROFILE", str(FASTDDS_PROFILE))
    env["RMW_IMPLEMENTATION"] = "rmw_fastrtps_cpp"
    env["PYTHONUNBUFFERED"] = "1"
    return env


GNC_ENV_FILE = "gnc_env.sh"
GNC_ENV_KEYS = ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "FASTRTPS_DEFAULT_PROFILES_FILE",
                "RMW_IMPLEMENTATION", "LTV_SCENARIO", "LTV_RUN_DIR")


def write_gnc_env(run_dir: Path, env: dict) -> str:
    """RUN_DIR/gnc_env.sh: the environment a GNC needs to join this run (written for an external GNC
    only: ``--gnc external`` or ``--gnc-cmd``); returns it as one line.
    """
    line = "export " + " ".join(f"{k}={shlex.quote(str(env[k]))}" for k in GNC_ENV_KEYS)
    (run_dir / GNC_ENV_FILE).write_text("# source this file in the shell of a GNC started by hand "
                                        "(docs/interface.md)\n" + line + "\n")
    return line


def dump_scenario(cfg: dict, path: Path) -> None:
    """Write the resolved scenario (every key) so that each node loads exactly the same configuration."""
    data = {k: v for k, v in cfg.items() if k not in ("source",)}

    def plain(v):
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        if isinstance(v, (tuple, list)):
            return [plain(x) for x in v]
        return v

    path.write_text(yaml.safe_dump(plain(data), sort_keys=False))


@dataclass
class GraphResult:
    run_dir: Path
    domain: int
    nodes: dict = field(default_factory=dict)  # name -> node-<name>.json content (or None)
    exit_codes: dict = field(default_factory=dict)
    failed_node: str | None = None
    failure: str | None = None
    gnc_exit: str | None = None  # --gnc-cmd: 'end_of_run' (exited by itself) or 'signalled'
    interrupted: bool = False
    wall_time_s: float = 0.0


class Monitor:
    """A passive rclpy node of the orchestrator: reads the truth and GNC status for the progress line.

    Raw subscriptions, values read straight from the CDR bytes; it is not part
    of the lockstep chain (nothing waits for it).
    """

    def __init__(self, domain: int, env: dict):
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor

        from ltv_msgs_py.ros import message_class, qos_profile
        from ltv_nodes.recorder import array_element_from_cdr

        for key in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "FASTRTPS_DEFAULT_PROFILES_FILE", "RMW_IMPLEMENTATION"):
            os.environ[key] = env[key]
        os.environ.pop("ROS_STATIC_PEERS", None)
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("ltv_orchestrator", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.info = {"t": 0.0, "x": 0.0, "y": 0.0, "phase": None}
        el = array_element_from_cdr
        ix = {n: contract.STATUS.index(n) for n in ("stamp_s", "est_x", "est_y", "phase")}

        def on_status(raw):
            self.info.update(t=el(raw, ix["stamp_s"]), x=el(raw, ix["est_x"]), y=el(raw, ix["est_y"]),
                             phase=el(raw, ix["phase"]))

        t = contract.TOPIC["status"]
        self.node.create_subscription(message_class(t.type), t.name, on_status, qos_profile(), raw=True)

    def spin(self, timeout_s: float) -> None:
        self.executor.spin_once(timeout_sec=timeout_s)

    def close(self) -> None:
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def run_graph(cfg: dict, run_dir: Path, seed: int, mode: RunMode = RunMode.LOCKSTEP, gnc: GncSource = GncSource.BUILTIN,
              gnc_cmd: str | None = None, disperse: bool = False, gnc_timeout_s: float = 5.0,
              gnc_wait_s: float = 60.0, progress=None, domain: int | None = None,
              extra_params: dict | None = None, extra_nodes: dict | None = None,
              allow_foreign: bool = False) -> GraphResult:
    """Fly ``cfg`` through the node graph; return what each node reported.

    ``extra_nodes`` (name -> argv list, shell string, or a callable ``f(run_dir)``
    returning one; default: those registered with :func:`extra_nodes`) are
    observers, e.g. the Rerun bridge: started first, with the run's
    environment and a log in ``logs/``; each announces its name on
    /ltv/sync/ready once its readers are matched and the plant starts the flight
    only then; their exit does not end the run, and they are stopped last (after
    the recorder has written node-recorder.json), so they can drain until they
    hold every message the recorder holds.
    """
    extras = dict(_EXTRA_NODES) if extra_nodes is None else dict(extra_nodes)
    lease = DomainLease(domain)  # before the run folder: an exhausted lease leaves nothing behind
    try:
        run_dir.mkdir(parents=True, exist_ok=True)
    except BaseException:
        lease.release()
        raise
    logs = run_dir / "logs"
    logs.mkdir(exist_ok=True)
    scenario_path = run_dir / "scenario.yaml"
    dump_scenario(cfg, scenario_path)
    env = ros_environment(lease.domain)
    env["LTV_SCENARIO"] = str(scenario_path)
    env["LTV_RUN_DIR"] = str(run_dir)
    own_gnc = gnc != GncSource.BUILTIN or bool(gnc_cmd)  # a GNC of the user's own, started by us or not
    params = {"scenario": str(scenario_path), "seed": seed, "disperse": disperse, "mode": mode,
              "run_dir": str(run_dir), "gnc": (GncSource.EXTERNAL if own_gnc else GncSource.BUILTIN).value,
              # no node depends on /clock (they run on their inputs' stamps), so a foreign /clock
              # cannot stall or kill one; LTV_SIM_TIME=1 brings rclpy's time source back
              "use_sim_time": mode == RunMode.LOCKSTEP and os.environ.get("LTV_SIM_TIME", "0") == "1",
              "allow_foreign": bool(allow_foreign)}
    plant_params = {"gnc_timeout_s": gnc_timeout_s,
                    "startup_timeout_s": gnc_wait_s if own_gnc else 120.0}
    if extras:  # observers announce themselves on /ltv/sync/ready; the plant waits for them
        params["observers"] = ",".join(extras)
    plant_params.update(extra_params or {})
    result = GraphResult(run_dir, lease.domain)
    env_line = write_gnc_env(run_dir, env) if own_gnc else None  # only a GNC of its own needs it
    procs: dict[str, subprocess.Popen] = {}
    handles = []

    def start(name: str, argv: list[str] | str, shell: bool = False, beside_chain: bool = False) -> None:
        log = open(logs / f"{name}.log", "wb")
        handles.append(log)
        niceness = OBSERVER_NICENESS if beside_chain and mode != RunMode.LOCKSTEP else 0
        procs[name] = subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT, shell=shell,
                                       start_new_session=True, preexec_fn=lambda: _die_with_parent(niceness))

    def node_argv(name: str, extra: dict | None = None) -> list[str]:
        argv = [sys.executable, "-m", NODE_MODULES[name], "--ros-args"]
        for k, v in {**params, **(extra or {})}.items():
            argv += ["-p", f"{k}:={_param(v)}"]
        return argv

    t0 = time.perf_counter()
    order = ["recorder", "sensors", "rcs"]
    if not own_gnc:
        order.append("gnc")
    try:
        for name, spec in extras.items():  # observers first: they have discovered the graph when it starts
            spec = spec(run_dir) if callable(spec) else spec
            start(name, spec, shell=isinstance(spec, str), beside_chain=True)
        for name in order:
            start(name, node_argv(name), beside_chain=name == "recorder")
        if gnc_cmd:
            start("gnc_external", gnc_cmd, shell=True)
        start("plant", node_argv("plant", plant_params))
        pids = run_dir / "pids.json"  # readable by this user only: it tells where the run is
        fd = os.open(pids, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        with os.fdopen(fd, "w") as fh:
            fh.write(json.dumps({n: p.pid for n, p in procs.items()}, indent=1))
        if gnc == GncSource.EXTERNAL and not gnc_cmd:  # always, even with --quiet: the user needs it to start a GNC
            print(f"waiting up to {gnc_wait_s:g} s for an external GNC on {contract.TOPIC['command'].name} "
                  f"(ROS_DOMAIN_ID={lease.domain}, see docs/interface.md); in the GNC's shell:\n"
                  f"{env_line}\n(or: source {run_dir / GNC_ENV_FILE})", file=sys.stderr, flush=True)
        monitor = Monitor(lease.domain, env) if progress is not None else None
        try:
            _watch(procs, result, progress, monitor, t0, optional=frozenset(extras))
        finally:
            if monitor is not None:
                monitor.close()
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        _stop_all(procs, result, last=list(extras))
        for h in handles:
            h.close()
        lease.release()
    result.wall_time_s = time.perf_counter() - t0
    for name in NODE_MODULES:
        path = run_dir / f"node-{name}.json"
        result.nodes[name] = json.loads(path.read_text()) if path.exists() else None
    return result


OBSERVER_NICENESS = 10
"""Real-time mode: the recorder and the observers (the Rerun bridge) run this much nicer than the
tick's chain (plant -> sensors -> GNC -> RCS), which they are beside, never on: on a machine with
fewer cores than nodes they yield the CPU to the chain at each tick and catch up after (jitter
measured: README, "Speed").  Set before exec, so every thread of the process has it.
Real-time scheduling classes (SCHED_FIFO) were tried and are not used: the nodes' DDS threads
then starved the graph of a 2-core machine before the flight started."""


def request_death_signal(sig: int) -> None:
    """Ask Linux to send ``sig`` to this process when its parent dies (``prctl(PR_SET_PDEATHSIG)``),
    so that a child does not outlive a parent killed by SIGKILL, SIGTERM or the OOM killer.  Best
    effort: elsewhere than on Linux nothing is asked.
    """
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, int(sig))  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        pass


def _die_with_parent(niceness: int = 0) -> None:
    """In the child: receive SIGTERM when the orchestrator dies, so no node outlives its run; and
    SIGINT back to its default (a shell starts background jobs with SIGINT ignored, which the
    nodes would inherit: the orchestrator's SIGINT, the graceful stop, would then do nothing);
    ``niceness`` added to the child's (all its threads').
    """
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    if niceness:
        os.nice(niceness)
    request_death_signal(signal.SIGTERM)


def _param(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return v  # an argv element (no shell): passed as it is
    return repr(v)


def _watch(procs: dict, result: GraphResult, progress, monitor, t0: float, optional=frozenset()) -> None:
    plant = procs["plant"]
    last = 0.0
    started = None
    while True:
        code = plant.poll()
        if code is not None:
            result.exit_codes["plant"] = code
            if code != 0:
                result.failed_node, result.failure = "plant", f"plant exited with code {code}"
                why = _startup_error(result.run_dir, "plant")
                if why:
                    result.failure = why
            return
        for name, p in procs.items():
            if name == "plant" or name in optional:
                continue
            c = p.poll()
            if c == 0 and name == "gnc_external" and _plant_ended(plant, result.run_dir):
                continue  # it obeyed the end-of-run message before we saw the plant exit
            if c is not None:
                result.exit_codes[name] = c
                result.failed_node = name
                when = ""
                if monitor is not None:
                    if monitor.info.get("phase") is None:  # no status message of the GNC's came: no clock to read
                        when = (" before its first /ltv/gnc/status message (the flight had not begun, or this "
                                "GNC publishes no status)")
                    else:
                        when = (f" during the flight (its last status at t = {monitor.info['t']:.2f} s)"
                                if monitor.info.get("t", 0.0) > 0 else " before the flight began")
                result.failure = f"node '{name}' exited with code {c}{when}"
                return
        if monitor is not None:
            monitor.spin(0.05)
            if time.monotonic() - last > 0.5:
                last = time.monotonic()
                info = dict(monitor.info)
                if info["t"] > 0 and started is None:
                    started = (time.perf_counter(), info["t"])
                info["rtf"] = ((info["t"] - started[1]) / (time.perf_counter() - started[0])
                               if started and time.perf_counter() > started[0] else 0.0)
                progress(info, None)
        else:
            time.sleep(0.05)


def _plant_ended(plant: subprocess.Popen, run_dir: Path, timeout_s: float = 5.0) -> bool:
    """True when the plant finishes within ``timeout_s`` of its own time having published the end of the run."""
    if not wait_own_time(plant, timeout_s):
        return False
    try:
        return json.loads((run_dir / "node-plant.json").read_text()).get("end_reason") is not None
    except (OSError, ValueError):
        return False


def _startup_error(run_dir: Path, name: str) -> str | None:
    """A node's startup_error (the graph did not come up), from its result file."""
    try:
        return json.loads((run_dir / f"node-{name}.json").read_text()).get("startup_error")
    except (OSError, ValueError):
        return None


STOP_GRACE_S = 10.0
"""How long a node may take to stop after SIGINT (flush its writers, write its result, leave DDS)
before it gets SIGKILL, counted in its own time (:class:`OwnClock`): on a loaded machine a node
that stops in 1 s when idle takes many seconds of wall time, and is not killed for it."""


def run_queue_delays_s(pid: int) -> dict[int, float]:
    """Per thread of process ``pid``: the seconds it has spent runnable but waiting for a CPU
    (Linux ``/proc/<pid>/task/<tid>/schedstat``, second field); empty where not available.
    """
    out = {}
    try:
        tids = os.listdir(f"/proc/{pid}/task")
    except OSError:
        return out
    for tid in tids:
        try:
            with open(f"/proc/{pid}/task/{tid}/schedstat") as fh:
                out[int(tid)] = int(fh.read().split()[1]) / 1e9
        except (OSError, ValueError, IndexError):
            pass
    return out


def _process_tree(pid: int) -> list[int]:
    """``pid`` and its descendants (Linux ``/proc/<pid>/task/<pid>/children``): the process of a
    ``--gnc-cmd`` may be a shell that waits for the GNC.
    """
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        try:
            with open(f"/proc/{p}/task/{p}/children") as fh:
                todo += [int(c) for c in fh.read().split()]
        except (OSError, ValueError):
            pass
    return out


class OwnClock:
    """The time a process tree has had since this clock started: wall time less the longest time
    one of its threads has waited for a CPU since then (a process that stops joins its threads:
    when one of them is kept from the CPU, so is the stop).  On an idle machine it is the wall
    time; on a loaded one it advances as the process gets to run, so a deadline counted on it
    scales with the load.  A process that sleeps or waits (hung, or in a bounded wait of its own)
    is not waiting for a CPU, so its own time advances with the wall clock and the deadline holds.
    """

    def __init__(self, pid: int):
        self.pid, self.start = pid, time.monotonic()
        self.base: dict[int, float] = {}  # thread -> its run-queue delay when first seen
        self.waited = 0.0  # the longest run-queue delay of one thread since then (threads that ended kept)
        self.elapsed_s()

    def elapsed_s(self) -> float:
        for pid in _process_tree(self.pid):
            for tid, d in run_queue_delays_s(pid).items():
                self.waited = max(self.waited, d - self.base.setdefault(tid, d))
        return time.monotonic() - self.start - self.waited


def wait_own_time(p: subprocess.Popen, seconds: float, clock: OwnClock | None = None) -> bool:
    """Wait until ``p`` exits (True) or it has had ``seconds`` of its own time on ``clock``
    (default: one started now) without exiting (False).
    """
    clock = clock or OwnClock(p.pid)
    while True:
        try:
            p.wait(timeout=0.05)
            return True
        except subprocess.TimeoutExpired:
            pass
        if clock.elapsed_s() >= seconds:
            return p.poll() is not None


def _signal(p: subprocess.Popen, sig) -> None:
    try:
        os.killpg(p.pid, sig)
    except ProcessLookupError:
        pass


def _stop_all(procs: dict, result: GraphResult, last=()) -> None:
    """Stop in order: the plant, then the producers (they flush), then the recorder (drains, closes,
    writes its counts), then the observers in ``last`` (they drain up to the recorder's counts).
    """
    groups = [["plant"], ["gnc_external", "gnc", "sensors", "rcs"], ["recorder"], list(last)]
    ext = procs.get("gnc_external")
    if ext is not None:
        # the end-of-run message asks the GNC to exit by itself within END_GRACE_S (docs/interface.md)
        plant = procs["plant"]
        if plant.poll() is None:
            _signal(plant, signal.SIGINT)
            wait_own_time(plant, STOP_GRACE_S)
        if ext.poll() is None and plant.poll() is not None:
            wait_own_time(ext, contract.END_GRACE_S)
        result.gnc_exit = ("died" if result.failed_node == "gnc_external" else
                           "signalled" if ext.poll() is None else "end_of_run")
    for group in groups:
        live = {n: procs[n] for n in group if n in procs and procs[n].poll() is None}
        clocks = {n: OwnClock(p.pid) for n, p in live.items()}  # each node's grace from the group's SIGINT
        for p in live.values():
            _signal(p, signal.SIGINT)
        for name in group:
            p = procs.get(name)
            if p is None:
                continue
            if name in live and not wait_own_time(p, STOP_GRACE_S, clocks[name]):
                _signal(p, signal.SIGKILL)
            p.wait()
            result.exit_codes.setdefault(name, p.returncode)
    for p in procs.values():  # what a process left behind in its session (a --gnc-cmd's background job)
        _kill_session(p.pid)


def session_members(sid: int) -> list[int]:
    """The live processes of session ``sid`` (Linux ``/proc/<pid>/stat``: state, field 3, not Z; session,
    field 6).
    """
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as fh:
                fields = fh.read().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if len(fields) > 3 and fields[3] == str(sid) and fields[0] != "Z":
            out.append(int(entry))
    return out


def _kill_session(sid: int) -> None:
    """SIGKILL every process left in session ``sid`` (each node is started in a session of its own, whose
    id is its pid) and wait until none is left, so that nothing started for a run is on its domain after
    the lease is released.
    """
    deadline = time.monotonic() + 5.0
    while (members := session_members(sid)) and time.monotonic() < deadline:
        for pid in members:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        time.sleep(0.01)
