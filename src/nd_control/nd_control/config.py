"""The control node's configuration: its parameter schema (``PARAMS``: the model's keys and the
controller's, ``CONTROL_PARAMS``), the controller factory the node calls and ``preflight``, the
orchestrator's check before any process starts. ROS-free: nd_tools reads it without importing the node.

Per-joint gains are a map keyed by joint name (``nac.kv.<joint>``, as ros2_controllers'
``__map_joints``: every controlled joint, an unknown or missing one is a ConfigError naming it) or a
list: one value (all joints) or one value per joint in the node's joint order.
Networks: ``nac.groups.<name>.joints`` (joint names) and ``nac.groups.<name>.hidden`` (L); with no
group configured, one network over all joints with ``nac.hidden`` neurons.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from nd_common.errors import ConfigError, NdError
from nd_common.params import Param
from nd_control.computed_torque import ComputedTorqueController
from nd_control.controller import ControlError, Controller, JointOrderedModel, urdf_torque_limits
from nd_control.nac import INTEGRATORS, KERNELS, WEIGHT_GUARDS, NacGains, NetworkGroup, NeuroAdaptiveController
from nd_control.pd import PDController
from nd_model.robot_model import robot_from_params

CONTROLLER_TYPES = ("nac", "pd", "computed_torque")


def _positive_items(values: list[float]) -> str | None:
    if not values:
        return "needs at least one value"
    bad = [v for v in values if not v > 0]
    return f"every value must be > 0, got {bad}" if bad else None


def _non_negative_items(values: list[float]) -> str | None:
    if not values:
        return "needs at least one value"
    bad = [v for v in values if v < 0]
    return f"every value must be >= 0, got {bad}" if bad else None


def _positive(value: float) -> str | None:
    return None if value > 0 else f"must be > 0, got {value!r}"


def _joint_list(values: list[str]) -> str | None:
    if not values or any(not v for v in values):
        return "needs at least one non-empty joint name"
    return "lists a joint twice" if len(set(values)) != len(values) else None


CONTROL_PARAMS: tuple[Param, ...] = (
    Param("controller.type", "nac", "joint controller: nac (neuro-adaptive, ch. 7), pd, computed_torque",
          choices=CONTROLLER_TYPES),
    Param("torque_limit.scale", 1.0, "multiplier on the URDF <limit effort> of every joint", check=_positive),
    Param("torque_limit.fallback_n_m", 100.0, "effort limit (N m) for joints whose URDF limit is missing, 0 or inf",
          check=_positive),
    Param("pd.kp", [250.0], "PD proportional gain per joint (N m/rad); K_v Lambda for the NAC baseline",
          check=_non_negative_items),
    Param("pd.kd", [50.0], "PD derivative gain per joint (N m s/rad); K_v for the NAC baseline",
          check=_positive_items),
    Param("pd.gravity_compensation", False, "add g(q) from the robot model to the PD law"),
    Param("pd.gravity_model", "fixed_base", "fixed_base: g(q) of the model; load_shared: humanoid double support, "
          "the weight shared between the feet (nd_control.load_sharing)", choices=("fixed_base", "load_shared")),
    Param("pd.load_ramp_s", 0.3, "load_shared: the feet take the weight over this time once both touch", minimum=0.0),
    Param("pd.load_follows_contacts", False, "load_shared, walking: after the start the loaded feet and the flat "
          "(support) foot follow /nd_sim/contacts (each foot's share ramps over pd.contact_ramp_s)"),
    Param("pd.contact_ramp_s", 0.1, "load_follows_contacts: a foot's load weight ramps 0 <-> 1 over this time",
          minimum=0.0),
    Param("computed_torque.kp", [100.0], "computed-torque K_p per joint (1/s^2)", check=_non_negative_items),
    Param("computed_torque.kd", [20.0], "computed-torque K_d per joint (1/s)", check=_positive_items),
    Param("computed_torque.model_urdf", "", "URDF of the controller's model; empty: the node's robot model"),
    Param("computed_torque.gravity_model", "model", "model: the model's own g(q); load_shared: a humanoid's "
          "contact gravity (as pd.gravity_model, pd.load_* keys) instead of the fixed-base one",
          choices=("model", "load_shared")),
    Param("computed_torque.model_mass_scale", 1.0, "the controller's model has every link mass and inertia times "
          "this (a deliberately wrong model, e.g. 1.3 for +30 %)", check=_positive),
    Param("nac.kv", [50.0], "K_v per joint (N m s/rad), eq. 7.11", check=_positive_items),
    Param("nac.lambda", [5.0], "Lambda per joint (1/s), filtered error r = e' + Lambda e, eq. 7.2",
          check=_positive_items),
    Param("nac.kz", 0.01, "K_z of the robustifying term v = -K_z (||Z||_F + Z_b) r, eq. 7.12", minimum=0.0),
    Param("nac.zb", 10.0, "Z_b, assumed bound on the ideal weights ||Z||_F, eq. 7.12", minimum=0.0),
    Param("nac.f", 200.0, "F = f I, output-layer learning rate, eq. 7.25", check=_positive),
    Param("nac.g", 50.0, "G = g I, input-layer learning rate, eq. 7.26", check=_positive),
    Param("nac.kappa", 0.01, "kappa, e-modification (weight decay) gain, eq. 7.25-7.26", minimum=0.0),
    Param("nac.hidden", 10, "hidden neurons L of the single network used when no nac.groups are given", minimum=1),
    Param("nac.seed", 0, "seed of the small random initial input weights V_hat", minimum=0),
    Param("nac.v_init_scale", 0.1, "V_hat(0) entries uniform in [-scale, scale]; W_hat(0) = 0", minimum=0.0),
    Param("nac.integrator", "heun", "weight integrator at the control rate: euler (explicit) or heun (RK2)",
          choices=INTEGRATORS),
    Param("nac.kernel", "fused", "fused: the compiled per-network kernels (nd_control.nac_kernels); numpy: the "
          "reference implementation (same equations, ~40 numpy calls per network and tick)", choices=KERNELS),
    Param("nac.max_step_s", 0.01, "longest integration step (s); longer gaps between stamps are clipped, counted",
          check=_positive),
    Param("nac.weight_bound", 1000.0, "bound on ||Z_hat||_F per network", check=_positive),
    Param("nac.weight_guard", "project", "what the bound does: project (scale onto the ball) or reset (initial weights)",
          choices=WEIGHT_GUARDS),
    Param("nac.groups.*.joints", [], "joints of one network (one network per limb)", kind="str[]", check=_joint_list),
    Param("nac.groups.*.hidden", 10, "hidden neurons L of that network (Atlas: legs 8, arms 10, body 10)", minimum=1),
    Param("nac.groups.*.f", 200.0, "that network's own F (default: nac.f)", check=_positive),
    Param("nac.groups.*.g", 50.0, "that network's own G (default: nac.g)", check=_positive),
    Param("nac.prior", "none", "model term added to the NAC law: none (the thesis's model-free controller), "
          "fixed_base (g(q) of the model), load_shared (humanoid double support, as pd.gravity_model)",
          choices=("none", "fixed_base", "load_shared")),
)
#: The per-joint gains, each also accepted as a map ``<key>.<joint>`` (with the list's item check).
PER_JOINT_GAINS = {"pd.kp": {"minimum": 0.0}, "pd.kd": {"check": _positive}, "computed_torque.kp": {"minimum": 0.0},
                   "computed_torque.kd": {"check": _positive}, "nac.kv": {"check": _positive},
                   "nac.lambda": {"check": _positive}}
CONTROL_PARAMS += tuple(Param(f"{key}.*", 1.0, f"{key} of one joint: a map keyed by joint name instead of the list "
                              "(every controlled joint then needs an entry)", **check)
                        for key, check in PER_JOINT_GAINS.items())
DEFAULTS: dict[str, Param] = {p.name: p for p in CONTROL_PARAMS}


def _value(snapshot: Mapping[str, Any], key: str) -> Any:
    """The validated value, or the schema default when the snapshot does not hold the key."""
    if key in snapshot:
        return snapshot[key]
    param = DEFAULTS[key]
    return param.coerce(key, param.default)


def _gains(snapshot: Mapping[str, Any], key: str, joint_names: Sequence[str]) -> np.ndarray:
    """One gain per joint, in ``joint_names`` order: from the map ``key.<joint>`` (every controlled
    joint, no other) or from the list ``key`` (one value for all, or one per joint in that order)."""
    n = len(joint_names)
    head = key + "."
    by_joint = {name[len(head):]: value for name, value in snapshot.items() if name.startswith(head)}
    if by_joint:
        unknown = [j for j in by_joint if j not in joint_names]
        if unknown:
            raise ConfigError(f"{head}{unknown[0]}", "is not a controlled joint", known=list(joint_names))
        missing = [j for j in joint_names if j not in by_joint]
        if missing:
            raise ConfigError(f"{head}{missing[0]}", f"is missing: the map {key} needs every controlled joint "
                              f"({len(missing)} missing: {missing})")
        if key in snapshot and list(snapshot[key]) != list(DEFAULTS[key].default):
            raise ConfigError(key, f"is given both as a list and as a map ({head}<joint>); give one")
        return np.array([float(by_joint[j]) for j in joint_names])
    values = np.asarray(_value(snapshot, key), dtype=float)
    if values.shape == (1,):
        return np.full(n, values[0])
    if values.shape != (n,):
        raise ConfigError(key, f"expected 1 or {n} values (one per joint), got {len(values)}")
    return values


def network_groups(snapshot: Mapping[str, Any], joint_names: Sequence[str]) -> list[NetworkGroup]:
    """``nac.groups.<name>.{joints,hidden}`` in configuration order, or one network over all joints."""
    raw: dict[str, dict[str, Any]] = {}
    head = "nac.groups."
    for key, value in snapshot.items():
        if key.startswith(head) and key.count(".") == 3:
            name, field = key[len(head):].split(".")
            raw.setdefault(name, {})[field] = value
    if not raw:
        return [NetworkGroup("all", tuple(joint_names), int(_value(snapshot, "nac.hidden")))]
    groups = []
    for name, fields in raw.items():
        unknown = set(fields) - {"joints", "hidden", "f", "g"}
        if unknown:
            raise ConfigError(f"nac.groups.{name}.{sorted(unknown)[0]}",
                              "unknown network field; known: joints, hidden, f, g")
        if "joints" not in fields:
            raise ConfigError(f"nac.groups.{name}.joints", "is required for every network")
        joints = tuple(fields["joints"])
        bad = [j for j in joints if j not in joint_names]
        if bad:
            raise ConfigError(f"nac.groups.{name}.joints", f"not controlled joints: {bad}", known=list(joint_names))
        rates = {key: float(fields[key]) if key in fields else None for key in ("f", "g")}
        groups.append(NetworkGroup(name, joints, int(fields.get("hidden", _value(snapshot, "nac.hidden"))), **rates))
    owner: dict[str, str] = {}
    for group in groups:
        for joint in group.joints:
            if joint in owner:
                raise ConfigError(f"nac.groups.{group.name}.joints", f"joint {joint} is also in network {owner[joint]}")
            owner[joint] = group.name
    orphans = [j for j in joint_names if j not in owner]
    if orphans:
        raise ConfigError("nac.groups", f"joints in no network: {orphans}")
    return groups


def _gravity_model(kind: str, snapshot: Mapping[str, Any], robot_model: Any, joint_names: tuple[str, ...]) -> Any:
    """g(q) in the node's joint order: ``fixed_base`` from the model, ``load_shared`` between the feet."""
    if kind == "load_shared":
        from nd_control.load_sharing import ContactRampedGravity, LoadSharedGravity

        return ContactRampedGravity(LoadSharedGravity(robot_model, joint_names), _value(snapshot, "pd.load_ramp_s"),
                                    follow_contacts=_value(snapshot, "pd.load_follows_contacts"),
                                    contact_ramp_s=_value(snapshot, "pd.contact_ramp_s"))
    return JointOrderedModel(robot_model, robot_model.joint_names, joint_names)


