"""Public Python API of the LTV SIL: fly one scenario, run a Monte Carlo campaign.

This is what ``ltv run`` itself calls, so a script, a notebook or a test suite
gets exactly the behaviour of the command line::

    from ltv.api import fly

    r = fly("scenarios/case1.yaml", gnc_cmd="python my_gnc.py", out="runs/ci-case1")
    print(r.describe())
    assert r.landed and r.landing_error_m <= 0.5 and r.touchdown_speed_mps <= 2.0

:func:`fly` writes the same run folder as ``ltv run`` (``summary.json``; with
both engines ``scenario.yaml`` (with the seed), ``run.mcap`` and ``logs/``; with the
``ros`` engine the node reports; with the ``inprocess`` engine ``history.csv`` and its
column sidecar ``history.csv.md``) and returns a :class:`FlightResult`.
:func:`campaign` runs a Monte Carlo campaign through :mod:`ltv_tools.campaigns`
and returns a :class:`CampaignResult`.  Bad input (unknown scenario key, value
out of range, incompatible options) raises :class:`ScenarioError` (a
``ValueError``) before anything is flown.

Touchdown quantities (``summary.json`` ``touchdown``) are those of the true
plant state at the interpolated instant of touchdown, in the local frame
``ltv_local`` (origin at the pad, Y up, X along the launch direction, Z to
the right):

``landing_error_m``
    the horizontal distance of the touchdown point from the scenario's
    landing target, ``sqrt((x - x_d)**2 + (z - z_d)**2)`` where ``(x, z)``
    is the touchdown position and ``(x_d, z_d)`` the target (``summary.json``
    ``target``: ``x_d`` = ``mission.distance_m`` for a horizontal mission, 0
    for a vertical one; ``z_d`` = ``mission.lateral_target_m``).  The
    altitude does not enter it.  ``None`` when the vehicle never touched down.
``touchdown_speed_mps``
    the modulus of the velocity, ``sqrt(vx**2 + vy**2 + vz**2)``; above
    ``run.crash_speed_mps`` (2 m/s by default) the status is ``crashed``.
``touchdown_vertical_speed_mps``
    ``vy`` (negative when descending); ``touchdown_horizontal_speed_mps``
    is ``sqrt(vx**2 + vz**2)``.
"""
from __future__ import annotations

import json
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ltv_assembly.names import FLIGHT_ENGINES, Engine, ExitCode, GncSource, RunMode, ThrottleLag
from ltv_assembly.scenario import ScenarioError, load, merge, validate

__all__ = ["CampaignResult", "FlightResult", "ScenarioError", "campaign", "fly", "load_result",
           "Engine", "FLIGHT_ENGINES", "RunMode", "ExitCode"]

FLIGHT_OPTIONS = {
    "gnc": GncSource.BUILTIN.value,  # 'builtin' or 'external' (wait for a GNC started by someone else)
    "gnc_timeout_s": 5.0,  # watchdog: failsafe after this many seconds without GNC commands
    "gnc_wait_s": 60.0,  # how long the plant waits for an external GNC to appear
    "progress": False,  # True: progress line on stderr; or an engine progress callback
    "domain": None,  # preferred ROS_DOMAIN_ID (ros engine; a free one is leased otherwise)
    "allow_foreign": False,  # True: foreign publishers do not stop the run (test harnesses; docs/trust.md)
    "recording": True,  # inprocess engine: also write run.mcap (rebuilt from the history: about the flight time again)
}
"""The keyword ``**options`` that :func:`fly` accepts, with their defaults."""

SUMMARY_FILE = "summary.json"


