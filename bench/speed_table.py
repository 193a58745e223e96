"""The README's speed table (markdown) from the JSON results of the last `make bench` in bench/results/.

    python bench/speed_table.py

Every ratio in a row comes from one file, i.e. from one benchmark run; each row names the load
average its run started at. Rows whose results are missing are left out.
"""

from __future__ import annotations

import json
import sys

from results_io import RESULTS


def load(name: str) -> dict | None:
    path = RESULTS / f"{name}.json"
    return json.loads(path.read_text()) if path.exists() else None


def load_note(results: dict) -> str:
    return f"load {results['load_average'][0]:.1f}"


def lockstep_rows(name: str, scenario: str) -> list[str]:
    results = load(name)
    if results is None:
        return []
    rows, ratios = results["rows"], results["ratios"]
    multi, composed = rows[f"{scenario}, multi-process"], rows[f"{scenario}, composed"]
    out = []
    if "relay, multi-process" in rows:
        out.append(f"| lock-step, bare 4-hop rclpy relay (28-joint JointState), multi-process / composed | "
                   f"{rows['relay, multi-process']['ms_per_tick']:.2f} / {rows['relay, composed']['ms_per_tick']:.2f} "
                   f"ms per tick | | {load_note(results)} |")
    relay = (f"; multi-process / relay {ratios['graph multi / relay multi']:.2f}x"
             if "graph multi / relay multi" in ratios else "")
    out.append(f"| lock-step `{scenario}`, multi-process / composed | {multi['ms_per_tick']:.2f} / "
               f"{composed['ms_per_tick']:.2f} ms per tick (RTF {multi['real_time_factor']:.2f} / "
               f"{composed['real_time_factor']:.2f}){relay} | | {load_note(results)} |")
    out.append(f"| recording overhead on that loop (`{scenario}`, multi-process) | "
               f"{100 * ratios['recording overhead']:+.0f} % | | {load_note(results)} |")
    nodes = ", ".join(f"{node.removeprefix('nd_')} {ms:.2f}" for node, ms in multi["node_compute_ms_mean"].items())
    out.append(f"| per-node compute per tick, `{scenario}` multi-process (ms) | {nodes} | | {load_note(results)} |")
    return out


def main() -> int:
    lines = ["| benchmark | result | target | run |", "|---|---|---|---|"]
    lines += lockstep_rows("lockstep_three_link_linear", "three_link_linear")
    lines += lockstep_rows("lockstep_atlas_com", "atlas_com")
    ik = load("ik")
    if ik is not None:
        three = ik["three_link_step_us"]
        lines.append(f"| one CLIK step, three-link [x, y]: M-ZNN (fused kernel) / numpy kernel / Pinocchio DLS step | "
                     f"{three['ours: CLIK RK4 + M-ZNN']:.0f} / {three['ours: CLIK RK4 + M-ZNN, numpy kernel']:.0f} / "
                     f"{three['Pinocchio DLS CLIK step (Euler)']:.0f} µs: "
                     f"{ik['three_link_mzn_clik_over_pinocchio_dls']:.1f}x | ≤ 3x | {load_note(ik)} |")
        atlas = list(ik["atlas_12x28_step_us"].values())
        lines.append(f"| one CLIK step, Atlas 12 x 28 (atlas_com's IK) / a DLS step on the same TaskStack | "
                     f"{atlas[0]:.0f} / {atlas[1]:.0f} µs: {ik['atlas_mzn_clik_over_dls_step']:.1f}x | ≤ 3x | "
                     f"{load_note(ik)} |")
        steps = ik["mzn_step_vs_dls"]
        lines.append("| one M-ZNN RK4 step / one DLS solve, " + " · ".join(steps) + " | fused "
                     + " · ".join(f"{row['step_over_dls']:.2f}x" for row in steps.values()) + "; numpy "
                     + " · ".join(f"{row['numpy_step_over_dls']:.1f}x" for row in steps.values())
                     + f" | ≤ 4x | {load_note(ik)} |")
        chains = ik["cost_vs_joints_us"]
        lines.append("| CLIK step / M-ZNN RK4 step alone vs chain length N | "
                     + ", ".join(f"N {n}: {row['clik_step']:.0f} / {row['mzn_step']:.1f}" for n, row in chains.items())
                     + f" µs | grows with N | {load_note(ik)} |")
        kron = ik["kronecker_vs_mixed"]
        lines.append("| Kronecker-naive / mixed-product step (numpy), " + " · ".join(kron) + " | "
                     + " · ".join(f"{row['naive_over_mixed']:.0f}x" for row in kron.values())
                     + f" | ≥ 100x at 12x28 | {load_note(ik)} |")
    control = load("control")
    if control is not None:
        nac = control["nac_update"]
        pick = lambda case: nac[case]["median_us"]  # noqa: E731
        lines.append(f"| one NAC update, N = 3 (L = 10) / Atlas 28 joints in 5 networks, fused kernels (numpy "
                     f"reference) | Euler {pick('three_link N=3 L=10 euler fused'):.0f} / "
                     f"{pick('atlas N=28 in 5 networks euler fused'):.0f} µs "
                     f"({pick('three_link N=3 L=10 euler numpy'):.0f} / {pick('atlas N=28 in 5 networks euler numpy'):.0f}); "
                     f"Heun {pick('three_link N=3 L=10 heun fused'):.0f} / {pick('atlas N=28 in 5 networks heun fused'):.0f} µs "
                     f"({pick('three_link N=3 L=10 heun numpy'):.0f} / {pick('atlas N=28 in 5 networks heun numpy'):.0f}) "
                     f"| Atlas ≤ 100 µs | {load_note(control)} |")
    trajectory = load("trajectory")
    if trajectory is not None:
        dnn = trajectory["dnn_step"]
        one, four = dnn["1 task"], dnn["4 tasks"]
        lines.append(f"| one DNN step, 1 task / 4 tasks (with feedback), fused kernels (numpy reference) | "
                     f"{one['step_us_feedback']:.0f} / {four['step_us_feedback']:.0f} µs "
                     f"({one['numpy_step_us_feedback']:.0f} / {four['numpy_step_us_feedback']:.0f}); relay loop "
                     f"{one['step_us_relay']:.0f} / {four['step_us_relay']:.0f} µs "
                     f"({one['numpy_step_us_relay']:.0f} / {four['numpy_step_us_relay']:.0f}) "
                     f"| ≤ 30 µs per task | {load_note(trajectory)} |")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