def make_controller(snapshot: Mapping[str, Any], robot_model: Any, joint_names: Sequence[str]) -> Controller:
    """Build the configured controller for ``joint_names`` (the node's order).

    ``robot_model`` is an nd_model.robot_model.RobotModel (URDF torque limits; gravity for PD; the
    model of computed torque unless ``computed_torque.model_urdf`` names another URDF).
    """
    joint_names = tuple(joint_names)
    kind = _value(snapshot, "controller.type")
    try:
        limits = urdf_torque_limits(robot_model.effort_limit, robot_model.joint_names, joint_names,
                                    _value(snapshot, "torque_limit.scale"), _value(snapshot, "torque_limit.fallback_n_m"))
    except ControlError as error:
        raise ConfigError("joint_names", str(error)) from error
    if kind == "pd":
        gravity = None
        if _value(snapshot, "pd.gravity_compensation"):
            gravity = _gravity_model(_value(snapshot, "pd.gravity_model"), snapshot, robot_model, joint_names)
        return PDController(joint_names, limits, _gains(snapshot, "pd.kp", joint_names),
                            _gains(snapshot, "pd.kd", joint_names), gravity)
    if kind == "computed_torque":
        model = robot_model
        urdf = _value(snapshot, "computed_torque.model_urdf")
        scale = _value(snapshot, "computed_torque.model_mass_scale")
        if urdf:
            from nd_model.robot_model import ModelError, RobotModel

            try:
                model = RobotModel(urdf, floating_base=robot_model.floating_base)
            except ModelError as error:
                raise ConfigError("computed_torque.model_urdf", str(error)) from error
        if scale != 1.0:
            model = model.scaled(mass=scale)  # in memory, on the Pinocchio model
        try:
            ordered = JointOrderedModel(model, model.joint_names, joint_names)
        except ControlError as error:
            raise ConfigError("computed_torque.model_urdf", str(error)) from error
        contact_gravity = None
        if _value(snapshot, "computed_torque.gravity_model") == "load_shared":
            contact_gravity = _gravity_model("load_shared", snapshot, robot_model, joint_names)
        return ComputedTorqueController(joint_names, limits, ordered, _gains(snapshot, "computed_torque.kp", joint_names),
                                        _gains(snapshot, "computed_torque.kd", joint_names), contact_gravity)
    if kind == "nac":
        prior_kind = _value(snapshot, "nac.prior")
        prior = None if prior_kind == "none" else _gravity_model(prior_kind, snapshot, robot_model, joint_names)
        gains = NacGains(kv=_gains(snapshot, "nac.kv", joint_names), lam=_gains(snapshot, "nac.lambda", joint_names),
                         kz=_value(snapshot, "nac.kz"), zb=_value(snapshot, "nac.zb"), f=_value(snapshot, "nac.f"),
                         g=_value(snapshot, "nac.g"), kappa=_value(snapshot, "nac.kappa"))
        return NeuroAdaptiveController(
            joint_names, limits, network_groups(snapshot, joint_names), gains, seed=_value(snapshot, "nac.seed"),
            v_init_scale=_value(snapshot, "nac.v_init_scale"), integrator=_value(snapshot, "nac.integrator"),
            max_step_s=_value(snapshot, "nac.max_step_s"), weight_bound=_value(snapshot, "nac.weight_bound"),
            weight_guard=_value(snapshot, "nac.weight_guard"), prior=prior, kernel=_value(snapshot, "nac.kernel"))
    raise ConfigError("controller.type", f"{kind!r} is not one of {list(CONTROLLER_TYPES)}")


PARAMS = (
    Param("robot.urdf", "three_link/three_link.urdf", "URDF of the controller's model (computed torque, gravity)"),
    Param("robot.floating_base", False, "the model's root is a free flyer (humanoids)"),
    Param("joints", [""], "controlled joints, in order; [''] = every actuated joint of the model"),
    *CONTROL_PARAMS,
)


def preflight(params) -> None:
    """The orchestrator's check before any process starts: the model and the controller built from the
    parameters (per-joint gains against the joints, networks, torque limits); errors name the key."""
    robot = robot_from_params(params, "nd_control")
    try:
        make_controller(params, robot, robot.joint_names)  # its ConfigErrors name the key without the node
    except ConfigError:
        raise
    except NdError as error:
        raise ConfigError("nd_control.controller", str(error)) from error
