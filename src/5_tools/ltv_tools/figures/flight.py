"""PNG reproductions of the paper's result figures from a run folder.

A run folder (``ltv run SCENARIO --out DIR``) holds ``summary.json`` and
``history.csv`` (columns :data:`ltv_engines.inprocess.HISTORY_FIELDS`).  The functions
here read one and draw the figures of section 5.3 and 6.2 of Chelaru et al.
2022 that apply to it:

* scenario 1 (vertical ascent/descent, case 1): Figures 7, 8, 13, 14;
* scenario 2 (ascent, horizontal flight, descent, case 2): Figures 15, 16,
  19, 20, 21, 22, 23, 24, 25;
* a run with wind: Figure 28 (uniform wind) or Figure 29 (turbulence).

The scenario is told from the history: a HORIZONTAL phase (phase 1) means
scenario 2.  If the flight never reached it, the scenario file named in
``summary.json`` decides, when it can still be read.  The wind is told from
the wind columns: all zero means calm, constant means uniform wind, varying
means turbulence.  By default a windy run gets only its wind figure (the
paper's Figures 15-25 are the calm flight); ask for figure numbers explicitly
to get the others.

Figures 9-12, 17-18 (eigenvalues) and 26-27, 30-35 (envelope, Monte Carlo)
need many flights or the linear model, not one run folder: they are not here.

Quantities and units follow the paper: positions [m], velocities [m/s],
pitch ``te``/``ted`` and incidence ``alfa`` [deg], throttle ``dT`` as a
fraction of the maximum thrust T0 [-], gimbal (pitch deflection) ``dn`` [deg],
quaternion component ``q3`` [-].  Every time plot shades the flight phases.

Matplotlib is used through :class:`matplotlib.figure.Figure` only (no pyplot,
no global state, no display needed).  The run folder is read by
:mod:`ltv_tools.recordings` (``history.csv``, or rebuilt from ``run.mcap``).
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np
from matplotlib.figure import Figure

from ltv_plant.mission import MissionKind
from ltv_tools.recordings import PHASE_NAMES, Run, load_run

from .attitude import MIN_AIRSPEED_MPS, incidence_rad, pitch_rad

PHASE_COLORS = {0: "tab:blue", 1: "tab:green", 2: "tab:orange", 3: "tab:red", 4: "tab:gray"}

VERTICAL_FIGURES = (7, 8, 13, 14)
HORIZONTAL_FIGURES = (15, 16, 19, 20, 21, 22, 23, 24, 25)
WIND_FIGURES = (28, 29)


def mission_kind(run: Run) -> MissionKind:
    """HORIZONTAL (scenario 2) if the run has a HORIZONTAL phase, else the scenario file's kind, else VERTICAL."""
    if np.any(run["phase"] == 1):
        return MissionKind.HORIZONTAL
    src = run.summary.get("scenario_file")
    if src:
        try:
            from ltv_assembly.scenario import load

            return MissionKind(load(src)["mission"]["kind"])
        except Exception:  # the file may be gone or edited since; the history decides then
            pass
    return MissionKind.VERTICAL


def wind_kind(run: Run) -> str | None:
    """None (calm), 'uniform' (constant wind, Figure 28) or 'turbulence' (varying wind, Figure 29)."""
    w = np.stack([run["wind_x"], run["wind_y"], run["wind_z"]], axis=1)
    if not np.any(np.abs(w) > 1e-12):
        return None
    return "uniform" if np.all(np.ptp(w, axis=0) < 1e-9) else "turbulence"


def default_figures(run: Run) -> tuple[int, ...]:
    """The figure numbers drawn for ``run`` when none are asked for."""
    wk = wind_kind(run)
    if wk == "uniform":
        return (28,)
    if wk == "turbulence":
        return (29,)
    return HORIZONTAL_FIGURES if mission_kind(run) == MissionKind.HORIZONTAL else VERTICAL_FIGURES


def applicable_figures(run: Run) -> tuple[int, ...]:
    """Every figure number that can be drawn from ``run``."""
    base = HORIZONTAL_FIGURES if mission_kind(run) == MissionKind.HORIZONTAL else VERTICAL_FIGURES
    return base + (WIND_FIGURES if wind_kind(run) else ())


