"""``ltv linearize SCENARIO``: eigenvalues of the linear models along a flown trajectory.

Flies the scenario in process (``ltv_assembly.build.build`` + ``ltv_engines.inprocess.fly``, the
scenario's own noise settings; case1/case2 have none) and, every ``--step``
seconds of the history, linearises the plant at the base movement the guidance
was tracking there (paper section 3): mass and altitude of the vehicle, the
reference velocity (V_x only in the horizontal phase, as the trim of
``ltv_gnc.guidance``), the trim q3, delta_T, delta_n of (40)-(42).  For each
channel of the phase -- longitudinal ascending/descending (Table 3/4) or
horizontal (Table 5/6), and lateral (Table 7/8) -- it records the eigenvalues of

* ``open``: A (Figures 9, 11, 17: a complex pair with positive real part);
* ``paper``: A - B K with the paper's gains k1..k9 (k10 = 0.7) in the structure of
  Tables 9-11 (Figures 10, 12, 18);
* ``lqr``: A - B K with this project's fixed LQR gains (``ltv_gnc.lqr.design_gains``,
  synthesised once at ``DESIGN_POINTS`` and mapped to k1..k10 by the paper's rules);
* ``lqr_pointwise``: A - B K with the unconstrained LQR gain recomputed at the point;
* ``paper_actuators``, ``lqr_actuators``: the closed loops with the actuator lags
  of eq. (25)/(34) added (the paper's design neglects them, eq. (64)).

Writes ``eigenvalues.csv`` (time_s, phase, channel, loop, index, re, im),
``gains.csv`` and PNG plots into ``--out`` (default runs/<name>-linearize) and
prints a summary: the largest real part per channel and loop.  Exit code 1 if any
closed loop has an eigenvalue with Re >= 0 at some sample.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import NamedTuple

import numpy as np

from .common import BAD_INPUT_ROW, EXIT_FAILED, EXIT_OK, SET_HELP, exit_codes_help, load_vehicle_scenario

LOOPS = ("open", "paper", "lqr", "lqr_pointwise", "paper_actuators", "lqr_actuators")
PAPER_FIGURES = {"vertical": (9, 10), "lateral": (11, 12), "horizontal": (17, 18)}
"""The paper's figures of each channel: (open loop A, closed loop A - BK)."""
CHANNEL_TITLE = {
    "vertical": "longitudinal, ascending/descending (Table 3)",
    "horizontal": "longitudinal, horizontal evolution (Table 5)",
    "lateral": "lateral (Table 7)",
}


class Sample(NamedTuple):
    time_s: float
    phase: int
    channels: tuple
    point: object  # ltv_gnc.linear.BasePoint


def sample_points(history: np.ndarray, step_s: float = 1.0) -> list[Sample]:
    """Base points along a flight history (columns ``ltv_engines.inprocess.HISTORY_FIELDS``), one every ``step_s``."""
    from ltv_engines.inprocess import HISTORY_FIELDS
    from ltv_gnc.guidance import Phase
    from ltv_gnc.linear import BasePoint

    col = {n: i for i, n in enumerate(HISTORY_FIELDS)}
    out = []
    next_t = 0.0
    for row in history:
        t = row[col["t"]]
        if t + 1e-9 < next_t:
            continue
        next_t = t + step_s
        phase = Phase(int(row[col["phase"]]))
        if phase == Phase.TOUCHDOWN:
            continue
        horizontal = phase == Phase.HORIZONTAL
        pitch = row[col["pitch_ref"]]
        pt = BasePoint(vx=row[col["vx_ref"]] if horizontal else 0.0, vy=row[col["vy_ref"]],
                       altitude_m=max(row[col["y"]], 0.0), mass_kg=row[col["mass"]], q3=math.sin(pitch / 2.0),
                       throttle=row[col["throttle_trim"]], gimbal_n_rad=row[col["gimbal_n_trim"]])
        out.append(Sample(float(t), int(phase), ("horizontal" if horizontal else "vertical", "lateral"), pt))
    return out


