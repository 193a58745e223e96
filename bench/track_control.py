"""Tracking acceptance of issue 6 on the pure-numpy three-link arm (no ROS, no PyBullet).

Reference: the end-effector circle of the three-link scenarios (0.5 m diameter, 2 pi rad/s,
centre (1.2, 0.6) m in base_link, theta = 0) through the closed-form [x, y, theta] IK; 1 ms
steps (semi-implicit Euler, command held over the step as in the lock-step bridge); started on
the reference; joint RMS over the last 5 s of the run (default 50 s).

Plants: ``nominal`` (the URDF's figures) and ``true`` (masses +30 %, 1 kg payload at the tip,
viscous 0.5 N m s/rad + Coulomb 1 N m joint friction, as nd_model.perturbation writes them).

    python bench/track_control.py [--duration 50] [--jobs 2] [--json]
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from nd_control.arm_model import three_link_arm
from nd_control.computed_torque import ComputedTorqueController
from nd_control.controller import ControllerDiagnostics
from nd_control.nac import NacDiagnostics, NacGains, NetworkGroup, NeuroAdaptiveController
from nd_control.pd import PDController
from nd_control.planar_reference import CircleReference
from nd_control.tracking_sim import run_tracking
from nd_model.perturbation import PlantPerturbation

NAMES = ("joint1", "joint2", "joint3")
LIMITS = np.array([400.0, 250.0, 120.0])  # URDF <limit effort>
KV, LAMBDA = 50.0, 5.0
CT_GAINS = (100.0, 20.0)  # K_p 1/s^2, K_d 1/s: double pole at 10 rad/s
PERTURBATION = PlantPerturbation()  # the scenario's defaults: x1.3 masses, 1 kg tip payload, friction


def plant(name: str):
    arm = three_link_arm()
    if name == "nominal":
        return arm
    p = PERTURBATION
    return (arm.with_mass_scale(p.mass_scale).with_payload(p.payload_kg, link=2, inertia_kg_m2=p.payload_inertia_kg_m2)
            .with_joint_friction(p.damping_n_m_s, p.friction_n_m))


def controller(spec: dict):
    kind = spec["controller"]
    if kind == "nac":
        gains = NacGains(kv=np.array([KV]), lam=np.array([LAMBDA]), kz=0.01, zb=10.0, f=200.0, g=50.0, kappa=0.01)
        return NeuroAdaptiveController(NAMES, LIMITS, [NetworkGroup("arm", NAMES, 10)], gains,
                                       integrator=spec.get("integrator", "heun"))
    if kind == "pd":
        return PDController.from_filtered_error_gains(NAMES, LIMITS, KV, LAMBDA)
    model = three_link_arm().with_mass_scale(spec.get("model_mass_scale", 1.0))
    kp, kd = spec.get("ct_gains", CT_GAINS)
    return ComputedTorqueController(NAMES, LIMITS, model, kp, kd)


def run(spec: dict) -> dict:
    start = time.perf_counter()
    result = run_tracking(plant(spec["plant"]), controller(spec), CircleReference(), spec["duration_s"], period_s=1.0)
    tail = spec["duration_s"] - 5.0
    return {**spec, "rms_rad": result.rms_rad(tail), "joint_rms_rad": result.joint_rms_rad(tail).tolist(),
            "peak_effort_n_m": result.peak_effort_n_m().tolist(), **final_diagnostics(result.diagnostics),
            "wall_s": time.perf_counter() - start}


def final_diagnostics(diagnostics: ControllerDiagnostics) -> dict[str, float]:
    """The controller's counts at the end of a run (0 for what a non-adaptive controller does not have)."""
    projections = diagnostics.weight_projections if isinstance(diagnostics, NacDiagnostics) else 0
    return {"saturations": float(diagnostics.saturations),
            "final_weight_norm": 0.0 if diagnostics.weight_norm is None else diagnostics.weight_norm,
            "fallback": float(bool(diagnostics.fallback)), "weight_projections": float(projections)}


def specs(duration_s: float) -> list[dict]:
    rows = [
        dict(label="NAC (heun)", controller="nac", integrator="heun", plant="nominal"),
        dict(label="NAC (euler)", controller="nac", integrator="euler", plant="nominal"),
        dict(label="PD, same K_v and Lambda", controller="pd", plant="nominal"),
        dict(label="CT, exact model (floor)", controller="ct", plant="nominal"),
        dict(label="CT, model masses +30 %", controller="ct", model_mass_scale=1.3, plant="nominal"),
        dict(label="NAC (heun)", controller="nac", integrator="heun", plant="true"),
        dict(label="NAC (euler)", controller="nac", integrator="euler", plant="true"),
        dict(label="PD, same K_v and Lambda", controller="pd", plant="true"),
        dict(label="CT, nominal model", controller="ct", plant="true"),
    ]
    for gains in ((25.0, 10.0), (400.0, 40.0)):
        rows.append(dict(label=f"CT K_p={gains[0]:g} K_d={gains[1]:g}, masses +30 %", controller="ct",
                         model_mass_scale=1.3, ct_gains=gains, plant="nominal"))
        rows.append(dict(label=f"CT K_p={gains[0]:g} K_d={gains[1]:g}, nominal model", controller="ct",
                         ct_gains=gains, plant="true"))
    return [{**row, "duration_s": duration_s} for row in rows]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=50.0, help="simulated seconds per run")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with ProcessPoolExecutor(args.jobs) as pool:
        results = list(pool.map(run, specs(args.duration)))
    if args.json:
        print(json.dumps(results, indent=2))
        return
    nac = {r["plant"]: r["rms_rad"] for r in results if r["label"] == "NAC (heun)"}
    print(f"joint RMS over the last 5 s of {args.duration:g} s; ratio = this / NAC (heun) on the same plant")
    print(f"{'plant':8s} {'controller':42s} {'RMS rad':>9s} {'ratio':>7s}  {'per joint rad':28s} {'peak |tau| N m':22s} sat")
    for r in results:
        joints = " ".join(f"{v:.2e}" for v in r["joint_rms_rad"])
        peaks = " ".join(f"{v:6.1f}" for v in r["peak_effort_n_m"])
        ratio = r["rms_rad"] / nac[r["plant"]]
        print(f"{r['plant']:8s} {r['label']:42s} {r['rms_rad']:9.2e} {ratio:7.1f}  {joints:28s} {peaks:22s} "
              f"{r['saturations']:.0f}")


if __name__ == "__main__":
    main()
