"""Suite-wide set-up."""
from __future__ import annotations

import signal

# A shell starts background jobs (`make test &`) with SIGINT ignored, and an ignored signal stays
# ignored across exec: the Ctrl-C tests' `ltv` processes would then never see their SIGINT.  With
# a handler here, every child starts with the default disposition, as from a terminal.
signal.signal(signal.SIGINT, signal.default_int_handler)
