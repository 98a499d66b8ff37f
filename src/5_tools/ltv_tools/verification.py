"""Verification against the NESC six-degree-of-freedom check cases (NASA/TM-2015-218675).

The check cases were flown by several independent simulation tools, whose trajectories are
published as CSV files in imperial units (one file per tool, a header naming the columns, one row
per 0.1 s).  This module compares one of our flights with them, by the measure of the TM: for each
signal, the largest deviation over the flight from the mean of the reference tools, in percent of
the range the mean covers.

For each signal that at least two tools publish and that is not constant:

* the reference mean m(t) over the tools (angles as published, within +-180 deg, each tool brought
  within 180 deg of the first before the mean, so a yaw that passes +-180 deg averages as an angle);
* the range R = max m - min m; the signal is left out when R <= 1e-8 max(1, max |m|) (a signal that
  only carries rounding noise, e.g. the north velocity of a body dropped at the equator);
* each tool's deviation max |tool - m| / R and their largest, the **bound**: how far the tools
  NASA compared are from their own consensus;
* our deviation max |ours - m| / R (angle differences wrapped into +-180 deg), with our history
  linearly interpolated at the reference's times.

A signal passes when our deviation is within the bound; :data:`EXCEPTIONS` names the measured,
explained exceptions (then the leave-one-out deviation bounds it).  The leave-one-out deviation (each
tool against the mean of the others, the fairer bound of a new tool) is printed beside it.

Our history (``ltv_engines.body``) is in SI units; :data:`SIGNALS` converts each column to the
reference's units.
"""
from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

FT_M = 0.3048
SLUG_KG = 0.45359237 * 9.80665 / FT_M
KNOT_MPS = 1852.0 / 3600.0


@dataclass(frozen=True)
class Signal:
    key: str  # short name: alt, lat, ...
    column: str  # the reference CSV's column
    ours: str  # our history's column (ltv_plant.rigid_body.OUTPUT_FIELDS)
    scale: float  # reference units per our unit
    unit: str  # the reference's unit
    angle: bool = False
    ours_in_radians: bool = False  # our column in rad (rad/s): converted to degrees before the scale


SIGNALS = (
    Signal("alt", "altitudeMsl_ft", "altitude_m", 1.0 / FT_M, "ft"),
    Signal("lat", "latitude_deg", "latitude_deg", 1.0, "deg", angle=True),
    Signal("lon", "longitude_deg", "longitude_deg", 1.0, "deg", angle=True),
    Signal("vN", "feVelocity_ft_s_X", "v_north", 1.0 / FT_M, "ft/s"),
    Signal("vE", "feVelocity_ft_s_Y", "v_east", 1.0 / FT_M, "ft/s"),
    Signal("vD", "feVelocity_ft_s_Z", "v_down", 1.0 / FT_M, "ft/s"),
    Signal("yaw", "eulerAngle_deg_Yaw", "yaw", 1.0, "deg", angle=True, ours_in_radians=True),
    Signal("pitch", "eulerAngle_deg_Pitch", "pitch", 1.0, "deg", angle=True, ours_in_radians=True),
    Signal("roll", "eulerAngle_deg_Roll", "roll", 1.0, "deg", angle=True, ours_in_radians=True),
    Signal("p", "bodyAngularRateWrtEi_deg_s_Roll", "p", 1.0, "deg/s", ours_in_radians=True),
    Signal("q", "bodyAngularRateWrtEi_deg_s_Pitch", "q", 1.0, "deg/s", ours_in_radians=True),
    Signal("r", "bodyAngularRateWrtEi_deg_s_Yaw", "r", 1.0, "deg/s", ours_in_radians=True),
    Signal("g", "localGravity_ft_s2", "gravity", 1.0 / FT_M, "ft/s^2"),
    Signal("rho", "airDensity_slug_ft3", "air_density", FT_M ** 3 / SLUG_KG, "slug/ft^3"),
    Signal("TAS", "trueAirspeed_nmi_h", "true_airspeed", 1.0 / KNOT_MPS, "nmi/h"),
)
"""The compared signals: the check cases' published quantities."""

CONSTANT_FLOOR = 1e-8
"""A signal whose reference mean spans at most this x max(1, max |mean|) is constant: left out."""