def eigen_traces(model, samples: list[Sample], design: dict, weights=None) -> list[tuple]:
    """Rows (time_s, phase, channel, loop, index, re, im) for every sample, channel and loop."""
    from ltv_gnc import lqr as L
    from ltv_gnc.linear import actuator_time_constants, with_actuator_lags

    weights = weights or L.DEFAULT_WEIGHTS
    taus = actuator_time_constants(model)
    rows = []
    for smp in samples:
        for ch in smp.channels:
            lin = L.channel_model(model, smp.point, ch)
            k_paper = L.structured_gain_matrix(ch, L.PAPER_GAINS, smp.point)
            k_lqr = L.structured_gain_matrix(ch, design[ch], smp.point)
            q, r = L.weight_matrices(lin, ch, weights)
            k_point = L.lqr(lin.A, lin.B, q, r).K
            aug = with_actuator_lags(lin, taus)
            pad = np.zeros((lin.B.shape[1], lin.B.shape[1]))
            mats = {
                "open": lin.A,
                "paper": L.closed_loop_matrix(lin.A, lin.B, k_paper),
                "lqr": L.closed_loop_matrix(lin.A, lin.B, k_lqr),
                "lqr_pointwise": L.closed_loop_matrix(lin.A, lin.B, k_point),
                "paper_actuators": L.closed_loop_matrix(aug.A, aug.B, np.hstack([k_paper, pad])),
                "lqr_actuators": L.closed_loop_matrix(aug.A, aug.B, np.hstack([k_lqr, pad])),
            }
            for loop in LOOPS:
                ev = np.linalg.eigvals(mats[loop])
                ev = ev[np.lexsort((ev.imag, ev.real))]
                for i, e in enumerate(ev):
                    rows.append((smp.time_s, smp.phase, ch, loop, i, float(e.real), float(e.imag)))
    return rows


def summarise_traces(rows: list[tuple]) -> dict:
    """{(channel, loop): (max Re, time of it, max |Im| of the eigenvalues with Re > 0)}."""
    out: dict = {}
    for t, _, ch, loop, _, re, im in rows:
        key = (ch, loop)
        best = out.get(key)
        if best is None or re > best[0]:
            out[key] = (re, t, best[2] if best else 0.0)
        if re > 1e-9:
            b = out[key]
            out[key] = (b[0], b[1], max(b[2], abs(im)))
    return out


def write_csv(path: Path, rows: list[tuple]) -> None:
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(("time_s", "phase", "channel", "loop", "index", "re_per_s", "im_rad_per_s"))
        for t, ph, ch, loop, i, re, im in rows:
            w.writerow((f"{t:.3f}", ph, ch, loop, i, f"{re:.9g}", f"{im:.9g}"))


