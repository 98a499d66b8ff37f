"""``ltv report RUN_DIR``: one offline HTML page per run -- the summary and the paper-style figures.

The page (``RUN_DIR/report/index.html`` by default) needs nothing but the
files next to it: the PNG figures are written into the same folder and linked
relatively, the style is inline, nothing is fetched from the network.  The
figures are those of :mod:`ltv_tools.figures` that apply to the run; their data
come from ``history.csv`` (in-process runs) or, for a ROS run folder that has
only ``run.mcap``, from the recording (:func:`ltv_tools.replay.history_from_recording`,
also saved as ``history.csv`` next to the page).
"""
from __future__ import annotations

import html
import json
import math
from pathlib import Path
from typing import Iterable

HEADLINE = (
    ("scenario", "scenario"), ("status", "status"), ("touchdown.time_s", "touchdown time T [s]"),
    ("touchdown.speed_mps", "touchdown speed V [m/s]"), ("touchdown.vertical_speed_mps", "vertical speed [m/s]"),
    ("touchdown.horizontal_speed_mps", "horizontal speed [m/s]"), ("touchdown.x_m", "touchdown X [m]"),
    ("touchdown.z_m", "touchdown Z [m]"), ("landing_error_m", "landing error [m]"),
    ("max_accel_mps2", "max acceleration [m/s^2]"), ("fuel_used_kg", "fuel used [kg]"),
    ("sim_time_s", "simulated time [s]"), ("wall_time_s", "wall time [s]"), ("real_time_factor", "real-time factor"),
    ("engine", "engine"), ("mode", "mode"), ("gnc", "GNC"), ("seed", "seed"), ("failure", "failure"),
)

CSS = """
body { font-family: system-ui, -apple-system, 'Segoe UI', sans-serif; margin: 2em auto; max-width: 1100px;
       color: #222; padding: 0 1em; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; } h2 { font-size: 1.2em; margin-top: 2em; border-bottom: 1px solid #ddd; }
table { border-collapse: collapse; margin: 0.5em 0; } td, th { padding: 0.25em 0.8em; border-bottom: 1px solid #eee;
       text-align: left; vertical-align: top; } th { background: #f6f6f6; }
td.num { font-variant-numeric: tabular-nums; }
.status-landed { color: #1a7f37; font-weight: bold; } .status-other { color: #b42318; font-weight: bold; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { color: #555; font-size: 0.9em; } .note { color: #666; font-size: 0.9em; }
pre { background: #f8f8f8; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }
"""


class ReportError(ValueError):
    """A folder that cannot be reported on (no summary, no history, no recording)."""


def _get(d: dict, dotted: str):
    for part in dotted.split("."):
        if not isinstance(d, dict) or part not in d:
            return None
        d = d[part]
    return d


def _fmt(v) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if math.isnan(v) or math.isinf(v):
            return str(v)
        return f"{v:.6g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.3e}"
    if isinstance(v, (dict, list)):
        return json.dumps(v)
    return str(v)


def _flatten(d: dict, prefix: str = "") -> Iterable[tuple[str, object]]:
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict) and v and all(not isinstance(x, dict) or len(x) < 12 for x in v.values()):
            yield from _flatten(v, key + ".")
        else:
            yield key, v


def load_run_any(run_dir: Path):
    """(figures.Run, source note, derived history table or None) of a run folder."""
    from . import figures as F
    from .replay import RecordingError, history_from_recording, open_recording

    summary = {}
    if (run_dir / "summary.json").is_file():
        summary = json.loads((run_dir / "summary.json").read_text())
    if (run_dir / "history.csv").is_file():
        return F.load_run(run_dir), "history.csv", None, summary
    mcap = run_dir / "run.mcap"
    if not mcap.is_file():
        raise ReportError(f"{run_dir}: neither history.csv nor run.mcap (not a run folder written by 'ltv run')")
    try:
        rec = open_recording(mcap)
    except RecordingError as exc:
        raise ReportError(str(exc)) from None
    table, info = history_from_recording(rec)
    if info["rows"] < 2:
        raise ReportError(f"{mcap}: fewer than 2 ticks of /ltv/truth/state in the recording")
    note = f"run.mcap ({info['rows']} ticks)"
    if info["missing_topics"]:
        note += f"; not recorded: {', '.join(info['missing_topics'])} (their columns are empty)"
    if not rec.complete:
        note += f"; the recording is damaged ({rec.damage}): only its readable part is shown"
    return F.run_from_history(table, summary, path=run_dir), note, table, summary


