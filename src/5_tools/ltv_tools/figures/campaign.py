"""The figures of a campaign: trajectory beams (Figures 30-35) and the touchdown scatter and histograms.

Drawn from the campaign's rows or columns (:mod:`ltv_tools.campaigns.rows`) and the trajectories of
its first members, beside the paper's Tables 13-14 where they apply.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import numpy as np

from ltv_plant.mission import MissionKind
from ltv_tools.campaigns.rows import columns_of
from ltv_tools.campaigns.statistics import ROW_KEY, STATS_KEYS


def detail_windows(cfg: dict) -> dict:
    """Details A and B of Figures 33-34 (case 2): the two corners of the trajectory in the vertical plane.

    A: the end of the ascent and the start of the horizontal flight, around (0, y_d);
    B: the stop over x_d and the start of the descent, around (x_d, y_d).  The window
    spans the reference ramps (V^2 / a) plus margins.
    """
    m = cfg["mission"]
    v, yd, xd = m["speed_mps"], m["altitude_m"], m["distance_m"]
    av = m["vertical_reference_accel_mps2"] or 1.0
    ah = m["horizontal_reference_accel_mps2"] or 1.0
    ramp_y, ramp_x = v * v / (2 * av), v * v / ah
    return {"A": ((-3.0, ramp_x + 10.0), (yd - ramp_y - 10.0, yd + 3.0)),
            "B": ((xd - ramp_x - 10.0, xd + 5.0), (yd - ramp_y - 20.0, yd + 3.0))}


def covariance_ellipse(x: Sequence[float], z: Sequence[float], k: float, n: int = 120) -> np.ndarray:
    """Points (n, 2) of the k-sigma ellipse of the sample covariance of (x, z) around their mean.

    Along each principal axis the half-length is k times the standard deviation along it
    (eigen-decomposition of the 2x2 sample covariance, ddof = 1).
    """
    pts = np.column_stack([np.asarray(x, float), np.asarray(z, float)])
    mean = pts.mean(axis=0)
    cov = np.cov(pts, rowvar=False, ddof=1)
    vals, vecs = np.linalg.eigh(cov)
    a = np.linspace(0.0, 2.0 * math.pi, n)
    circle = np.column_stack([np.cos(a), np.sin(a)])
    return mean + k * (circle * np.sqrt(np.maximum(vals, 0.0))) @ vecs.T


def plot_touchdown(out_dir: Path, summary: dict, rows) -> list[str]:
    """Touchdown scatter (X, Z) with the target, the mean and the 1-sigma / 3-sigma ellipses; histograms of
    T, V, X, Z with their empirical CDFs and the paper's mean +- std where a table applies.

    ``rows``: the campaign's rows, or its columns (:func:`columns_of`).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = rows if isinstance(rows, dict) else columns_of(rows)
    landed = (cols["status"] == "landed") & ~np.isnan(cols["X_m"])
    if int(landed.sum()) < 3:
        return []
    name, n = summary["scenario"], int(landed.sum())
    paper = summary.get("paper")
    x = cols["X_m"][landed]
    z = cols["Z_m"][landed]
    tx, tz = summary["target"]["x_m"], summary["target"]["z_m"]
    written = []
    fig, ax = plt.subplots(figsize=(6.5, 6))
    ax.scatter(z, x, s=8, alpha=0.6, color="tab:blue", label=f"touchdown points ({n} landed)")
    for k, style in ((1.0, "-"), (3.0, "--")):
        e = covariance_ellipse(x, z, k)
        ax.plot(e[:, 1], e[:, 0], style, color="tab:blue", lw=1.2, label=f"{k:g}-sigma ellipse (this work)")
    ax.plot([z.mean()], [x.mean()], "o", color="tab:blue", mfc="white", ms=7, label="mean landing point")
    ax.plot([tz], [tx], "+", color="black", ms=16, mew=2, label=f"target ({tx:g}, {tz:g}) m")
    if paper:
        px, pz = paper["X"], paper["Z"]
        a = np.linspace(0, 2 * math.pi, 120)
        for k, style in ((1.0, "-"), (3.0, "--")):
            ax.plot(pz["mean"] + k * pz["std"] * np.sin(a), px["mean"] + k * px["std"] * np.cos(a), style,
                    color="tab:orange", lw=1.0, label=f"{k:g}-sigma, {paper['table'].split(' (')[0]} (axes only)")
        ax.plot([pz["mean"]], [px["mean"]], "s", color="tab:orange", ms=6, label="paper mean")
    ax.set_xlabel("Z [m] (local frame, to the right)")
    ax.set_ylabel("X [m] (local frame, launch direction)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7, loc="best")
    ax.set_title(f"{name}: touchdown points and dispersion ellipses ({n} landed of {summary['runs']})", fontsize=9)
    fig.tight_layout()
    path = out_dir / "touchdown_scatter.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    written.append(path.name)

    labels = {"T": ("touchdown time T", "s"), "V": ("touchdown speed V", "m/s"), "X": ("touchdown X", "m"),
              "Z": ("touchdown Z", "m")}
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    for ax, key in zip(axes.flat, STATS_KEYS):
        v = np.sort(cols[ROW_KEY[key]][landed])
        ax.hist(v, bins=max(5, min(40, int(math.sqrt(n)) + 1)), color="tab:blue", alpha=0.6,
                label=f"this work: {v.mean():.3f} +- {v.std(ddof=1):.3f}")
        ax.set_xlabel(f"{labels[key][0]} [{labels[key][1]}]")
        ax.set_ylabel("members")
        cdf = ax.twinx()
        cdf.plot(v, np.arange(1, v.size + 1) / v.size, color="tab:blue", lw=1.2)
        cdf.set_ylim(0, 1.02)
        cdf.set_ylabel("empirical CDF", fontsize=8)
        if paper:
            m, s = paper[key]["mean"], paper[key]["std"]
            ax.axvline(m, color="tab:orange", lw=1.5, label=f"{paper['table'].split(' (')[0]}: {m} +- {s}")
            ax.axvspan(m - s, m + s, color="tab:orange", alpha=0.15)
        ax.legend(fontsize=7, loc="upper left")
        ax.grid(True, lw=0.3)
    fig.suptitle(f"{name}: touchdown statistics over {n} landed members (histograms, CDF lines)", fontsize=10)
    fig.tight_layout()
    path = out_dir / "touchdown_histograms.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    written.append(path.name)
    return written


def plot_beams(out_dir: Path, cfg: dict, rows: Sequence[dict], trajectories: Sequence[np.ndarray]) -> list[str]:
    """Trajectory beams: lateral view y(x) (Fig. 30/32), top view z(x) (Fig. 31/35), details A/B (Fig. 33/34)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    horizontal = cfg["mission"]["kind"] == MissionKind.HORIZONTAL
    name = cfg["name"]
    figs = {"lateral": "Figure 32" if horizontal else "Figure 30", "top": "Figure 35" if horizontal else "Figure 31"}
    written = []

    cmap = plt.get_cmap("viridis")
    n_rows = max(len(rows), 1)

    def beam(ax, i_x, i_y, xlim=None, ylim=None):
        # one colour per member (a few members stay distinguishable; many make a beam)
        for j, (row, tr) in enumerate(zip(rows, trajectories)):
            if tr.shape[0] == 0:
                continue
            ok = row["status"] == "landed"
            ax.plot(tr[:, i_x], tr[:, i_y], lw=0.6 if n_rows <= 50 else 0.4, alpha=0.7 if n_rows <= 50 else 0.35,
                    color=cmap(j / n_rows) if ok else "tab:red")
        if xlim:
            ax.set_xlim(*xlim)
        if ylim:
            ax.set_ylim(*ylim)
        ax.grid(True, lw=0.3)

    n_bad = sum(1 for r in rows if r["status"] != "landed")
    note = f"{len(rows)} runs" + (f", {n_bad} not landed (red)" if n_bad else "")
    for key, (i_x, i_y, ylabel, title) in {
        "lateral": (1, 2, "y [m]", "lateral view (vertical plane)"),
        "top": (1, 3, "z [m]", "top view (horizontal plane)"),
    }.items():
        fig, ax = plt.subplots(figsize=(7, 5))
        beam(ax, i_x, i_y)
        ax.set_xlabel("x [m]")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{name}: trajectory beam, {title} ({figs[key]}); {note}", fontsize=9)
        if key == "lateral" and horizontal:  # where the details A and B (Figures 33-34) are
            from matplotlib.patches import Rectangle

            for label, (xl, yl) in detail_windows(cfg).items():
                ax.add_patch(Rectangle((xl[0], yl[0]), xl[1] - xl[0], yl[1] - yl[0], fill=False, lw=1.0,
                                       ls="--", color="tab:red"))
                ax.annotate(f"detail {label}", (xl[0], yl[1]), xytext=(0, 4), textcoords="offset points",
                            fontsize=8, color="tab:red")
        if key == "top":
            spread = [float(np.ptp(tr[:, 3])) for tr in trajectories if tr.shape[0]]
            if spread:
                ax.text(0.01, 0.01, f"z spread within members up to {max(spread):.3f} m", transform=ax.transAxes,
                        fontsize=7, color="0.3")
        path = out_dir / f"beam_{key}.png"
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
        written.append(path.name)
    if horizontal:
        for key, (xlim, ylim) in detail_windows(cfg).items():
            fig, ax = plt.subplots(figsize=(6, 5))
            beam(ax, 1, 2, xlim, ylim)
            ax.set_xlabel("x [m]")
            ax.set_ylabel("y [m]")
            num = "Figure 33" if key == "A" else "Figure 34"
            ax.set_title(f"{name}: lateral view, detail {key} ({num}); {note}", fontsize=9)
            path = out_dir / f"beam_detail_{key}.png"
            fig.tight_layout()
            fig.savefig(path, dpi=120)
            plt.close(fig)
            written.append(path.name)
    # the members' spread, which the beams at the scale of the flight draw as one line
    series = [tr for tr in trajectories if tr.shape[0] > 1]
    n = min((tr.shape[0] for tr in series), default=0)
    if len(series) >= 2 and n > 1:
        stack = np.stack([tr[:n] for tr in series])  # (members, n, [t, x, y, z]); same sampling for all
        mean = stack.mean(axis=0)
        fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
        for ax, i, label in zip(axes, (1, 2, 3), ("x", "y", "z")):
            for j in range(stack.shape[0]):
                ax.plot(mean[:, 0], stack[j, :, i] - mean[:, i], lw=0.5, alpha=0.6, color=cmap(j / len(series)))
            ax.set_ylabel(f"{label} - mean {label} [m]", fontsize=8)
            ax.grid(True, lw=0.3)
        axes[-1].set_xlabel("t [s] (until the first member touches down)")
        fig.suptitle(f"{name}: spread of the {len(series)} members about their mean trajectory", fontsize=10)
        fig.tight_layout()
        path = out_dir / "beam_spread.png"
        fig.savefig(path, dpi=120)
        plt.close(fig)
        written.append(path.name)
    return written