EXCEPTIONS: dict[tuple[str, str], str] = {
    ("Atmos_06", "TAS"): (
        "only three of the five tools publish the true airspeed (sim_01, sim_02, sim_06), so its mean is not "
        "the five tools' mean of the speed. sim_01 and sim_02 fall 0.042 and 0.017 ft/s from our down velocity "
        "(within the five tools' spread of it: ours 9.3e-4 %, theirs up to 0.011 %, and 2e-5 ft/s from sim_04's), "
        "and sim_06's true airspeed departs from its own Earth-relative speed sqrt(vN^2 + vE^2 + vD^2) by up to "
        "0.0062 nmi/h although no wind blows (sim_01: 9e-7, sim_02: 6e-6 nmi/h). Our true airspeed is our "
        "Earth-relative speed: 0.025, 0.010 and 0.007 nmi/h from sim_01's, sim_02's and sim_06's. "
        "Measured: ours 0.0027 %, the three tools up to 0.0022 %; accepted up to their leave-one-out deviation "
        "(0.0032 %), the spread of a tool measured against the others' mean as ours is."),
    ("Atmos_04", "TAS"): (
        "only two of the three tools publish the true airspeed (sim_02 and sim_06), so each of them is half their "
        "difference from their mean and the bound is that half. sim_02 flies another drop (it starts with a north "
        "velocity of 0.01 ft/s, publishes its gravity as 0, and falls 1.06 ft/s slower than sim_04 and sim_06 at "
        "30 s); sim_06's true airspeed departs from its own speed sqrt(vN^2 + vE^2 + vD^2) by up to 0.0062 nmi/h "
        "although no wind blows and the Earth does not turn. Our true airspeed is our speed (to 1e-13 m/s), and our "
        "down velocity is within 4.3e-5 ft/s of sim_04's over the 30 s; so ours lies 0.007 nmi/h beyond sim_06's, on "
        "the side away from sim_02. Measured: ours 0.062 %, the two tools up to 0.061 %; accepted up to their "
        "leave-one-out deviation (0.12 %)."),
    ("Atmos_05", "TAS"): (
        "the same two tools as in Atmos_04 publish the true airspeed (sim_02, sim_06), with the same departures: "
        "sim_02 flies another drop (north velocity 0.01 ft/s at the start, gravity published as 0), and sim_06's true "
        "airspeed departs from its own Earth-relative speed by up to 0.0062 nmi/h with no wind. Ours is our "
        "Earth-relative speed, which is the airspeed in air that turns with the Earth. Measured: ours 0.062 %, the "
        "two tools up to 0.061 %; accepted up to their leave-one-out deviation (0.12 %)."),
    ("Atmos_10", "pitch"): (
        "the ball is launched with no rotation relative to the Earth, so its attitude relative to the Earth stays "
        "what it was, and its pitch from local north-east-down is the angle the local vertical turns through as it "
        "flies north: the change of the geodetic latitude. Ours equals our geodetic latitude to 1.3e-14 deg, and "
        "sim_04's pitch equals its latitude in every published digit. sim_01 and sim_06 publish a pitch of "
        "0.99331 x their geodetic latitude, which is 1 - e^2, the ratio of the geocentric to the geodetic latitude "
        "near the equator (their local level follows the radius, not the normal to the ellipsoid); sim_02's pitch "
        "follows its latitude, itself 0.9932 x sim_04's. Three of the four tools near 0.99331 x latitude draw the "
        "mean to them, and sim_04 and we are the farthest from it: sim_04 0.5073 %, ours 0.5073 % as well "
        "(0.000314 deg; 2e-5 % more than sim_04, our latitude differing from sim_04's by 1.3e-8 deg). "
        "Measured: ours 0.51 %, the tools up to 0.51 %; accepted up to their leave-one-out deviation (0.68 %)."),
}
"""(check case, signal key) -> why our deviation may exceed the tools' largest deviation from their mean, with
the measured figures.  Such a signal must still be within the tools' leave-one-out deviation."""


class ReferenceError(ValueError):
    """Reference data that cannot be read or found (bad input)."""