def plot_channel(path: Path, name: str, channel: str, rows: list[tuple]) -> None:
    """Complex plane (open loop, closed loop with the paper's and the LQR gains) and Re(lambda) vs time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sel = [r for r in rows if r[2] == channel]
    if not sel:
        return
    fig, axes = plt.subplots(2, 2, figsize=(13, 9), layout="constrained")
    t_all = np.array([r[0] for r in sel])
    vmin, vmax = float(t_all.min()), float(t_all.max())
    f_open, f_closed = PAPER_FIGURES[channel]
    panels = (("open", f"open loop: eigenvalues of A (paper Figure {f_open})"),
              ("paper", f"closed loop A - BK, paper's gains (paper Figure {f_closed})"),
              ("lqr", "closed loop A - BK, LQR gains (fixed)"))
    sc = None
    for ax, (loop, title) in zip(axes.ravel()[:3], panels):
        pts = np.array([(r[0], r[5], r[6]) for r in sel if r[3] == loop])
        sc = ax.scatter(pts[:, 1], pts[:, 2], c=pts[:, 0], s=8, cmap="viridis", vmin=vmin, vmax=vmax)
        ax.axvline(0.0, color="k", lw=0.8)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_xlabel("Re(lambda) [1/s]")
        ax.set_ylabel("Im(lambda) [rad/s]")
        ax.grid(True, alpha=0.3)
        if loop != "open":  # a linear axis on the slow eigenvalues; the fast real ones are counted, not squeezed
            lo = float(np.percentile(pts[:, 1], 10))
            left = min(lo * 1.1, -0.5)
            far = int(np.sum(pts[:, 1] < left))
            ax.set_xlim(left, max(0.2, 0.05 * abs(left)))
            if far:
                title += f"\n({far} fast real eigenvalue samples left of {left:.1f} 1/s not shown; min " \
                         f"{pts[:, 1].min():.1f} 1/s)"
        ax.set_title(title, fontsize=9)
    fig.colorbar(sc, ax=axes, label="time [s] (scatter panels)", shrink=0.6)
    ax = axes.ravel()[3]
    # the paper's gains drawn last, thick and on top (zorder): the LQR lines run close to them and would hide them
    styles = {"open": ("tab:red", "-", 1.2, 2), "lqr": ("tab:green", "-", 1.0, 3),
              "lqr_pointwise": ("tab:olive", ":", 1.0, 3), "lqr_actuators": ("tab:green", "--", 1.0, 3),
              "paper": ("tab:blue", "-", 2.6, 5), "paper_actuators": ("tab:blue", "--", 2.0, 4)}
    for loop in sorted(LOOPS, key=lambda lp: styles[lp][3]):
        by_t: dict = {}
        for r in sel:
            if r[3] == loop:
                by_t[r[0]] = max(by_t.get(r[0], -np.inf), r[5])
        ts = sorted(by_t)
        color, ls, lw, z = styles[loop]
        ax.plot(ts, [by_t[t] for t in ts], color=color, ls=ls, lw=lw, zorder=z, alpha=0.9,
                label=loop + (" (paper Fig. %d)" % (f_open if loop == "open" else f_closed)
                              if loop in ("open", "paper") else ""))
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("max Re(lambda) [1/s]")
    ax.set_title("largest real part along the trajectory")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.suptitle(f"{name}: {CHANNEL_TITLE[channel]}")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def cmd_linearize(args) -> int:
    from ltv_assembly.build import build, nominal_model
    from ltv_engines.inprocess import fly
    from ltv_gnc import lqr as L

    cfg = load_vehicle_scenario(args.scenario, args.set, "ltv linearize")
    out = Path(args.out) if args.out else Path("runs") / f"{cfg['name']}-linearize"
    out.mkdir(parents=True, exist_ok=True)
    system, rngs = build(cfg)
    result = fly(system, rngs)
    model = nominal_model(cfg)
    design = L.design_gains(model)
    samples = sample_points(result.history, args.step)
    rows = eigen_traces(model, samples, design)
    write_csv(out / "eigenvalues.csv", rows)
    with open(out / "gains.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(("set", *L.PAPER_GAINS.as_dict()))
        w.writerow(("paper", *L.PAPER_GAINS.as_dict().values()))
        for ch, g in design.items():
            w.writerow((f"lqr_{ch}", *(f"{v:.6g}" for v in g.as_dict().values())))
    channels = [c for c in L.CHANNELS if any(c in s.channels for s in samples)]
    for ch in channels:
        plot_channel(out / f"eigenvalues_{ch}.png", cfg["name"], ch, rows)
    summary = summarise_traces(rows)
    print(f"# eigenvalues along {cfg['name']} ({len(samples)} samples every {args.step:g} s, "
          f"flight {result.sim_time_s:.1f} s)")
    print(f"{'channel':<12s}{'loop':<17s}{'max Re [1/s]':>14s}{'at t [s]':>10s}{'|Im| of Re>0':>14s}")
    unstable = False
    for ch in channels:
        for loop in LOOPS:
            re, t, im = summary[(ch, loop)]
            print(f"{ch:<12s}{loop:<17s}{re:14.5f}{t:10.1f}{im:14.5f}")
            if loop != "open" and re >= 0.0:
                unstable = True
    print("gains (LQR, fixed, paper's rules): " + "; ".join(
        f"{ch}: " + ", ".join(f"{k}={getattr(design[ch], k):.3f}" for k in L.CHANNEL_GAINS[ch]) for ch in L.CHANNELS))
    print(f"output: {out}")
    return EXIT_FAILED if unstable else EXIT_OK


def add_parser(sub) -> None:
    p = sub.add_parser("linearize", help="eigenvalues of the linear models (Tables 3-8) along a scenario's trajectory",
                       epilog=exit_codes_help((EXIT_OK, "done: every closed loop is stable"),
                                              (EXIT_FAILED, "done, and a closed loop is unstable (listed)"),
                                              BAD_INPUT_ROW))
    p.add_argument("scenario", help="scenario YAML file, e.g. scenarios/case1.yaml")
    p.add_argument("--out", help="output folder (default runs/<name>-linearize)")
    p.add_argument("--step", type=float, default=1.0, help="sampling interval along the trajectory [s] (default 1)")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help=SET_HELP)
    p.set_defaults(func=cmd_linearize)
