"""Benchmark: one neuro-adaptive controller update (forward pass + tuning laws + integration,
with the guards and torque limits of Controller.compute), in microseconds per call.

Cases: the three-link arm (N = 3, one network, L = 10) and Atlas's 28 joints in the five networks
of thesis table 8.1 (legs 6 + 6 joints with L = 8, arms 6 + 6 with L = 10, body 4 with L = 10).
Median of many calls timed one by one with time.perf_counter; each case with the fused kernels
(nac.kernel fused, the default) and with the numpy reference (nac.kernel numpy).

    python bench/bench_control.py [--calls 20000] [--json]     # writes bench/results/control.json
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np
from results_io import write_results

from nd_control.nac import NacGains, NeuroAdaptiveController, hidden_layer, network_input, tuning_laws
from nd_control.network_table import ATLAS_NETWORKS, NetworkRow, numbered_networks


def make(networks: tuple[NetworkRow, ...], integrator: str, kernel: str = "fused") -> NeuroAdaptiveController:
    names, groups = numbered_networks(networks)
    n = len(names)
    gains = NacGains(kv=np.full(n, 50.0), lam=np.full(n, 5.0), kz=0.01, zb=10.0, f=200.0, g=50.0, kappa=0.01)
    return NeuroAdaptiveController(names, np.full(n, 1e3), groups, gains, integrator=integrator, kernel=kernel)


def time_compute(controller: NeuroAdaptiveController, calls: int, dt_s: float = 1e-3) -> list[float]:
    n = controller.n_joints
    rng = np.random.default_rng(0)
    signals = rng.normal(scale=0.1, size=(64, 5, n))
    timings = []
    for k in range(calls + 200):
        q, qdot, q_d, qdot_d, qddot_d = signals[k % 64]
        start = time.perf_counter()
        controller.compute(k * dt_s, q, qdot, q_d, qdot_d, qddot_d)
        elapsed = time.perf_counter() - start
        if k >= 200:  # warm-up
            timings.append(elapsed)
    return timings


def time_core(n_joints: int, hidden: int, calls: int) -> list[float]:
    """The bare equations of one network: eq. 7.5, 7.10, 7.25-7.26 and an Euler step."""
    rng = np.random.default_rng(1)
    v_hat = rng.uniform(-0.1, 0.1, (1 + 5 * n_joints, hidden))
    w_hat = np.zeros((hidden + 1, n_joints))
    signals = rng.normal(scale=0.1, size=(64, 5, n_joints))
    timings = []
    for k in range(calls):
        e, edot, q_d, qdot_d, qddot_d = signals[k % 64]
        start = time.perf_counter()
        x = network_input(e, edot, q_d, qdot_d, qddot_d)
        r = edot + 5.0 * e
        sigma, slope = hidden_layer(v_hat, x)
        w_hat.T @ sigma
        w_dot, v_dot = tuning_laws(w_hat, v_hat, x, r, sigma, slope, 200.0, 50.0, 0.01)
        w_hat = w_hat + 1e-3 * w_dot
        v_hat = v_hat + 1e-3 * v_dot
        timings.append(time.perf_counter() - start)
    return timings


def summary(timings: list[float]) -> dict[str, float]:
    us = np.array(timings) * 1e6
    return {"median_us": float(statistics.median(us)), "p90_us": float(np.percentile(us, 90)),
            "min_us": float(us.min()), "calls": len(us)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--calls", type=int, default=20000)
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    args = parser.parse_args()
    results = {}
    for kernel in ("fused", "numpy"):  # the compiled kernels, then the numpy reference (nac.kernel)
        for integrator in ("euler", "heun"):
            results[f"three_link N=3 L=10 {integrator} {kernel}"] = summary(
                time_compute(make((("arm", 3, 10),), integrator, kernel), args.calls))
            results[f"atlas N=28 in 5 networks {integrator} {kernel}"] = summary(
                time_compute(make(ATLAS_NETWORKS, integrator, kernel), args.calls // 4))
    results["core equations, one network N=3 L=10"] = summary(time_core(3, 10, args.calls))
    write_results("control", {"nac_update": results})
    if args.json:
        print(json.dumps(results, indent=2))
        return
    print(f"{'case':45s} {'median us':>10s} {'p90 us':>8s} {'min us':>8s} {'calls':>7s}")
    for name, row in results.items():
        print(f"{name:45s} {row['median_us']:10.1f} {row['p90_us']:8.1f} {row['min_us']:8.1f} {row['calls']:7d}")


if __name__ == "__main__":
    main()