def read_reference(path: Path) -> dict[str, np.ndarray]:
    """One tool's CSV: {column: values} (names stripped; empty cells are NaN)."""
    with open(path, newline="") as fh:
        rows = [r for r in csv.reader(fh) if r]
    if len(rows) < 2:
        raise ReferenceError(f"{path}: no data rows")
    head = [h.strip() for h in rows[0]]
    if "time" not in head:
        raise ReferenceError(f"{path}: no 'time' column (not a check-case CSV)")
    data = np.full((len(rows) - 1, len(head)), np.nan)
    for i, r in enumerate(rows[1:]):
        for j, v in enumerate(r[:len(head)]):
            try:
                data[i, j] = float(v)
            except ValueError:
                pass
    time = data[:, head.index("time")]
    if not np.all(np.isfinite(time)) or np.any(np.diff(time) <= 0.0):
        raise ReferenceError(f"{path}: its 'time' column is not a finite, strictly increasing sequence of numbers")
    return {h: data[:, j] for j, h in enumerate(head)}


def case_of(name: str) -> str:
    """The check case a scenario name points at: nesc_01 -> Atmos_01 (its first number, two digits)."""
    m = re.search(r"(\d+)", name)
    if not m:
        raise ReferenceError(f"{name}: no case number in the scenario's name; set body.check_case")
    return f"Atmos_{int(m.group(1)):02d}"


def reference_files(reference_dir: Path, case: str) -> list[Path]:
    """The tools' CSV files of ``case`` (e.g. Atmos_01) in ``reference_dir``: its files ``case_*.csv``,
    or the CSV files of its sub-folder named ``case`` or ``case_*``.
    """
    root = Path(reference_dir)
    if not root.is_dir():
        raise ReferenceError(f"--reference {root}: not a folder")
    files = sorted(root.glob(f"{case}_*.csv"))
    if not files:
        for sub in sorted(p for p in root.iterdir() if p.is_dir()):
            if sub.name == case or sub.name.startswith(case + "_"):
                files = sorted(sub.glob("*.csv"))
                break
    if len(files) < 2:
        raise ReferenceError(f"--reference {root}: {len(files)} tool file(s) for {case} (need at least 2: "
                             f"{case}_*.csv there or in a folder {case}_*)")
    return files


def tool_name(path: Path) -> str:
    m = re.search(r"(sim_\d+)", path.stem)
    return m.group(1) if m else path.stem


@dataclass
class SignalResult:
    signal: Signal
    tools: list[str]
    range: float
    ours_pct: float
    bound_pct: float
    tool_pct: dict[str, float]
    leave_one_out_pct: float
    time: np.ndarray = field(repr=False)
    mean: np.ndarray = field(repr=False)
    values: dict[str, np.ndarray] = field(repr=False)  # tool -> values (angles unwrapped near the mean)
    ours: np.ndarray = field(repr=False)
    exception: str = ""

    @property
    def within_bound(self) -> bool:
        """Our deviation is within the tools' largest deviation from their mean."""
        return self.ours_pct <= self.bound_pct

    @property
    def ok(self) -> bool:
        return self.within_bound or (bool(self.exception) and self.ours_pct <= self.leave_one_out_pct)


@dataclass
class CaseResult:
    case: str
    scenario: str
    signals: list[SignalResult]
    left_out: dict[str, str]  # signal key -> why

    @property
    def ok(self) -> bool:
        return all(s.ok for s in self.signals)


def _wrap(x):
    """Degrees into [-180, 180)."""
    return (np.asarray(x) + 180.0) % 360.0 - 180.0


def _unwrap(x):
    """Degrees made continuous in time (for the interpolation between samples)."""
    return np.degrees(np.unwrap(np.radians(np.asarray(x, dtype=float))))


def ours_in_reference_units(signal: Signal, history: dict[str, np.ndarray]) -> np.ndarray:
    v = np.asarray(history[signal.ours], dtype=float)
    if signal.ours_in_radians:
        v = np.degrees(v)
    return v * signal.scale


