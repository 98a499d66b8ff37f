#!/usr/bin/env python
"""Compile the model's kernels (ltv_plant.jit) into numba's on-disk cache, so that the processes a
run or the test suite starts load them instead of compiling them side by side (about 10 s of
compilation the first time on a machine; about 1 s when the cache is there already).

    .venv/bin/python tools/warm_kernels.py
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> int:
    t0 = time.perf_counter()
    from ltv_assembly.build import build
    from ltv_assembly.scenario import load
    from ltv_engines.batch import build_members, fly_batch
    from ltv_engines.inprocess import fly

    cfg = load(ROOT / "scenarios" / "case1.yaml", {"run": {"timeout_s": 1.0}})
    system, rngs = build(cfg)
    fly(system, rngs)  # the single-state kernels (Plant.prepare and Gnc.prepare, then a flight)
    systems, member_rngs = build_members(cfg, list(range(20)), disperse=True)
    fly_batch(systems, member_rngs)  # the member loops (20 members: above batch.SCALAR_BELOW)
    print(f"kernels ready in {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
