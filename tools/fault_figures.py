"""Survival table and landing-error-vs-fault-size figures of docs/faults.md.

    python tools/fault_figures.py [--out DIR]      # default docs/img (PNGs) and DIR/faults_survival.md

Runs ``ltv.fault_sweep.run_sweep`` for thrust loss, a stuck gimbal (both axes, where
it is, for a duration) and a position dropout, on case 1 and case 2 with the sensor
noise of section 6.3 on (seed 0), each fault triggered on entry of each phase.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from ltv_tools import fault_sweep as fs  # noqa: E402
from ltv_assembly.scenario import load  # noqa: E402

SWEEPS = [
    ("thrust_loss", "fraction", [0.1, 0.2, 0.3, 0.4], {}),
    ("gimbal_stuck", "duration_s", [1.0, 4.0, 16.0], {"axis": "both"}),
    ("position_dropout", "duration_s", [1.0, 4.0, 16.0], {}),
]
"""Values per sweep: few, because the shared 2-core machine flies slowly; every value above the
first failure of a phase is skipped (assumed more severe)."""
CASES = ("case1", "case2")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default=str(ROOT / "docs" / "img"))
    ap.add_argument("--only", help="kind to run (default all)")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    for kind, param, values, base in SWEEPS:
        if args.only and kind != args.only:
            continue
        for case in CASES:
            cfg = load(ROOT / "scenarios" / f"{case}.yaml", {"sensors": {"enabled": True}})
            with tempfile.TemporaryDirectory() as tmp:
                r = fs.run_sweep(cfg, Path(tmp), kind, param, values, None, base, progress=True,
                                 stop_at_failure=True)
                (out / f"faults_{case}_{kind}.png").write_bytes((Path(tmp) / "sweep.png").read_bytes())
            r.pop("rows", None)
            results[f"{case}/{kind}"] = r
            print(fs.describe(r), flush=True)
            (out / f"faults_survival{'_' + args.only if args.only else ''}.json").write_text(
                json.dumps(results, indent=2) + "\n")
    (out / f"faults_survival{'_' + args.only if args.only else ''}.json").write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
