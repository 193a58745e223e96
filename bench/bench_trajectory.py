"""Benchmark of the DNN trajectory generator (nd_trajectory, thesis ch. 4).

    python bench/bench_trajectory.py             # cost of one dnn.step (1 and 4 tasks; fused and numpy kernels), training time
    python bench/bench_trajectory.py --accuracy  # the issue's acceptance numbers and the feedback design variants

Timing: time.perf_counter around single dnn.step(1 ms) calls, median over many calls, with the fused
kernels (nd_trajectory.dnn_kernels, the default) and with the numpy reference.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from results_io import write_results

from nd_trajectory.dnn import DynamicNeuralNetwork
from nd_trajectory.limit_cycle import calibrate
from nd_trajectory.spec import DnnSpec
from nd_trajectory.training import build_dnn, evaluate

ONE_TASK = {"tasks": ["ee"], "task.ee.curve": "circle", "task.ee.diameter": 0.5}
FOUR_TASKS = {
    "tasks": ["ee", "com", "swing_foot", "hand"],
    "task.ee.curve": "circle",
    "task.com.curve": "sinusoid", "task.com.mean": [0.0, 0.0, 0.7], "task.com.amplitude": [0.0, 0.0, 0.1],
    "task.swing_foot.curve": "piecewise", "task.swing_foot.keyframe_phases_rad": [0.0, 1.5, 3.0, 4.5],
    "task.swing_foot.keyframes": [0.0, 0.0, 0.1, 0.05, 0.2, 0.0, 0.1, 0.0],
    "task.hand.curve": "figure_eight",
}


def step_cost_us(dnn: DynamicNeuralNetwork, calls: int, kernel: str, dt_s: float = 1e-3) -> float:
    dnn.kernel = kernel
    dnn.reset()
    for _ in range(200):  # warm-up
        dnn.step(dt_s)
    samples = []
    for _ in range(calls):
        t0 = time.perf_counter()
        dnn.step(dt_s)
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples) * 1e6


def timing(calls: int) -> None:
    print(f"dnn.step(1 ms) cost, median of {calls} calls (substep 1 ms: one RK4 step per call)")
    print(f"{'spec':<10} {'tasks':>5} {'feedback':>9} {'fused µs':>9} {'numpy µs':>9} {'train s':>8}")
    results = {}
    for label, params in (("1 task", ONE_TASK), ("4 tasks", FOUR_TASKS)):
        t0 = time.perf_counter()
        dnn, report = build_dnn(DnnSpec.from_mapping(params))
        train_s = time.perf_counter() - t0
        n = len(dnn.tasks)
        result = {}
        for prefix, kernel in (("", "fused"), ("numpy_", "numpy")):
            result[f"{prefix}step_us_feedback"] = step_cost_us(dnn, calls, kernel)
            result[f"{prefix}step_us_relay"] = step_cost_us(dnn.with_relay(), calls, kernel)
        results[label] = {**result, "train_s": train_s}
        for mode in ("feedback", "relay"):
            print(f"{label:<10} {n:>5} {'on' if mode == 'feedback' else 'off':>9} {result[f'step_us_{mode}']:>9.1f} "
                  f"{result[f'numpy_step_us_{mode}']:>9.1f} {f'{train_s:.2f}' if mode == 'feedback' else '':>8}")
        t = report["timing_s"]
        print(f"{'':<10} (training: calibration {t['calibration']:.2f} s, networks {t['training']:.2f} s, "
              f"evaluation {t['evaluation']:.2f} s)")
    write_results("trajectory", {"dnn_step": results})


OMEGAS = [math.pi / 6, 0.5, 0.8, math.pi, 2 * math.pi]
THESIS_CIRCLE = {"task.ee.hidden": [3], "feedback.hidden": [10]}
THESIS_EIGHT = {"task.ee.hidden": [15], "feedback.hidden": [15, 8], "feedback.activation": "tanh,logsig"}
CASES = {
    "circle π rad/s, d 0.5 m": {"tasks": ["ee"], "task.ee.curve": "circle"},
    "figure-eight π rad/s": {"tasks": ["ee"], "task.ee.curve": "figure_eight"},
    "circle 2π rad/s, d 0.5 m": {"oscillator.omega_rad_s": 2 * math.pi, "tasks": ["ee"], "task.ee.curve": "circle"},
    "COM z 0.7±0.1 m, π/6 rad/s": {"oscillator.omega_rad_s": math.pi / 6, "tasks": ["com"],
                                   "task.com.curve": "sinusoid", "task.com.mean": [0.0, 0.0, 0.7],
                                   "task.com.amplitude": [0.0, 0.0, 0.1]},
}


def accuracy(cycles: int) -> None:
    print("Oscillator (A = 1, d = 1, r = 50, substep 1 ms): eq. 4.1 as printed -> calibrated")
    for w in OMEGAS:
        cal = calibrate(w, 1.0, 1.0, 50.0, 1e-3)
        print(f"  ω {w:.4f}: frequency {cal.uncalibrated_frequency_error:+.3%} -> {cal.frequency_error:+.1e}, "
              f"amplitude {cal.uncalibrated_amplitude_error:+.3%} -> {cal.amplitude_error:+.1e}, "
              f"plant ω {cal.oscillator.omega_plant_rad_s:.5f}, K {cal.oscillator.gain_k:.5g}, {cal.evaluations} evaluations")
    print(f"\nDNN over {cycles} cycles (position RMS vs the desired curve at the state's phase)")
    for name, params in CASES.items():
        dnn, _ = build_dnn(DnnSpec.from_mapping(params))
        n = cycles if dnn.cycle_omega_rad_s > 1 else 3
        relay = evaluate(dnn.with_relay(), n)
        closed = evaluate(dnn, n)
        task = dnn.tasks[0].name
        r, c = relay["tasks"][task], closed["tasks"][task]
        print(f"  {name} ({n} cycles): relay loop {r['position_rms'] * 1e3:.4f} mm (acc. RMS {r['acceleration_rms']:.3f} m/s²);"
              f" feedback {c['position_rms'] * 1e3:.4f} mm, frequency {closed['frequency_error']:+.4%}, "
              f"amplitude {closed['amplitude_error']:+.4%}")
    print(f"\nFeedback designs at π rad/s over {cycles} cycles (defaults vs the thesis's sizes and plain linear output)")
    for curve, thesis in (("circle", THESIS_CIRCLE), ("figure_eight", THESIS_EIGHT)):
        for sizes_label, sizes in (("default sizes", {}), ("thesis sizes", thesis)):
            for inputs in ("position", "position_velocity"):
                for output in ("linear", "relay"):
                    params = {"tasks": ["ee"], "task.ee.curve": curve, "feedback.inputs": inputs,
                              "feedback.output": output, **sizes}
                    dnn, report = build_dnn(DnnSpec.from_mapping(params))
                    closed = evaluate(dnn, cycles)
                    fe = closed.get("frequency_error", math.nan)
                    fit = report["networks"]["feedback"]["feedback_input_rms_cycle"]
                    print(f"  {curve:<12} {sizes_label:<13} {inputs:<17} {output:<6}: RMS "
                          f"{closed['tasks']['ee']['position_rms'] * 1e3:9.4f} mm, frequency {fe:+.3%}, "
                          f"cycles {closed['cycles']}, e RMS on the cycle {fit:.1e}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--calls", type=int, default=3000)
    parser.add_argument("--accuracy", action="store_true", help="print the acceptance numbers instead of timings")
    parser.add_argument("--cycles", type=int, default=20)
    args = parser.parse_args()
    if args.accuracy:
        accuracy(args.cycles)
    else:
        timing(args.calls)


if __name__ == "__main__":
    main()