# -- results --------------------------------------------------------------------
@dataclass
class FlightResult:
    """What one flight produced, read from its ``summary.json``.

    Every touchdown field is ``None`` when the vehicle did not touch down
    (timeout, aborted run).  ``summary`` is the whole ``summary.json`` dict
    (the values that ``--assert`` gates evaluate).
    """

    status: str
    touchdown_time_s: float | None
    touchdown_speed_mps: float | None
    touchdown_vertical_speed_mps: float | None
    touchdown_horizontal_speed_mps: float | None
    touchdown_x_m: float | None
    touchdown_z_m: float | None
    landing_error_m: float | None
    max_accel_mps2: float | None
    fuel_used_kg: float | None
    sim_time_s: float | None
    wall_time_s: float | None
    run_dir: Path
    recording: Path | None  # run.mcap (both engines; None for an in-process run with recording=False)
    summary: dict = field(repr=False)

    @property
    def landed(self) -> bool:
        """True when the flight ended in a touchdown below the crash speed."""
        return self.status == "landed"

    @property
    def target(self) -> tuple[float, float] | None:
        """The landing target (x_d, z_d) of the scenario [m]."""
        t = self.summary.get("target")
        return (t["x_m"], t["z_m"]) if t else None

    @property
    def history(self) -> Path | None:
        """``history.csv`` of the in-process engine (every tick), else None."""
        p = self.run_dir / "history.csv"
        return p if p.exists() else None

    @property
    def failure(self) -> str | None:
        """Why a graph run stopped early (a node died, a stall), else None."""
        return self.summary.get("failure")

    @property
    def exit_code(self) -> ExitCode:
        """The exit code of ``ltv run`` for this flight: OK landed, FAILED not landed, INTERRUPTED (Ctrl-C)."""
        if self.summary.get("engine") == Engine.BODY:  # a generic body flies its duration, unless it diverged
            return ExitCode.FAILED if self.status == "diverged" else ExitCode.OK
        if self.status == "interrupted":
            return ExitCode.INTERRUPTED
        if self.status == "aborted":
            interrupted = self.summary.get("failed_node") is None and not self.summary.get("failure")
            return ExitCode.INTERRUPTED if interrupted else ExitCode.FAILED
        return ExitCode.OK if self.landed else ExitCode.FAILED

    @classmethod
    def from_summary(cls, summary: Mapping[str, Any], run_dir: str | Path) -> "FlightResult":
        """The result of a flight from its summary.

        Parameters
        ----------
        summary : mapping
            the flight's ``summary.json`` content.
        run_dir : str or Path
            the run folder (a relative recording path in ``summary`` is taken inside it).

        Returns
        -------
        FlightResult
        """
        run_dir = Path(run_dir)
        td = summary.get("touchdown") or {}
        rec = summary.get("recording")
        recording = Path(rec) if rec else None
        if recording is not None and not recording.is_absolute() and not recording.exists():
            recording = run_dir / recording
        if recording is not None and not recording.exists():  # a moved run folder: look inside it
            recording = run_dir / "run.mcap" if (run_dir / "run.mcap").exists() else None
        return cls(
            status=summary["status"],
            touchdown_time_s=td.get("time_s"),
            touchdown_speed_mps=td.get("speed_mps"),
            touchdown_vertical_speed_mps=td.get("vertical_speed_mps"),
            touchdown_horizontal_speed_mps=td.get("horizontal_speed_mps"),
            touchdown_x_m=td.get("x_m"),
            touchdown_z_m=td.get("z_m"),
            landing_error_m=summary.get("landing_error_m"),
            max_accel_mps2=summary.get("max_accel_mps2"),
            fuel_used_kg=summary.get("fuel_used_kg"),
            sim_time_s=summary.get("sim_time_s"),
            wall_time_s=summary.get("wall_time_s"),
            run_dir=run_dir,
            recording=recording,
            summary=dict(summary),
        )

    def describe(self) -> str:
        """A readable account of the flight, for logs and test reports.

        Returns
        -------
        str
            several lines: status, touchdown, landing error, timings, run folder, recording.
        """
        s = self.summary
        head = f"{s.get('scenario', '?')}"
        if s.get("scenario_file"):
            head += f" ({s['scenario_file']})"
        extra = ", ".join(f"{k} {s[k]}" for k in ("engine", "mode", "gnc", "seed") if s.get(k) is not None)
        lines = [f"{head}{', ' + extra if extra else ''}: {self.status}"]
        if self.failure:
            lines.append(f"  failure        {self.failure}")
        if self.touchdown_time_s is not None:
            lines.append(f"  touchdown      T = {self.touchdown_time_s:.2f} s, V = {self.touchdown_speed_mps:.3f} m/s "
                         f"(vertical {self.touchdown_vertical_speed_mps:.3f}, horizontal "
                         f"{self.touchdown_horizontal_speed_mps:.3f} m/s)")
            tgt = self.target
            where = f"  position       x = {self.touchdown_x_m:.3f} m, z = {self.touchdown_z_m:.3f} m"
            if tgt:
                where += f"; target x = {tgt[0]:.3f} m, z = {tgt[1]:.3f} m"
            lines.append(where)
            lines.append(f"  landing error  {_fmt(self.landing_error_m, '.3f')} m")
        else:
            lines.append("  touchdown      none")
            impact = s.get("impact")
            if impact:
                lines.append(f"  impact         T = {impact['time_s']:.2f} s, V = {impact['speed_mps']:.3f} m/s at "
                             f"x = {impact['x_m']:.3f} m, z = {impact['z_m']:.3f} m (no landing error: did not land)")
        if s.get("intrusion"):
            i = s["intrusion"]
            lines.append(f"  INTRUSION      {i['node']} published on {i['topic']}")
        lines.append(f"  max accel      {_fmt(self.max_accel_mps2, '.2f')} m/s^2, fuel used "
                     f"{_fmt(self.fuel_used_kg, '.2f')} kg")
        rtf = s.get("real_time_factor")
        lines.append(f"  time           {_fmt(self.sim_time_s, '.2f')} s simulated in {_fmt(self.wall_time_s, '.2f')} s"
                     + (f" ({rtf:.1f}x real time)" if rtf else ""))
        rejected = {n: r for n, r in (s.get("rejected_messages") or {}).items() if r}
        if rejected:
            lines.append(f"  rejected       {rejected}")
        lines.append(f"  run folder     {self.run_dir}")
        lines.append(f"  recording      {self.recording if self.recording else 'none (no run.mcap)'}")
        if (self.run_dir / "logs").is_dir():
            lines.append(f"  node logs      {self.run_dir / 'logs'}")
        return "\n".join(lines)


