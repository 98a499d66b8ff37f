"""Benchmark of the ROS 2 graph in lockstep: real-time factor and where a tick's time goes.

    .venv/bin/python tools/bench_graph.py [SCENARIO] [--runs N] [--no-c-gnc]

Flies the scenario with the built-in Python GNC and with the C GNC of
examples/c_gnc (built here with CMake), alternately, and prints both lockstep
real-time factors side by side at the end.

Flies the scenario through the node graph (``ltv run``), then reads what each
node measured (``node-*.json``: wall time inside its callbacks, the plant's
physics and publishing time) and prints a per-tick breakdown.  What is not
inside any callback on the critical path is message transport and executor
overhead (DDS delivery, waking the next process).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def build_c_gnc(build_dir: Path) -> Path:
    """examples/c_gnc built with CMake against this venv (see examples/c_gnc/README.md)."""
    subprocess.run(["cmake", "-S", str(ROOT / "examples" / "c_gnc"), "-B", str(build_dir), f"-DLTV_VENV={sys.prefix}"],
                   check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", str(build_dir), "-j", "2"], check=True, stdout=subprocess.DEVNULL)
    return build_dir / "c_gnc"


def fly(scenario: str, label: str, run: int, gnc_cmd: str | None = None) -> float:
    """One lockstep flight; prints its breakdown and returns its real-time factor."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "run"
        cmd = [sys.executable, "-m", "ltv.cli", "run", scenario, "--out", str(out), "--quiet"]
        if gnc_cmd:
            cmd += ["--gnc-cmd", gnc_cmd]
        subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        s = json.loads((out / "summary.json").read_text())
        nodes = {p.stem.split("-", 1)[1]: json.loads(p.read_text()) for p in out.glob("node-*.json")}
    plant = nodes["plant"]
    ticks = plant["ticks"] + 1
    wall = plant["wall_time_s"]
    rtf = s["sim_time_s"] / wall
    per_tick = lambda x: 1e3 * x / ticks  # noqa: E731
    print(f"{label} run {run}: {s['status']}, {s['sim_time_s']:.2f} s of flight in {wall:.2f} s wall = "
          f"{rtf:.1f}x real time ({ticks} ticks, {per_tick(wall):.3f} ms/tick); "
          f"whole command incl. start-up and shutdown {s['graph_wall_time_s']:.1f} s")
    rows = [("plant physics (RK4, 2 substeps)", plant["physics_s"]),
            ("plant publish (clock, truth, pose)", plant["publish_s"])]
    for name in ("sensors", "gnc", "rcs", "recorder"):
        if name in nodes:  # an external GNC measures nothing for us: it is in the remainder
            rows.append((f"{name} callbacks", nodes[name]["busy_s"]))
    critical = sum(v for n, v in rows if not n.startswith("recorder"))
    rows.append(("transport + executors" + (" + external GNC" if gnc_cmd else "") + " (remainder)",
                 wall - critical))
    for name, v in rows:
        print(f"  {name:<48s} {per_tick(v):7.3f} ms/tick  {100 * v / wall:5.1f} %")
    return rtf


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario", nargs="?", default="scenarios/case1.yaml")
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--no-c-gnc", action="store_true", help="only the built-in Python GNC")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as build:
        exe = None if args.no_c_gnc else build_c_gnc(Path(build))
        results: dict[str, list[float]] = {"built-in Python GNC": [], "C GNC (examples/c_gnc)": []}
        for i in range(args.runs):  # alternated, so that a change of machine load hits both alike
            results["built-in Python GNC"].append(fly(args.scenario, "built-in Python GNC", i + 1))
            if exe is not None:
                results["C GNC (examples/c_gnc)"].append(fly(args.scenario, "C GNC", i + 1, f"exec {exe}"))
    print(f"lockstep real-time factor, {args.scenario} (mean of {args.runs} run(s) each, this machine):")
    for label, rtfs in results.items():
        if rtfs:
            print(f"  {label:<26s} {sum(rtfs) / len(rtfs):6.1f}x   runs: " + ", ".join(f"{r:.1f}x" for r in rtfs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
