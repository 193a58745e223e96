"""A stop request from SIGINT / SIGTERM, taken at a loop boundary instead of mid-callback.

Python's default SIGINT handler raises KeyboardInterrupt at whatever bytecode runs next, e.g.
between a publish and its count, so a node stopped by the orchestrator could report one message
fewer than it sent. With :func:`stop_on_signals` the handler only sets a flag; the spin loop checks
it between callbacks, so a callback always runs to its end.
"""

from __future__ import annotations

import signal
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopFlag:
    """Set by a stop signal; ``signal_name`` says which one came first."""

    def __init__(self) -> None:
        self.requested = False
        self.signal_name = ""

    def __call__(self, signum: int, _frame: FrameType | None) -> None:
        if not self.requested:
            self.signal_name = signal.Signals(signum).name
        self.requested = True


@contextmanager
def stop_on_signals(flag: StopFlag, install: bool = True) -> Iterator[StopFlag]:
    """Route SIGINT and SIGTERM to ``flag`` while the block runs (main thread only), then restore
    the previous handlers. ``install=False`` leaves the handlers alone (an embedding caller's own)."""
    previous = {signum: signal.signal(signum, flag) for signum in STOP_SIGNALS} if install else {}
    try:
        yield flag
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