@dataclass
class CampaignResult:
    """What a Monte Carlo campaign produced.

    ``stats`` holds the statistics of the touchdown over the runs: ``T``
    (touchdown time [s]), ``V`` (touchdown speed [m/s]), ``X`` and ``Z``
    (touchdown position [m]), each a ``{"mean": ..., "std": ...}`` dict, plus
    ``failures`` (runs that did not land) and ``runs``.  ``rows`` is the CSV
    with one row per run; ``summary`` the whole campaign summary dict.
    """

    stats: dict
    rows: Path | None
    summary: dict = field(repr=False)
    out: Path = Path(".")

    @property
    def runs(self) -> int | None:
        """The number of flights of the campaign."""
        return self.stats.get("runs")

    @property
    def failures(self) -> int | None:
        """The number of flights that did not land."""
        return self.stats.get("failures")

    @classmethod
    def from_summary(cls, summary: Mapping[str, Any], out: str | Path) -> "CampaignResult":
        """The result of a campaign from its summary.

        Parameters
        ----------
        summary : mapping
            the campaign summary (:func:`ltv_tools.campaigns.run_campaign`).
        out : str or Path
            the campaign folder (a relative ``rows_csv`` in ``summary`` is taken inside it).

        Returns
        -------
        CampaignResult
        """
        out = Path(out)
        stats = {k: summary[k] for k in ("T", "V", "X", "Z", "failures", "runs") if k in summary}
        rows = summary.get("rows_csv")
        rows_path = None
        if rows:
            rows_path = Path(rows)
            if not rows_path.is_absolute() and not rows_path.exists():
                rows_path = out / rows_path
        return cls(stats=stats, rows=rows_path, summary=dict(summary), out=out)

    def describe(self) -> str:
        """A readable account of the campaign.

        Returns
        -------
        str
            several lines: runs and failures, mean and standard deviation of T, V, X, Z, the rows and folder.
        """
        lines = [f"campaign {self.summary.get('scenario', '')}: {self.runs} runs, {self.failures} failures".strip()]
        names = {"T": ("touchdown time", "s"), "V": ("touchdown speed", "m/s"), "X": ("touchdown x", "m"),
                 "Z": ("touchdown z", "m")}
        for key, (label, unit) in names.items():
            st = self.stats.get(key)
            if isinstance(st, Mapping):
                lines.append(f"  {key}  {label:<16s} mean {_fmt(st.get('mean'), '.3f')} {unit}, "
                             f"std {_fmt(st.get('std'), '.3f')} {unit}")
        lines.append(f"  rows      {self.rows}")
        lines.append(f"  folder    {self.out}")
        return "\n".join(lines)