def phase_spans(t: np.ndarray, phase: np.ndarray) -> list[tuple[int, float, float]]:
    """Contiguous (phase, t_start, t_end) spans; each ends where the next begins."""
    spans = []
    if len(t) == 0:
        return spans
    change = np.nonzero(np.diff(phase) != 0)[0] + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(t) - 1]])
    for s, e in zip(starts, ends):
        spans.append((int(phase[s]), float(t[s]), float(t[e])))
    return spans


# --------------------------------------------------------------------------
# Drawing


def _shade_phases(ax, run: Run, label: bool = False) -> None:
    t, ph = run["t"], run["phase"]
    spans = phase_spans(t, ph)
    total = max(t[-1] - t[0], 1e-9)
    for k, (p, a, b) in enumerate(spans):
        if p == 4 and b - a < 1e-9:
            continue
        ax.axvspan(a, b, color=PHASE_COLORS.get(p, "gray"), alpha=0.07, lw=0)
        if k > 0:
            ax.axvline(a, color="0.45", lw=0.7, ls=":")
        if label and p != 4:
            wide = (b - a) / total > 0.08
            ax.text(0.5 * (a + b), 0.98, PHASE_NAMES.get(p, str(p)), transform=ax.get_xaxis_transform(),
                    ha="center", va="top", fontsize=7.5, color="0.3",
                    rotation=0 if wide else 90, clip_on=True)


def _new(nrows: int = 1, ncols: int = 1, size=(8.0, 5.0), sharex: bool = True):
    fig = Figure(figsize=size, dpi=110, layout="constrained")
    axs = fig.subplots(nrows, ncols, sharex=sharex, squeeze=False)
    return fig, axs.ravel()


def _finish(fig: Figure, run: Run, number: int, title: str, out_dir: Path, slug: str) -> Path:
    td = run.summary.get("touchdown")
    extra = ""
    if td:
        extra = f"; touchdown T = {td['time_s']:.2f} s, V = {td['speed_mps']:.2f} m/s"
    fig.suptitle(f"Figure {number}. {title}\nrun {run.name} (scenario {run.scenario}{extra})", fontsize=10.5)
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"fig{number:02d}_{run.name}_{slug}.png"
    fig.savefig(path)
    return path


def _time_axes(axs, run: Run) -> None:
    for i, ax in enumerate(axs):
        _shade_phases(ax, run, label=(i == 0))
        ax.grid(True, alpha=0.3)
    axs[-1].set_xlabel("t [s]")
    t = run["t"]
    axs[-1].set_xlim(t[0], t[-1])


def _deg(x):
    return np.degrees(x)


def _te_deg(run: Run):
    return _deg(pitch_rad(run["q1"], run["q2"], run["q3"], run["q4"]))


def _alfa_deg(run: Run):
    return _deg(incidence_rad(run["q1"], run["q2"], run["q3"], run["q4"], run["vx"], run["vy"], run["vz"],
                              run["wind_x"], run["wind_y"], run["wind_z"]))


def _q3_e(run: Run):
    """Equilibrium q3 of (40)-(41): q1 = q2 = 0, so q3_e = sin(theta_e / 2) with theta_e the trim pitch."""
    return np.sin(run["pitch_ref"] / 2.0)


# -- the figures ------------------------------------------------------------