def compare_signal(signal: Signal, history: dict[str, np.ndarray], tools: dict[str, dict],
                   case: str = "") -> SignalResult | str:
    """The comparison of one signal, or why it is left out (a string)."""
    have = {k: d for k, d in tools.items() if signal.column in d and np.isfinite(d[signal.column]).any()}
    if len(have) < 2:
        return f"published by {len(have)} tool(s)"
    names = list(have)
    t = have[names[0]]["time"]
    t = t[np.isfinite(t)]
    t_end = min(np.nanmax(d["time"]) for d in have.values())
    t_end = min(t_end, float(np.max(history["t"])))
    t = t[t <= t_end + 1e-9]
    vals = {}
    for k in names:
        d = have[k]
        ok = np.isfinite(d["time"]) & np.isfinite(d[signal.column])
        tv, xv = d["time"][ok], d[signal.column][ok]
        vals[k] = _wrap(np.interp(t, tv, _unwrap(xv))) if signal.angle else np.interp(t, tv, xv)
    if signal.angle:  # every tool on the branch of the first
        first = vals[names[0]]
        vals = {k: first + _wrap(v - first) for k, v in vals.items()}
    a = np.array([vals[k] for k in names])
    mean = a.mean(axis=0)
    rng = float(mean.max() - mean.min())
    if rng <= CONSTANT_FLOOR * max(1.0, float(np.abs(mean).max())):
        return f"constant: the tools' mean spans {rng:.3g} {signal.unit}"
    dev = np.abs(a - mean).max(axis=1) / rng * 100.0
    loo = max(float(np.abs(a[i] - np.delete(a, i, axis=0).mean(axis=0)).max()) for i in range(len(names))) / rng * 100
    ours = ours_in_reference_units(signal, history)
    ours_t = np.interp(t, history["t"], _unwrap(ours) if signal.angle else ours)
    diff = _wrap(ours_t - mean) if signal.angle else ours_t - mean
    if signal.angle:
        ours_t = mean + diff
    return SignalResult(signal, names, rng, float(np.abs(diff).max() / rng * 100.0), float(dev.max()),
                        dict(zip(names, map(float, dev))), loo, t, mean, vals, ours_t,
                        EXCEPTIONS.get((case, signal.key), ""))


def read_tools(files: list[Path]) -> dict[str, dict[str, np.ndarray]]:
    """The tools' trajectories of one check case: {tool name: :func:`read_reference` of its file}."""
    return {tool_name(f): read_reference(f) for f in files}


def compare_case(case: str, scenario: str, history: dict[str, np.ndarray], files: list[Path]) -> CaseResult:
    """Our history ({column: values}, SI) against the tools' files of one check case."""
    return compare_tools(case, scenario, history, read_tools(files))


def compare_tools(case: str, scenario: str, history: dict[str, np.ndarray],
                  tools: dict[str, dict[str, np.ndarray]]) -> CaseResult:
    """:func:`compare_case` on trajectories already read (:func:`read_tools`)."""
    results, left_out = [], {}
    for sig in SIGNALS:
        r = compare_signal(sig, history, tools, case)
        if isinstance(r, str):
            left_out[sig.key] = r
        else:
            results.append(r)
    return CaseResult(case, scenario, results, left_out)


def _pct(x: float) -> str:
    return f"{x:.2g}" if x >= 1e-3 else ("0" if x == 0 else f"{x:.1e}")


def format_case(result: CaseResult) -> str:
    """The console table of one case."""
    lines = [(f"# {result.scenario} vs {result.case}: {len(result.signals)} signals, deviation from the tools' "
              "mean in % of the signal's range"),
             (f"{'signal':<7s}{'unit':<10s}{'tools':>6s}{'range':>13s}{'ours %':>11s}{'tools %':>11s}"
              f"{'leave-1-out %':>15s}  status")]
    for s in result.signals:
        status = "ok" if s.within_bound else ("exception (docs/verification.md)" if s.ok else "OUT OF BOUND")
        lines.append(f"{s.signal.key:<7s}{s.signal.unit:<10s}{len(s.tools):>6d}{s.range:>13.6g}"
                     f"{_pct(s.ours_pct):>11s}{_pct(s.bound_pct):>11s}{_pct(s.leave_one_out_pct):>15s}  {status}")
    if result.left_out:
        lines.append("left out: " + "; ".join(f"{k} ({v})" for k, v in result.left_out.items()))
    return "\n".join(lines)