def _fmt(v, spec: str) -> str:
    return "n/a" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def load_result(run_dir: str | Path) -> FlightResult:
    """The result of a flight flown before, read from its run folder.

    Parameters
    ----------
    run_dir : str or Path
        the run folder (``ltv run --out``, :func:`fly`'s ``out``).

    Returns
    -------
    FlightResult
        read from the folder's ``summary.json``.

    Raises
    ------
    FileNotFoundError
        when the folder has no ``summary.json``.
    """
    run_dir = Path(run_dir)
    path = run_dir / SUMMARY_FILE
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no summary.json (is {run_dir} a run folder?)")
    return FlightResult.from_summary(json.loads(path.read_text()), run_dir)


# -- configuration --------------------------------------------------------------
def nest_overrides(overrides: Mapping[str, Any] | Sequence[str] | None) -> dict:
    """Overrides in any of the accepted forms as the nested mapping that :func:`ltv_assembly.scenario.load` merges.

    Parameters
    ----------
    overrides : mapping, sequence of str, or None
        a nested mapping (``{"mission": {"speed_mps": 12}}``), flat dotted keys
        (``{"mission.speed_mps": 12}``), or ``--set`` strings (``["mission.speed_mps=12"]``,
        values parsed as YAML).

    Returns
    -------
    dict
        the nested mapping (empty for no overrides).

    Raises
    ------
    ScenarioError
        a key that is not a string, or a ``--set`` string that is not ``section.key=value``.
    """
    if not overrides:
        return {}
    if isinstance(overrides, (str, bytes)):
        overrides = [overrides]
    if not isinstance(overrides, Mapping):
        from .commands.common import parse_set

        return parse_set(list(overrides))
    out: dict = {}
    for key, value in overrides.items():
        if not isinstance(key, str):
            raise ScenarioError(f"override key {key!r}: expected a string")
        parts = key.split(".")
        nested: Any = nest_overrides(value) if isinstance(value, Mapping) else value
        for part in reversed(parts[1:]):
            nested = {part: nested}
        out = merge(out, {parts[0]: nested})
    return out


def resolve_scenario(scenario: str | Path | Mapping[str, Any], overrides=None) -> dict:
    """The validated configuration of a scenario with overrides.

    Parameters
    ----------
    scenario : str, Path or mapping
        a scenario YAML path, or a scenario mapping (its ``source`` key, if any, names it).
    overrides : optional
        as :func:`nest_overrides` takes them.

    Returns
    -------
    dict
        the validated configuration, every default filled in.

    Raises
    ------
    ScenarioError
        an unknown key or a value out of range, naming the field and the allowed range.
    """
    extra = nest_overrides(overrides)
    if isinstance(scenario, Mapping):
        raw = {k: v for k, v in scenario.items() if k != "source"}
        source = str(scenario.get("source") or "scenario")
        cfg = validate(merge(raw, extra) if extra else raw, source)
        cfg["source"] = scenario.get("source")
        return cfg
    return load(scenario, extra or None)


def _check_seed(seed: int) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise ScenarioError(f"seed: expected an integer, got {seed!r}")
    if not 0 <= seed < 2 ** 63:
        raise ScenarioError(f"--seed: {seed} is out of range; allowed 0 to {2**63 - 1}")
    return seed


