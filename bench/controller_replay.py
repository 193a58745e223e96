"""Replay a lock-step run's recorded controller inputs through its controller, offline.

The controller node's output for stamp k depends only on the joint state k, the joint reference k and
(for contact-aware terms) the contacts k, all recorded; the run folder's ``params.yaml`` holds the
exact parameters it started with. So the same controller, built from those parameters and fed the
recorded inputs in order, must give the recorded ``/joint_commands`` (checked: the largest difference is
reported, 0 for a faithful replay). For a NAC it then splits each network's applied torque into its
learned part, share · Ŵᵀσ(V̂ᵀx) (eq. 7.10; share = the stance gate's, 1 without one; the weights after a
call are the ones its output used, with either integrator), per joint, while its network is gated
(share < 1: the leg's foot on the ground or its ramp) and while it is not. A realtime run's controller saw
inputs the recording does not pair by stamp, so only a lock-step run replays exactly:

    python bench/controller_replay.py RUN_DIR [--json OUT] [--from-s 5.0]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from nd_common.params import flatten
from nd_control.config import make_controller
from nd_control.nac import NeuroAdaptiveController, hidden_layer, network_input
from nd_tools.analysis import load_run, match_times
from nd_tools.scenario import config_record, node_schema, read_yaml

NODE = "nd_control"
TOPICS = ("/joint_states", "/nd_ik/joint_reference", "/nd_sim/contacts", "/joint_commands")


def control_config(run_dir: Path):
    """The controller node's configuration record, from the run folder's ``params.yaml``."""
    path = run_dir / "params.yaml"
    if not path.is_file():
        raise SystemExit(f"{path}: no params.yaml (not an `nd run` output folder)")
    document = read_yaml(path.read_text()) or {}
    section = document.get(NODE) if isinstance(document, dict) else None
    if not isinstance(section, dict) or not isinstance(section.get("ros__parameters"), dict):
        raise SystemExit(f"{path}: no {NODE} section (the run had no controller node)")
    values = flatten(section["ros__parameters"])
    return config_record(NODE, node_schema(NODE).validate(values))


def learned_torques(controller: NeuroAdaptiveController, q, qdot, q_d, qdot_d, qddot_d) -> tuple[np.ndarray,
                                                                                             np.ndarray]:
    """Each joint's applied learned torque (N m) after ``compute`` and the share it was applied with."""
    e, edot = q_d - q, qdot_d - qdot
    learned, shares = np.zeros(len(q)), np.ones(len(q))
    for net in controller.networks:
        if net.failed:
            continue
        i = net.index
        sigma, _ = hidden_layer(net.v_hat, network_input(e[i], edot[i], q_d[i], qdot_d[i], qddot_d[i]))
        gate = controller.stance_gate
        share = 1.0 if gate is None else gate.network_share(net.group.name)
        learned[i] = share * (net.w_hat.T @ sigma)
        shares[i] = share
    return learned, shares


def replay(run_dir: Path, from_s: float = 0.0, to_s: float = float("inf")) -> dict:
    config = control_config(run_dir)
    robot = config.model.load(NODE)
    run = load_run(run_dir / "bag", TOPICS)
    names = list(robot.joint_names)
    controller = make_controller(config.control, robot, names)
    states = run.joint_states.reorder(names)
    reference = run.joint_reference.reorder(names)
    commands = run.joint_commands.reorder(names)
    i_state, i_ref = match_times(states.t, reference.t)
    j_state, j_cmd = match_times(states.t[i_state], commands.t)
    contacts = run.contacts if controller.uses_contacts else None
    contact_of_state = {}  # state sample -> contact sample of the same stamp
    if contacts is not None:
        k_state, k_contact = match_times(states.t, contacts.t)
        contact_of_state = dict(zip(k_state.tolist(), k_contact.tolist(), strict=True))
    is_nac = isinstance(controller, NeuroAdaptiveController)
    worst_difference = 0.0
    learned_rows, gated_rows = [], []
    for a, b in zip(j_state, j_cmd, strict=True):
        k, r = i_state[a], i_ref[a]
        t = float(states.t[k])
        c = contact_of_state.get(int(k))
        if c is not None:
            flags = {n: bool(contacts.position[c, m] > 0.5) for m, n in enumerate(contacts.names)}
            forces = {n: float(contacts.effort[c, m]) for m, n in enumerate(contacts.names)}
            controller.update_contacts(t, flags, forces)
        vectors = (states.position[k], states.velocity[k], reference.position[r], reference.velocity[r],
                   reference.third[r])
        effort = controller.compute(t, *vectors)
        worst_difference = max(worst_difference, float(np.max(np.abs(effort - commands.effort[b]))))
        if is_nac and from_s <= t <= to_s:
            learned, shares = learned_torques(controller, *vectors)
            learned_rows.append(learned)
            gated_rows.append(shares < 1.0)
    result: dict = {"run": str(run_dir), "ticks": len(j_state), "controller": type(controller).__name__,
                    "max_abs_difference_from_recorded_n_m": worst_difference}
    if is_nac:
        learned = np.abs(np.array(learned_rows).reshape(-1, len(names)))
        gated = np.array(gated_rows, dtype=bool).reshape(-1, len(names))

        def rms_and_peak(mask: np.ndarray) -> tuple[list[float | None], list[float]]:
            count = mask.sum(axis=0)
            sq = np.where(mask, learned ** 2, 0.0).sum(axis=0)
            rms = [float(np.sqrt(s / n)) if n else None for s, n in zip(sq, count, strict=True)]
            return rms, np.where(mask, learned, 0.0).max(axis=0, initial=0.0).tolist()

        (rms_gated, max_gated), (rms_ungated, max_ungated) = rms_and_peak(gated), rms_and_peak(~gated)
        result["learned_torque_n_m"] = {
            "from_s": from_s, "to_s": to_s, "joints": names, "rms_gated": rms_gated, "rms_ungated": rms_ungated,
            "max_gated": max_gated, "max_ungated": max_ungated}
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path, help="an `nd run` output folder (params.yaml, bag/)")
    parser.add_argument("--json", type=Path, help="write the result here")
    parser.add_argument("--from-s", type=float, default=0.0, help="learned torque statistics from this time (s)")
    parser.add_argument("--to-s", type=float, default=float("inf"), help="... up to this time (s)")
    args = parser.parse_args(argv)
    result = replay(args.run_dir, args.from_s, args.to_s)
    print(f"{result['ticks']} ticks replayed ({result['controller']}); largest difference from the recorded "
          f"efforts: {result['max_abs_difference_from_recorded_n_m']:.3g} N m")
    learned = result.get("learned_torque_n_m")
    if learned:
        print(f"learned torque (share · W^T sigma), t = {learned['from_s']} … {learned['to_s']} s, N m:")
        print(f"{'joint':<12} {'rms gated':>10} {'max gated':>10} {'rms ungated':>12} {'max ungated':>12}")
        rows = zip(learned["joints"], learned["rms_gated"], learned["max_gated"], learned["rms_ungated"],
                   learned["max_ungated"], strict=True)
        for name, rms_g, max_g, rms_u, max_u in rows:
            gated = "-".rjust(21) if rms_g is None else f"{rms_g:10.2f} {max_g:10.2f}"
            ungated = "-".rjust(25) if rms_u is None else f"{rms_u:12.2f} {max_u:12.2f}"
            print(f"{name:<12} {gated} {ungated}")
    if args.json:
        args.json.write_text(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
