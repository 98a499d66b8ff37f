"""Suite-wide set-up."""
from __future__ import annotations

import signal

# A shell starts background jobs (`make test &`) with SIGINT ignored, and an ignored signal stays
# ignored across exec: the Ctrl-C tests' `ltv` processes would then never see their SIGINT.  With
# a handler here, every child starts with the default disposition, as from a terminal.
signal.signal(signal.SIGINT, signal.default_int_handler)

# The longest files first (measured with --durations): with the suite on two processes, one file
# per process at a time, a long file picked up last keeps one process busy while the other idles.
LONGEST_FIRST = ("test_faults.py", "test_montecarlo.py", "test_ros_graph.py", "test_newcomer.py", "test_batch.py",
                 "test_c_gnc.py", "test_flights.py", "test_example_repo.py", "test_viz.py", "test_envelope.py",
                 "test_bit_identity.py", "test_replay.py", "test_integrity.py", "test_planner.py", "test_api.py")


def pytest_collection_modifyitems(session, config, items):
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: a file's own order is kept
