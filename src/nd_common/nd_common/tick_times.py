"""Per-tick compute times in bounded memory (no ROS): overall figures and per-window percentiles.

A node ticks 1000 times a second for as long as a run lasts; keeping every sample would grow its
memory without bound (about 30 MB an hour as Python floats). ``TickTimes`` keeps, instead, a fixed
log-spaced histogram for the whole run's percentiles (bins 0.5 % wide, so a percentile is within
0.5 % of the exact one) and, per wall-clock window, the window's own percentiles (the soak compares
the first and the last minutes).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

MIN_MS, MAX_MS, BINS = 1e-4, 1e5, 4200  # log-spaced: ratio (1e9)^(1/4200) = 1.0049 per bin


class TickTimes:
    """Compute times of one node's ticks: histogram of the run + percentiles per ``window_s``."""

    def __init__(self, window_s: float = 10.0, clock: Callable[[], float] = time.monotonic) -> None:
        self.window_s = window_s
        self._clock = clock
        self._edges = np.geomspace(MIN_MS, MAX_MS, BINS + 1)
        self._counts = np.zeros(BINS + 2, dtype=np.int64)  # + underflow and overflow bins
        self.count = 0
        self.total_ms = 0.0
        self.max_ms = 0.0
        self._window: list[float] = []
        self._start = clock()
        self._window_start = self._start
        self.windows: list[dict[str, float]] = []

    def add(self, seconds: float) -> None:
        ms = seconds * 1e3
        self.count += 1
        self.total_ms += ms
        self.max_ms = max(self.max_ms, ms)
        self._counts[int(np.searchsorted(self._edges, ms, side="right"))] += 1
        self._window.append(ms)
        now = self._clock()
        if now - self._window_start >= self.window_s:
            self._close_window(now)

    def _close_window(self, now: float) -> None:
        if self._window:
            values = np.asarray(self._window)
            p50, p95, p99 = np.percentile(values, (50, 95, 99))
            self.windows.append({"end_s": now - self._start, "ticks": int(values.size), "p50_ms": float(p50),
                                 "p95_ms": float(p95), "p99_ms": float(p99), "max_ms": float(values.max())})
        self._window = []
        self._window_start = now

    def percentile(self, q: float) -> float:
        """The q-th percentile (0..100) of the whole run, from the histogram (bin centre, geometric)."""
        if not self.count:
            return float("nan")
        rank = q / 100.0 * (self.count - 1)
        index = int(np.searchsorted(np.cumsum(self._counts), rank, side="right"))
        if index == 0:
            return MIN_MS
        if index > BINS:
            return self.max_ms
        return float(np.sqrt(self._edges[index - 1] * self._edges[index]))

    def summary(self) -> dict[str, Any]:
        """The stats-file figures (as before: mean, p50, p95, max in ms) plus the windows so far."""
        if not self.count:
            return {}
        self._close_window(self._clock())
        return {"ticks_timed": self.count, "compute_ms_mean": self.total_ms / self.count,
                "compute_ms_p50": self.percentile(50), "compute_ms_p95": self.percentile(95),
                "compute_ms_p99": self.percentile(99), "compute_ms_max": self.max_ms,
                "compute_window_s": self.window_s, "compute_windows": list(self.windows)}
