"""Tick compute times in bounded memory (histogram percentiles, per-window figures); test timeouts scaled with the load."""

import numpy as np
import pytest

from nd_common.tick_times import TickTimes


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_percentiles_match_the_exact_ones_within_half_a_percent():
    rng = np.random.default_rng(0)
    samples_s = rng.lognormal(mean=np.log(1e-3), sigma=0.5, size=20_000)
    times = TickTimes(window_s=1e9)
    for s in samples_s:
        times.add(float(s))
    summary = times.summary()
    ms = samples_s * 1e3
    for q, key in ((50, "compute_ms_p50"), (95, "compute_ms_p95"), (99, "compute_ms_p99")):
        assert summary[key] == pytest.approx(np.percentile(ms, q), rel=5e-3)
    assert summary["compute_ms_mean"] == pytest.approx(ms.mean(), rel=1e-9)
    assert summary["compute_ms_max"] == pytest.approx(ms.max(), rel=1e-12)
    assert summary["ticks_timed"] == ms.size


def test_windows_hold_their_own_percentiles_and_memory_stays_bounded():
    clock = FakeClock()
    times = TickTimes(window_s=10.0, clock=clock)
    for k in range(30_000):  # 30 s at 1 kHz: 1 ms ticks, then 2 ms ticks in the last 10 s
        clock.t = k * 1e-3
        times.add(1e-3 if k < 20_000 else 2e-3)
    windows = times.summary()["compute_windows"]
    assert [round(w["p99_ms"], 6) for w in windows] == [1.0, 1.0, 2.0]
    assert len(times._window) == 0 and times._counts.size == 4202
    assert not TickTimes().summary()


def test_test_timeouts_scale_with_the_load(monkeypatch):
    from nd_common import testing

    monkeypatch.setenv(testing.TIME_SCALE_VAR, "3")
    assert testing.scaled(10.0) == 30.0
    monkeypatch.setenv(testing.TIME_SCALE_VAR, "0.5")  # never shorter than the written timeout
    assert testing.scaled(10.0) == 10.0
    monkeypatch.delenv(testing.TIME_SCALE_VAR)
    monkeypatch.setattr(testing.os, "getloadavg", lambda: (8.0, 0.0, 0.0))
    monkeypatch.setattr(testing.os, "cpu_count", lambda: 2)
    assert testing.time_scale() == 4.0  # load 8 on 2 CPUs
    monkeypatch.setattr(testing.os, "getloadavg", lambda: (100.0, 0.0, 0.0))
    assert testing.time_scale() == testing.MAX_TIME_SCALE
