"""The speed goals of issue 14, one table for every benchmark (``tools/bench_*.py``, ``make bench``).

Benchmarks, not tests: each figure is printed beside its goal with ``met`` or ``MISSED``; nothing
fails.  ``verdict(name, value)`` is the text printed."""
from __future__ import annotations

GOALS = {
    "ROS lockstep real-time factor": (20.0, ">="),
    "real-time GNC jitter p99 ms": (1.0, "<"),
    "in-process real-time factor": (300.0, ">="),
    "batch us per member-tick at 1000 members": (2.0, "<="),
    "500-member campaign, 2 workers, wall s": (8.0, "<="),
    "10000-member campaign wall s": (120.0, "<="),
}


def verdict(name: str, value: float) -> str:
    goal, sense = GOALS[name]
    ok = {">=": value >= goal, "<=": value <= goal, "<": value < goal}[sense]
    return f"[goal {sense} {goal:g}: {'met' if ok else 'MISSED'}]"