_OPTION_FLAGS = {"gnc_timeout_s": "--gnc-timeout", "gnc_wait_s": "--gnc-wait"}


def _check_number(name: str, value, lo: float, hi: float) -> float:
    """A finite number in [lo, hi], else ScenarioError naming the option."""
    flag = _OPTION_FLAGS.get(name, name)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or not lo <= value <= hi:
        raise ScenarioError(f"{flag}: {_excerpt(value)} is out of range; allowed a number from {lo:g} to {hi:g} s")
    return float(value)


def _excerpt(value, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


def refuse_unclipped_on_the_graph(cfg: dict) -> None:
    """Refuse a scenario whose throttle lag is ``unclipped`` for a flight through the ROS graph.

    The paper's unclipped first-order lag sends throttle commands outside the contract's [0, 1], which
    every node would reject; such a scenario flies on the in-process and batch engines only.

    Parameters
    ----------
    cfg : dict
        A resolved scenario.

    Raises
    ------
    ScenarioError
        Naming ``actuators.throttle_lag`` and the engines that fly it.
    """
    if cfg["actuators"]["throttle_lag"] == ThrottleLag.UNCLIPPED:
        raise ScenarioError("actuators.throttle_lag: 'unclipped' (paper reproduction) sends throttle commands outside "
                            "the contract's [0, 1]: it flies on the inprocess and batch engines only, not through "
                            "the ROS graph")


def check_out_dir(path: Path) -> None:
    """Check that ``--out`` is a folder that can be created (or an existing folder), before anything runs.

    Parameters
    ----------
    path : Path
        the run or campaign folder asked for.

    Raises
    ------
    ScenarioError
        the path is unusable, not a folder, under /proc, /sys or /dev, or not writable.
    """
    text = str(path)
    if not text or len(text) > 4096 or "\x00" in text:
        raise ScenarioError(f"--out: {_excerpt(text)} is not a usable path")
    if path.exists() and not path.is_dir():
        raise ScenarioError(f"--out: {_excerpt(text)} exists and is not a folder")
    parent = path
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ScenarioError(f"--out: {_excerpt(str(parent))} is not a folder")
    import os

    resolved = str(parent.resolve())
    if resolved == "/proc" or resolved.startswith(("/proc/", "/sys/", "/dev/")) or resolved in ("/sys", "/dev"):
        top = "/" + resolved.split("/")[1]
        raise ScenarioError(f"--out: {_excerpt(text)} is under {top}, not a place for a run folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ScenarioError(f"--out: {_excerpt(str(parent))} is not writable")


# -- flying -----------------------------------------------------------------------
def _inprocess_progress_printer(stream=None):
    """The in-process engine's progress callback: the line of the ROS engine's printer (in place on a
    terminal, one line every 10 s of flight and at every phase change otherwise).
    """
    from ltv_engines.ros_engine import progress_printer
    from ltv_plant.dynamics import X, Y

    show = progress_printer(stream or sys.stderr)

    def callback(t, x, phase, wall):
        show({"t": t, "phase": phase, "y": x[Y], "x": x[X], "rtf": t / wall if wall > 0 else float("inf")}, None)

    return callback


def _end_progress_line(stream=None) -> None:
    stream = stream or sys.stderr
    try:
        if stream.isatty():
            stream.write("\n")
    except (AttributeError, ValueError):
        pass


def fly(scenario: str | Path | Mapping[str, Any], gnc_cmd: str | None = None, seed: int | None = 0,
        engine: Engine | str | None = None, out: str | Path | None = None,
        mode: RunMode | str = RunMode.LOCKSTEP, overrides: Mapping[str, Any] | Sequence[str] | None = None,
        disperse: bool = False, **options: Any) -> FlightResult:
    """Fly one scenario; the run folder is written as by ``ltv run``.

    Parameters
    ----------
    scenario : str, Path or mapping
        path of a scenario YAML file (``scenarios/case1.yaml``) or a scenario mapping.
    gnc_cmd : str, optional
        shell command line that starts the flight software under test in place of
        the built-in GNC (``"python gnc.py"``); it gets the run's ROS environment,
        ``LTV_SCENARIO`` and ``LTV_RUN_DIR`` (docs/interface.md).  Needs ``engine="ros"``.
    seed : int or None
        random seed of the run (sensor noise, wind, dispersion); ``None`` takes the
        scenario's ``run.seed``.
    engine : Engine, str or None
        one of :data:`FLIGHT_ENGINES`: ``"ros"`` (every block its own ROS 2 node process;
        records ``run.mcap``; the default) or ``"inprocess"`` (all blocks in one loop,
        built-in GNC only, much faster).  A generic rigid body (``body.enabled``) flies
        in-process in the body engine (:mod:`ltv_engines.body`: ``history.csv`` with its
        units, ``summary.json``), with ``None`` or ``"inprocess"``; ``"ros"`` is refused
        for it (:func:`_fly_body` says why).
    out : str or Path, optional
        run folder; default ``runs/<scenario>-<UTC timestamp>/``.
    mode : RunMode or str
        ``"lockstep"`` (deterministic, default) or ``"realtime"`` (ros engine).
    overrides : mapping or sequence of str, optional
        scenario values to override: ``{"mission": {"speed_mps": 12}}``,
        ``{"mission.speed_mps": 12}`` or ``["mission.speed_mps=12"]``.
    disperse : bool
        draw the section 6.3 parameter dispersion from the seed.
    **options
        ``gnc`` (``"builtin"`` or ``"external"``: wait for a GNC started elsewhere),
        ``gnc_timeout_s`` (5), ``gnc_wait_s`` (60), ``progress`` (False; True prints
        a progress line on stderr), ``domain`` (preferred ROS_DOMAIN_ID),
        ``allow_foreign`` (False; True: a foreign publisher on a contract topic is
        recorded and its messages go through the exact acceptance instead of
        stopping the run as ``intrusion``, see docs/trust.md), ``recording`` (True;
        inprocess engine: also write ``run.mcap``).

    Returns
    -------
    FlightResult
        whatever the outcome of the flight (crash, timeout, a dead node): check
        ``result.landed`` / ``result.status``.

    Raises
    ------
    ScenarioError
        bad input, before anything is started.
    TypeError
        an option that :data:`FLIGHT_OPTIONS` does not hold.
    """
    unknown = sorted(set(options) - set(FLIGHT_OPTIONS))
    if unknown:
        raise TypeError(f"fly() got unexpected option(s) {', '.join(unknown)}; accepted: {', '.join(FLIGHT_OPTIONS)}")
    opts = {**FLIGHT_OPTIONS, **options}
    if engine is not None and engine not in FLIGHT_ENGINES:
        raise ScenarioError(f"engine: {engine!r} is not one of {', '.join(FLIGHT_ENGINES)}")
    if mode not in tuple(RunMode):
        raise ScenarioError(f"mode: {mode!r} is not one of {', '.join(RunMode)}")
    mode = RunMode(mode)
    if opts["gnc"] not in tuple(GncSource):
        raise ScenarioError(f"gnc: {opts['gnc']!r} is not one of {', '.join(GncSource)}")
    for name, lo, hi in (("gnc_timeout_s", 0.05, 3600.0), ("gnc_wait_s", 1.0, 86400.0)):
        _check_number(name, opts[name], lo, hi)
    cfg = resolve_scenario(scenario, overrides)
    seed = _check_seed(cfg["run"]["seed"] if seed is None else seed)
    cfg["run"] = {**cfg["run"], "seed": seed}  # the saved scenario.yaml flies this very flight again
    if cfg["body"]["enabled"]:
        return _fly_body(cfg, engine, out, gnc=opts["gnc"], gnc_cmd=gnc_cmd, mode=mode, disperse=disperse)
    engine = Engine(engine or Engine.ROS)
    if engine != Engine.ROS and (opts["gnc"] != GncSource.BUILTIN or gnc_cmd or mode != RunMode.LOCKSTEP):
        raise ScenarioError("--gnc, --gnc-cmd and --mode need --engine ros")
    if gnc_cmd is not None:
        from ltv.gnc_command import gnc_command_problem

        why = gnc_command_problem(gnc_cmd)
        if why:
            raise ScenarioError(f"--gnc-cmd {_excerpt(gnc_cmd)}: cannot start: {why}")
    if engine == Engine.ROS:
        refuse_unclipped_on_the_graph(cfg)
    from ltv_engines.summary import default_run_dir, write_atomic

    run_dir = Path(out) if out else default_run_dir(cfg["name"])
    check_out_dir(run_dir)
    progress = opts["progress"]
    if engine == Engine.INPROCESS:
        from ltv_assembly.build import build
        from ltv_engines.inprocess import fly as fly_system
        from ltv_engines.summary import summarise

        callback = _inprocess_progress_printer() if progress is True else (progress or None)
        system, rngs = build(cfg, seed, disperse=disperse)
        result = fly_system(system, rngs, progress=callback, record_every=cfg["run"]["record_every"])
        if progress is True:
            _end_progress_line()
        summary = summarise(cfg, system, result, engine, seed)
        _write_inprocess_folder(run_dir, cfg, summary, result, recording=opts["recording"])
    else:
        from ltv_engines.orchestrator import run_graph
        from ltv_engines.ros_engine import progress_printer, summarise_graph

        callback = progress_printer() if progress is True else (progress or None)
        graph = run_graph(cfg, run_dir, seed, mode=mode, gnc=opts["gnc"], gnc_cmd=gnc_cmd, disperse=disperse,
                          gnc_timeout_s=opts["gnc_timeout_s"], gnc_wait_s=opts["gnc_wait_s"], progress=callback,
                          domain=opts["domain"], allow_foreign=bool(opts["allow_foreign"]))
        if progress is True:
            _end_progress_line()
        summary = summarise_graph(cfg, seed, graph, mode, GncSource.EXTERNAL if gnc_cmd else opts["gnc"], disperse)
        write_atomic(run_dir / SUMMARY_FILE, json.dumps(summary, indent=2) + "\n")
    return FlightResult.from_summary(summary, run_dir)


BODY_ENGINE_ONLY = ("the ROS graph's nodes and contract topics carry the LTV's state, commands and sensors, which a "
                    "body has not (no engine, RCS, sensors or GNC)")
"""Why a generic rigid body is not flown through the ROS graph."""


def refuse_body(cfg: dict, command: str) -> None:
    """Refuse a scenario of a generic rigid body for a command that flies or analyses the LTV.

    Parameters
    ----------
    cfg : dict
        A resolved scenario.
    command : str
        What would fly or analyse it, for the message (e.g. ``"ltv mc"``).

    Raises
    ------
    ScenarioError
        When ``body.enabled`` is true.
    """
    if cfg["body"]["enabled"]:
        raise ScenarioError(f"body.enabled: true: {command} flies or analyses the LTV (its engine, GNC and mission); "
                            "a generic rigid body is flown by ltv run and compared by ltv verify")


def _fly_body(cfg: dict, engine: Engine | str | None, out: str | Path | None, *, gnc: str, gnc_cmd: str | None,
              mode: RunMode, disperse: bool) -> FlightResult:
    """A generic rigid body (``body.enabled``): flown alone in this process by :mod:`ltv_engines.body`."""
    if engine == Engine.ROS:
        raise ScenarioError(f"--engine ros: a generic rigid body (body.enabled: true) flies in-process only: "
                            f"{BODY_ENGINE_ONLY}; fly it with --engine inprocess (the default for a body)")
    given = [flag for flag, on in (("--gnc external", gnc != GncSource.BUILTIN), ("--gnc-cmd", gnc_cmd is not None),
                                   ("--mode realtime", mode != RunMode.LOCKSTEP), ("--disperse", disperse)) if on]
    if given:
        raise ScenarioError(f"{', '.join(given)}: a generic rigid body (body.enabled: true) has no GNC and no "
                            "dispersion; it flies in lockstep in-process")
    from ltv_engines.body import body_from_config, fly_body, write_body_run
    from ltv_engines.summary import default_run_dir

    run_dir = Path(out) if out else default_run_dir(cfg["name"])
    check_out_dir(run_dir)
    flight = fly_body(body_from_config(cfg), cfg["body"]["duration_s"], cfg["run"]["record_every"])
    return FlightResult.from_summary(write_body_run(run_dir, cfg, flight), run_dir)


def _write_inprocess_folder(run_dir: Path, cfg: dict, summary: dict, result, recording: bool = True) -> None:
    """The in-process run folder: what a graph run writes (scenario.yaml, run.mcap, logs/) plus history.csv."""
    import time as _time

    from ltv_engines.orchestrator import dump_scenario
    from ltv_engines.recording import write_recording
    from ltv_engines.summary import write_outputs

    run_dir.mkdir(parents=True, exist_ok=True)
    dump_scenario(cfg, run_dir / "scenario.yaml")
    logs = run_dir / "logs"
    logs.mkdir(exist_ok=True)
    t0 = _time.perf_counter()
    note = "no run.mcap (recording off)"
    if recording:
        count = write_recording(run_dir / "run.mcap", result.history, summary, cfg)
        summary["recording"] = str(run_dir / "run.mcap")
        summary["recorded_messages_total"] = count
        note = f"run.mcap rebuilt from the history ({count} messages, {_time.perf_counter() - t0:.2f} s)"
    write_outputs(run_dir, summary, result)
    (logs / "inprocess.log").write_text(
        f"in-process engine: {cfg['name']} seed {summary['seed']}: {summary['status']} after "
        f"{summary['sim_time_s']:.2f} s of flight in {summary['wall_time_s']:.2f} s; {note}\n")


def campaign(scenario: str | Path | Mapping[str, Any], runs: int, seed: int = 0,
             engine: Engine | str = Engine.BATCH, workers: int | None = None, out: str | Path | None = None,
             overrides: Mapping[str, Any] | Sequence[str] | None = None, **options: Any) -> CampaignResult:
    """Run a Monte Carlo campaign: ``runs`` flights of ``scenario``, dispersed.

    Run ``i`` uses a seed derived from ``seed`` by :mod:`ltv_tools.campaigns`, with
    the parameter dispersion and the scenario's sensor noise and wind.

    Parameters
    ----------
    scenario : str, Path or mapping
        a scenario YAML path or a scenario mapping.
    runs : int
        the number of flights, at least 1.
    seed : int
        the campaign's seed, from which each flight's seed is derived.
    engine : Engine or str
        one of :data:`ltv_assembly.names.CAMPAIGN_ENGINES`, as ``ltv mc --engine``
        (``"batch"``: many members at once, in-process).
    workers : int, optional
        worker processes, as ``ltv mc --workers``.
    out : str or Path, optional
        the campaign folder; default ``runs/<scenario>-mc-<UTC timestamp>/``.
    overrides : mapping or sequence of str, optional
        as :func:`fly` takes them.
    **options
        ``batch_size``, ``scheduler``, ``progress``: passed to
        :func:`ltv_tools.campaigns.run_campaign` unchanged.

    Returns
    -------
    CampaignResult

    Raises
    ------
    ScenarioError
        bad input (scenario, ``runs``, ``workers``, ``seed``), before anything is flown.
    """
    try:
        from ltv_tools import campaigns as montecarlo
    except ImportError as exc:  # pragma: no cover - depends on the installed version
        raise RuntimeError(f"ltv_tools.campaigns is not available ({exc}); campaigns need it") from exc
    if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
        raise ScenarioError(f"runs: expected a whole number >= 1, got {runs!r}")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise ScenarioError(f"workers: expected a whole number >= 1, got {workers!r}")
    cfg = resolve_scenario(scenario, overrides)
    refuse_body(cfg, "a campaign")
    seed = _check_seed(seed)
    from ltv_engines.summary import default_run_dir

    out_dir = Path(out) if out else default_run_dir(f"{cfg['name']}-mc")
    summary = montecarlo.run_campaign(cfg, runs, seed, out_dir, engine=engine, workers=workers, **options)
    return CampaignResult.from_summary(summary, out_dir)