def _trajectory(run: Run, out: Path, number: int, title: str, slug: str) -> Path:
    fig, (ax,) = _new(size=(8.0, 5.2))
    x, y, ph = run["x"], run["y"], run["phase"]
    for p, a, b in phase_spans(run["t"], ph):
        m = (run["t"] >= a) & (run["t"] <= b)
        if p == 4 or not np.any(m):
            continue
        ax.plot(x[m], y[m], color=PHASE_COLORS[p], lw=1.6, label=PHASE_NAMES[p])
    ax.plot(x[0], y[0], "k^", ms=6, label="start")
    ax.plot(x[-1], y[-1], "kv", ms=6, label="touchdown")
    span = np.ptp(x)
    if span < 1.0:  # a vertical flight: x stays at the pad; show a few metres either side
        c = 0.5 * (x.min() + x.max())
        ax.set_xlim(c - 5.0, c + 5.0)
    ax.set_xlabel("x [m] (local frame, launch direction)")
    ax.set_ylabel("y [m] (altitude)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return _finish(fig, run, number, title, out, slug)


def fig07(run: Run, out: Path) -> Path:
    """Figure 7: vertical ascending-descending trajectory (scenario 1): y vs x and y vs t."""
    fig, (ax1, ax2) = _new(1, 2, size=(10.0, 5.0), sharex=False)
    x, y, t, ph = run["x"], run["y"], run["t"], run["phase"]
    for p, a, b in phase_spans(t, ph):
        m = (t >= a) & (t <= b)
        if p == 4:
            continue
        ax1.plot(x[m], y[m], color=PHASE_COLORS[p], lw=4.0 if p == 0 else 1.6, alpha=0.5 if p == 0 else 1.0,
                 label=PHASE_NAMES[p])
        ax2.plot(t[m], y[m], color=PHASE_COLORS[p], lw=1.6)
    ax1.plot(x[0], y[0], "k^", ms=6, label="start")
    ax1.plot(x[-1], y[-1], "kv", ms=6, label="touchdown")
    c = 0.5 * (x.min() + x.max())
    half = max(5.0, 0.6 * np.ptp(x))
    ax1.set_xlim(c - half, c + half)
    ax1.set_xlabel("x [m]")
    ax1.set_ylabel("y [m] (altitude)")
    ax1.set_title("trajectory in the vertical plane", fontsize=9)
    ax1.legend(loc="lower right", fontsize=8)
    ax1.grid(True, alpha=0.3)
    _time_axes([ax2], run)
    ax2.set_ylabel("y [m] (altitude)")
    ax2.set_title("altitude vs time", fontsize=9)
    return _finish(fig, run, 7, "Vertical ascending-descending trajectory", out, "vertical_trajectory")


def _equilibrium(run: Run, out: Path, number: int, scenario: str) -> Path:
    fig, axs = _new(3, 1, size=(8.0, 8.0))
    t = run["t"]
    axs[0].plot(t, run["q3"], color="tab:blue", lw=1.3, label="q3 (6DOF)")
    axs[0].plot(t, _q3_e(run), color="k", lw=1.0, ls="--", label="q3_e (equilibrium)")
    axs[0].set_ylabel("q3 [-]")
    axs[1].plot(t, run["throttle"], color="tab:blue", lw=1.3, label="dt (6DOF)")
    axs[1].plot(t, run["throttle_trim"], color="k", lw=1.0, ls="--", label="dt_e (equilibrium)")
    axs[1].set_ylabel("dT [-] (fraction of T0)")
    axs[2].plot(t, _deg(run["gimbal_n"]), color="tab:blue", lw=1.3, label="dnt (6DOF)")
    axs[2].plot(t, _deg(run["gimbal_n_trim"]), color="k", lw=1.0, ls="--", label="dnt_e (equilibrium)")
    axs[2].set_ylabel("dn [deg]")
    for ax in axs:
        ax.legend(loc="best", fontsize=8)
    # q3 is flat in scenario 1 (0.7071); keep the axis readable rather than a 1e-16 zoom.
    for ax, (lo, hi) in ((axs[0], (0.69, 0.725)), (axs[2], (-1.0, 1.0))):
        y0, y1 = ax.get_ylim()
        if y1 - y0 < hi - lo:
            ax.set_ylim(min(y0, lo), max(y1, hi))
    _time_axes(axs, run)
    return _finish(fig, run, number, f"Equilibrium commands and q3 component, {scenario} scenario\n"
                   "equilibrium of eqs. (40)-(41) (q3_e, dt_e, dnt_e) vs 6DOF integration (q3, dt, dnt)",
                   out, "equilibrium")


def fig08(run: Run, out: Path) -> Path:
    """Figure 8: equilibrium commands and q3, scenario 1."""
    return _equilibrium(run, out, 8, "first")


def _two(run: Run, out: Path, number: int, title: str, slug: str, top, bottom) -> Path:
    fig, axs = _new(2, 1, size=(8.0, 6.5))
    t = run["t"]
    for ax, (series, ylabel) in zip(axs, (top, bottom)):
        for y, lab, kw in series:
            ax.plot(t, y, label=lab, **kw)
        ax.set_ylabel(ylabel)
        ax.legend(loc="best", fontsize=8)
    _time_axes(axs, run)
    return _finish(fig, run, number, title, out, slug)


def _vy_y(run: Run, out: Path, number: int) -> Path:
    return _two(run, out, number, "Vertical velocity and altitude", "vertical_velocity_altitude",
                ([(run["vy"], "Vy", dict(color="tab:blue", lw=1.3)),
                  (run["vy_ref"], "Vy_d (guidance reference)", dict(color="k", lw=0.9, ls="--"))], "Vy [m/s]"),
                ([(run["y"], "y", dict(color="tab:blue", lw=1.3))], "y [m]"))


def fig13(run: Run, out: Path) -> Path:
    """Figure 13: vertical velocity Vy and altitude y vs t, scenario 1."""
    return _vy_y(run, out, 13)


def fig14(run: Run, out: Path) -> Path:
    """Figure 14: thrust throttling command dT vs t, scenario 1."""
    fig, (ax,) = _new(size=(8.0, 4.8))
    t = run["t"]
    ax.plot(t, run["throttle_cmd"], color="tab:blue", lw=1.2, label="dT command")
    ax.plot(t, run["throttle"], color="tab:orange", lw=1.0, alpha=0.8, label="dT actual (after tau_T = 0.5 s lag)")
    ax.plot(t, run["throttle_trim"], color="k", lw=0.9, ls="--", label="dt_e (equilibrium)")
    ax.set_ylabel("dT [-] (fraction of T0)")
    ax.set_ylim(-0.03, 1.05)
    ax.legend(loc="lower left", fontsize=8)
    _time_axes([ax], run)
    return _finish(fig, run, 14, "Diagram of the thrust throttling command dT", out, "throttle")


def fig15(run: Run, out: Path) -> Path:
    """Figure 15: vertical trajectory with horizontal flight, y vs x."""
    return _trajectory(run, out, 15, "Vertical trajectory with horizontal flight", "trajectory")


def fig16(run: Run, out: Path) -> Path:
    """Figure 16: equilibrium commands and q3, scenario 2."""
    return _equilibrium(run, out, 16, "second")


def fig19(run: Run, out: Path) -> Path:
    """Figure 19: vertical velocity Vy and altitude y vs t, scenario 2."""
    return _vy_y(run, out, 19)


def fig20(run: Run, out: Path) -> Path:
    """Figure 20: horizontal velocity Vx and abscissa x vs t."""
    return _two(run, out, 20, "Horizontal velocity and horizontal coordinate", "horizontal_velocity_x",
                ([(run["vx"], "Vx", dict(color="tab:blue", lw=1.3)),
                  (run["vx_ref"], "Vx_d (guidance reference)", dict(color="k", lw=0.9, ls="--"))], "Vx [m/s]"),
                ([(run["x"], "x", dict(color="tab:blue", lw=1.3))], "x [m]"))


def fig21(run: Run, out: Path) -> Path:
    """Figure 21: velocity components Vx, Vy, Vz along the local frame."""
    fig, (ax,) = _new(size=(8.0, 4.8))
    t = run["t"]
    ax.plot(t, run["vx"], color="tab:blue", lw=1.3, label="Vx")
    ax.plot(t, run["vy"], color="tab:orange", lw=1.3, label="Vy")
    ax.plot(t, run["vz"], color="tab:green", lw=1.3, label="Vz")
    ax.set_ylabel("velocity [m/s] (local frame)")
    ax.legend(loc="lower left", fontsize=8)
    _time_axes([ax], run)
    return _finish(fig, run, 21, "Velocity components along the local frame", out, "velocity_components")


def _pitch_axes(ax, run: Run) -> None:
    t = run["t"]
    ax.plot(t, _te_deg(run), color="tab:blue", lw=1.2, label="te (achieved pitch)")
    ax.plot(t, _deg(run["pitch_ref"]), color="k", lw=1.0, ls="--", label="ted (desired pitch)")
    ax.set_ylabel("pitch angle [deg]")
    ax.legend(loc="lower left", fontsize=8)


def fig22(run: Run, out: Path) -> Path:
    """Figure 22: desired pitch ted vs achieved pitch te [deg]."""
    fig, (ax,) = _new(size=(8.0, 4.8))
    _pitch_axes(ax, run)
    _time_axes([ax], run)
    return _finish(fig, run, 22, "Diagram of the pitch angle: ted - desired pitch angle; te - achieved pitch angle",
                   out, "pitch")


def fig23(run: Run, out: Path) -> Path:
    """Figure 23: detail of Figure 22 on the horizontal phase, where the trim pitch drifts below 90 deg."""
    fig, (ax,) = _new(size=(8.0, 4.8))
    _pitch_axes(ax, run)
    _time_axes([ax], run)
    t, hz = run["t"], run["phase"] == 1
    if np.any(hz):
        t0, t1 = t[hz][0], t[hz][-1]
        ted = _deg(run["pitch_ref"][hz])
        pad = max(0.3, float(np.ptp(ted)))
        ax.set_xlim(t0 - 0.03 * (t1 - t0), t1 + 0.03 * (t1 - t0))
        ax.set_ylim(ted.min() - pad, max(ted.max(), 90.0) + pad)
        ax.axhline(90.0, color="0.5", lw=0.7)
    return _finish(fig, run, 23, "Diagram of the pitch angle: ted - desired; te - achieved (detail: horizontal phase)",
                   out, "pitch_detail")


def fig24(run: Run, out: Path) -> Path:
    """Figure 24: longitudinal commands dT and dn."""
    return _two(run, out, 24, "Longitudinal commands: dT - thrust throttling command; dn - pitch deflection command",
                "longitudinal_commands",
                ([(run["throttle_cmd"], "dT command", dict(color="tab:blue", lw=1.2)),
                  (run["throttle_trim"], "dt_e (equilibrium)", dict(color="k", lw=0.9, ls="--"))],
                 "dT [-] (fraction of T0)"),
                ([(_deg(run["gimbal_n_cmd"]), "dn command", dict(color="tab:blue", lw=1.0)),
                  (_deg(run["gimbal_n_trim"]), "dn_e (equilibrium)", dict(color="k", lw=0.9, ls="--"))],
                 "dn [deg]"))


def fig25(run: Run, out: Path) -> Path:
    """Figure 25: pitch te and incidence alfa [deg]."""
    fig, (ax,) = _new(size=(8.0, 4.8))
    t = run["t"]
    ax.plot(t, _te_deg(run), color="tab:blue", lw=3.0, alpha=0.6, label="te (pitch)")
    ax.plot(t, _alfa_deg(run), color="tab:red", lw=1.2,
            label=f"alfa (incidence: body x axis to V - W; blank where |V - W| < {MIN_AIRSPEED_MPS:g} m/s)")
    ax.set_ylabel("angle [deg]")
    ax.set_ylim(-5.0, 190.0)
    ax.set_yticks(np.arange(0.0, 181.0, 30.0))
    ax.legend(loc="lower right", fontsize=8)
    _time_axes([ax], run)
    return _finish(fig, run, 25, "Diagram of the pitch angle (te) and the incidence angle (alfa)", out, "incidence")


def _lateral(run: Run, out: Path, number: int, title: str, slug: str) -> Path:
    fig, axs = _new(3, 1, size=(8.0, 7.5))
    t = run["t"]
    axs[0].plot(t, run["z"], color="tab:blue", lw=1.3, label="z")
    axs[0].set_ylabel("z [m] (lateral)")
    axs[1].plot(t, run["vz"], color="tab:blue", lw=1.1, label="Vz")
    axs[1].set_ylabel("Vz [m/s]")
    for comp, col in (("x", "tab:blue"), ("y", "tab:orange"), ("z", "tab:green")):
        w = run[f"wind_{comp}"]
        if np.any(np.abs(w) > 1e-12):
            axs[2].plot(t, w, color=col, lw=1.0, label=f"W{comp}")
    axs[2].set_ylabel("wind [m/s] (local frame)")
    y0, y1 = axs[2].get_ylim()  # a uniform wind is a flat line: show it against zero
    axs[2].set_ylim(min(y0, -0.25), max(y1, 0.25))
    axs[2].axhline(0.0, color="0.5", lw=0.7)
    for ax in axs:
        ax.legend(loc="best", fontsize=8)
    w = np.stack([run["wind_x"], run["wind_y"], run["wind_z"]], axis=1)
    active = np.any(np.abs(w - np.median(w, axis=0)) > 1e-9, axis=1)
    if np.any(active) and not np.all(active):  # the turbulence layer crossings
        first = True
        for on, a, b in phase_spans(t, active.astype(int)):
            if not on:
                continue
            for ax in axs:
                ax.axvspan(a, b, color="purple", alpha=0.12, lw=0,
                           label="in turbulence layer" if (first and ax is axs[2]) else None)
            first = False
        axs[2].legend(loc="best", fontsize=8)
    _time_axes(axs, run)
    return _finish(fig, run, number, title, out, slug)


def fig28(run: Run, out: Path) -> Path:
    """Figure 28: influence of the uniform lateral wind on z and Vz."""
    return _lateral(run, out, 28, "Influence of lateral wind on the lateral coordinate (z) and velocity (Vz)",
                    "lateral_wind")


def fig29(run: Run, out: Path) -> Path:
    """Figure 29: influence of a turbulence layer on z and Vz."""
    return _lateral(run, out, 29, "Influence of turbulence on the lateral coordinate (z) and lateral velocity (Vz)",
                    "turbulence")


FIGURES: dict[int, Callable[[Run, Path], Path]] = {
    7: fig07, 8: fig08, 13: fig13, 14: fig14,
    15: fig15, 16: fig16, 19: fig19, 20: fig20, 21: fig21, 22: fig22, 23: fig23, 24: fig24, 25: fig25,
    28: fig28, 29: fig29,
}


def write_figures(run: Run | str | Path, out_dir: str | Path | None = None,
                  figures: Iterable[int] | None = None) -> list[Path]:
    """Draw the figures of one run; returns the written PNG paths.

    ``run`` is a :class:`Run` or a run folder; ``out_dir`` defaults to
    ``<run folder>/figures``; ``figures`` (paper figure numbers) defaults to
    :func:`default_figures`.  Asking for a figure that does not apply to the
    run (e.g. Figure 22 of a vertical flight) raises ValueError.
    """
    if not isinstance(run, Run):
        run = load_run(run)
    out = Path(out_dir) if out_dir is not None else run.path / "figures"
    nums = default_figures(run) if figures is None else tuple(figures)
    ok = applicable_figures(run)
    bad = [n for n in nums if n not in ok]
    if bad:
        raise ValueError(f"figure(s) {', '.join(map(str, bad))} do not apply to run {run.name} "
                         f"({mission_kind(run)} scenario, wind: {wind_kind(run) or 'none'}); "
                         f"applicable: {', '.join(map(str, ok))}")
    return [FIGURES[n](run, out) for n in nums]


# --------------------------------------------------------------------------
# The paper set

PAPER_SCENARIOS = ("case1", "case2", "case2_wind", "case2_turbulence")


def scenarios_dir() -> Path:
    """The repository's scenarios/ (src/<layer>/ltv_tools/ -> the checkout root), else ./scenarios."""
    here = Path(__file__).resolve().parents[4] / "scenarios"
    return here if here.is_dir() else Path.cwd() / "scenarios"


def fly_to_folder(scenario: str | Path, run_dir: str | Path) -> dict:
    """Fly a scenario in process (ltv_assembly.build / ltv_engines.inprocess) and write its run folder.

    Returns the summary.
    """
    from ltv_assembly.build import build
    from ltv_assembly.scenario import load
    from ltv_engines.inprocess import fly
    from ltv_engines.summary import summarise, write_outputs

    cfg = load(scenario)
    seed = cfg["run"]["seed"]
    system, rngs = build(cfg, seed)
    result = fly(system, rngs, record_every=cfg["run"]["record_every"])
    summary = summarise(cfg, system, result, "inprocess", seed)
    write_outputs(Path(run_dir), summary, result)
    return summary


def paper_figures(out_dir: str | Path, scenarios: Sequence[str] = PAPER_SCENARIOS,
                  log: Callable[[str], None] | None = None) -> list[Path]:
    """Fly the paper's cases and draw Figures 7, 8, 13-16, 19-25, 28, 29 into ``out_dir``.

    Run folders go to ``out_dir/runs/<scenario>``; the PNGs to ``out_dir``.
    """
    out = Path(out_dir)
    written: list[Path] = []
    for name in scenarios:
        src = Path(name)
        if not src.suffix:
            src = scenarios_dir() / f"{name}.yaml"
        run_dir = out / "runs" / src.stem
        summary = fly_to_folder(src, run_dir)
        if log:
            td = summary["touchdown"]
            tail = f" T={td['time_s']:.2f} s V={td['speed_mps']:.3f} m/s" if td else ""
            log(f"flew {src.stem}: {summary['status']}{tail} -> {run_dir}")
        written += write_figures(run_dir, out)
    return written