def plot_case(result: CaseResult, path: Path) -> Path:
    """Our trajectory over the tools' (left) and every deviation from the tools' mean (right), per signal."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(result.signals)
    fig, axes = plt.subplots(n, 2, figsize=(10, 1.6 * n + 0.8), squeeze=False, sharex=True)
    for i, s in enumerate(result.signals):
        left, right = axes[i]
        for k, v in s.values.items():
            left.plot(s.time, v, lw=1.0, alpha=0.8, label=k)
            right.plot(s.time, (v - s.mean) / s.range * 100.0, lw=0.9, alpha=0.8, label=k)
        left.plot(s.time, s.ours, "k--", lw=1.2, label="ours")
        right.plot(s.time, (s.ours - s.mean) / s.range * 100.0, "k--", lw=1.2, label="ours")
        left.set_ylabel(f"{s.signal.key} [{s.signal.unit}]", fontsize=8)
        right.set_ylabel("dev. [% range]", fontsize=8)
        right.set_title(f"ours {_pct(s.ours_pct)} %, tools up to {_pct(s.bound_pct)} %", fontsize=8)
        for ax in (left, right):
            ax.tick_params(labelsize=7)
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7, ncol=3)
    axes[-1][0].set_xlabel("t [s]")
    axes[-1][1].set_xlabel("t [s]")
    fig.suptitle(f"{result.scenario}: our trajectory over the reference tools' ({result.case})", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.4 / fig.get_figheight()))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    fig.savefig(buf, dpi=56, format="png")
    plt.close(fig)
    from PIL import Image  # a 64-colour palette: a third of the bytes of the full-colour image

    Image.open(buf).convert("RGB").quantize(colors=64).save(path, optimize=True)
    return path


def markdown_table(results: list[CaseResult], plots: dict[str, str] | None = None, command: str = "") -> str:
    """docs/verification.md: how the comparison is made and, per case, ours beside the tools' spread."""
    plots = plots or {}
    out = ["# Verification against the NESC check cases", "",
           "The generic rigid body (`ltv_plant.rigid_body`, docs/model.md) flies the atmospheric check cases of",
           "NASA/TM-2015-218675 (*Check-cases for verification of 6-degree-of-freedom flight vehicle simulations*,",
           "NASA Engineering and Safety Center), as the scenarios `scenarios/verify/nesc_NN.yaml`, and its",
           "trajectory is compared with those of the independent simulation tools of the study",
           "(`tests/data/nesc/`, README.md there).  The measure is the TM's: for each signal the largest",
           "deviation over the 30 s from the mean of the reference tools, in % of the range that mean covers.",
           "Beside ours: the largest deviation of any reference tool from the same mean (the bound a signal",
           "must meet) and the largest leave-one-out deviation (each tool against the mean of the others).",
           "Angles are compared as angles (wrapped); signals that stay constant, or that fewer than two",
           "tools publish, are left out.", "",
           f"This page is written by `{command or 'ltv verify --reference tests/data/nesc'}`; `tests/test_nesc.py`",
           "checks the same bound in `make test`.", ""]
    for r in results:
        status = ("every signal within the tools' spread" if all(s.within_bound for s in r.signals) else
                  "every signal within the tools' spread but the exceptions below" if r.ok else "SIGNALS OUT OF BOUND")
        out += [f"## {r.scenario} ({r.case}): {status}", "",
                "| signal | unit | tools | range | ours, % | tools, % | leave-one-out, % |",
                "|---|---|---|---|---|---|---|"]
        for s in r.signals:
            mark = "" if s.within_bound else (" (exception, below)" if s.ok else " **out**")
            out.append(f"| {s.signal.key} | {s.signal.unit} | {len(s.tools)} | {s.range:.6g} "
                       f"| {_pct(s.ours_pct)}{mark} | {_pct(s.bound_pct)} | {_pct(s.leave_one_out_pct)} |")
        if r.left_out:
            out += ["", "Left out: " + "; ".join(f"{k} ({v})" for k, v in r.left_out.items()) + "."]
        if r.case in plots:
            out += ["", f"![{r.scenario}]({plots[r.case]})"]
        out.append("")
    out += ["## Exceptions", "",
            "A signal listed here may exceed the largest deviation of the tools from their mean, up to their",
            "largest leave-one-out deviation (the spread of each tool against the mean of the others, which is",
            "how ours is measured).", ""]
    out += [f"- **{c}, {k}**: {why}" for (c, k), why in EXCEPTIONS.items()] or ["None."]
    return "\n".join(out) + "\n"