def build_report(run_dir: str | Path, out_dir: str | Path | None = None,
                 figures: Iterable[int] | None = None) -> Path:
    """Write the report of ``run_dir`` into ``out_dir`` (default ``RUN_DIR/report``); returns index.html."""
    from . import figures as F
    from .replay import write_history_csv

    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ReportError(f"{run_dir}: no such run folder")
    out = Path(out_dir) if out_dir is not None else run_dir / "report"
    out.mkdir(parents=True, exist_ok=True)
    run, source, table, summary = load_run_any(run_dir)
    if table is not None:
        write_history_csv(table, out / "history.csv")
    numbers = tuple(figures) if figures is not None else F.applicable_figures(run)
    drawn, failed = [], []
    for n in numbers:
        try:
            drawn += F.write_figures(run, out, [n])
        except Exception as exc:  # noqa: BLE001 - one figure that cannot be drawn does not sink the page
            failed.append((n, f"{type(exc).__name__}: {exc}"))
    page = _html(run_dir, out, run, summary, source, drawn, failed, table is not None)
    index = out / "index.html"
    index.write_text(page, encoding="utf-8")
    return index


def _rel(path: Path, start: Path) -> str:
    import os

    return Path(os.path.relpath(path, start)).as_posix()


def _html(run_dir: Path, out: Path, run, summary: dict, source: str, drawn: list, failed: list,
          derived: bool) -> str:
    e = html.escape
    status = str(summary.get("status", "-"))
    cls = "status-landed" if status == "landed" else "status-other"
    parts = [f"<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
             f"<title>LTV run {e(run_dir.name)}</title><style>{CSS}</style></head><body>",
             f"<h1>LTV run <code>{e(run_dir.name)}</code></h1>",
             f"<p>scenario <b>{e(str(summary.get('scenario', run.scenario)))}</b> &middot; status "
             f"<span class='{cls}'>{e(status)}</span> &middot; data from {e(source)}</p>"]
    parts.append("<h2>Summary</h2><table>")
    for key, label in HEADLINE:
        v = _get(summary, key)
        if v is None and key in ("failure",):
            continue
        parts.append(f"<tr><th>{e(label)}</th><td class='num'>{e(_fmt(v))}</td></tr>")
    parts.append("</table>")
    counts = summary.get("recorded_messages")
    if counts:
        parts.append("<h2>Recorded messages</h2><table><tr><th>topic</th><th>messages</th></tr>")
        for topic, n in counts.items():
            parts.append(f"<tr><td><code>{e(topic)}</code></td><td class='num'>{e(_fmt(n))}</td></tr>")
        parts.append("</table>")
    parts.append("<h2>Figures</h2>")
    if not drawn:
        parts.append("<p class='note'>no figure could be drawn</p>")
    for p in drawn:
        rel = _rel(p, out)
        parts.append(f"<figure><a href='{e(rel)}'><img src='{e(rel)}' alt='{e(p.stem)}'></a>"
                     f"<figcaption>{e(p.name)}</figcaption></figure>")
    for n, why in failed:
        parts.append(f"<p class='note'>Figure {n} not drawn: {e(why)}</p>")
    files = [(run_dir / name) for name in ("summary.json", "scenario.yaml", "history.csv", "run.mcap", "run.rrd")]
    links = [f"<li><a href='{e(_rel(f, out))}'>{e(f.name)}</a></li>" for f in files if f.is_file()]
    if derived:
        links.append("<li><a href='history.csv'>history.csv</a> (rebuilt from run.mcap)</li>")
    parts.append("<h2>Files</h2><ul>" + "".join(links) + "</ul>")
    parts.append("<h2>Full summary</h2><table>")
    for key, v in _flatten(summary):
        parts.append(f"<tr><th><code>{e(key)}</code></th><td class='num'>{e(_fmt(v))}</td></tr>")
    parts.append("</table>")
    scen = run_dir / "scenario.yaml"
    if scen.is_file():
        parts.append(f"<details><summary>scenario.yaml</summary><pre>{e(scen.read_text())}</pre></details>")
    parts.append("</body></html>\n")
    return "\n".join(parts)
