"""The control node's configuration, declared once as frozen records: ``ControlParams`` (the
controller's parameters: ``controller.type``, ``torque_limit.*``, ``pd.*``, ``computed_torque.*``,
``nac.*``) and ``ControlConfig`` (the node's: the model's keys and the controller's). The parameter
schema and its defaults derive from them (``PARAMS``); ``make_controller`` builds the configured
controller and ``preflight`` is the orchestrator's check before any process starts. ROS-free:
nd_tools reads it without importing the node.

Per-joint gains are a map keyed by joint name (``nac.kv.<joint>``, as ros2_controllers'
``__map_joints``: every controlled joint, an unknown or missing one is a ConfigError naming it) or a
list: one value (all joints) or one value per joint in the node's joint order.
Networks: ``nac.groups.<name>.joints`` (joint names) and ``nac.groups.<name>.hidden`` (L); with no
group configured, one network over all joints with ``nac.hidden`` neurons.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from nd_common.config_records import ConfigRecord, JointValues, joint_values, named_groups, nested, setting
from nd_common.errors import ConfigError, NdError
from nd_control.computed_torque import ComputedTorqueController
from nd_control.controller import ControlError, Controller, JointOrderedModel, urdf_torque_limits
from nd_control.nac import INTEGRATORS, KERNELS, WEIGHT_GUARDS, NacGains, NetworkGroup, NetworkGroupError, NeuroAdaptiveController
from nd_control.pd import PDController
from nd_control.stance_gate import StanceGate
from nd_model.config import ModelParams
from nd_model.robot_model import RobotModel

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


@dataclass(frozen=True)
class TorqueLimitParams(ConfigRecord):
    """``torque_limit.*``: the commanded efforts' bounds."""

    scale: float = setting(1.0, "multiplier on the URDF <limit effort> of every joint", check=_positive)
    fallback_n_m: float = setting(100.0, "effort limit (N m) for joints whose URDF limit is missing, 0 or inf",
                                  check=_positive)


@dataclass(frozen=True)
class PdParams(ConfigRecord):
    """``pd.*``: the PD law and the humanoid's load-shared gravity (also used by the other laws)."""

    kp: JointValues = joint_values([250.0], "PD proportional gain per joint (N m/rad); K_v Lambda for the NAC "
                                   "baseline", check=_non_negative_items, item_minimum=0.0)
    kd: JointValues = joint_values([50.0], "PD derivative gain per joint (N m s/rad); K_v for the NAC baseline",
                                   check=_positive_items, item_check=_positive)
    gravity_compensation: bool = setting(False, "add g(q) from the robot model to the PD law")
    gravity_model: str = setting("fixed_base", "fixed_base: g(q) of the model; load_shared: humanoid double "
                                 "support, the weight shared between the feet (nd_control.load_sharing)",
                                 choices=("fixed_base", "load_shared"))
    load_ramp_s: float = setting(0.3, "load_shared: the feet take the weight over this time once both touch",
                                 minimum=0.0)
    load_follows_contacts: bool = setting(False, "load_shared, walking: after the start the loaded feet and the "
                                          "flat (support) foot follow /nd_sim/contacts (each foot's share ramps over "
                                          "pd.contact_ramp_s)")
    contact_ramp_s: float = setting(0.1, "load_follows_contacts: a foot's load weight ramps 0 <-> 1 over this time",
                                    minimum=0.0)


@dataclass(frozen=True)
class ComputedTorqueParams(ConfigRecord):
    """``computed_torque.*``."""

    kp: JointValues = joint_values([100.0], "computed-torque K_p per joint (1/s^2)", check=_non_negative_items,
                                   item_minimum=0.0)
    kd: JointValues = joint_values([20.0], "computed-torque K_d per joint (1/s)", check=_positive_items,
                                   item_check=_positive)
    model_urdf: str = setting("", "URDF of the controller's model; empty: the node's robot model")
    gravity_model: str = setting("model", "model: the model's own g(q); load_shared: a humanoid's contact gravity "
                                 "(as pd.gravity_model, pd.load_* keys) instead of the fixed-base one",
                                 choices=("model", "load_shared"))
    model_mass_scale: float = setting(1.0, "the controller's model has every link mass and inertia times this (a "
                                      "deliberately wrong model, e.g. 1.3 for +30 %)", check=_positive)
    dynamics: str = setting("joint_space", "joint_space: tau = M(q) a + h(q, q') of the model's joints (a humanoid: "
                            "the robot in the air); contact_consistent: a humanoid's floating-base inverse dynamics with "
                            "the support foot fixed and the base load shared by the feet in contact "
                            "(nd_control.contact_dynamics; the pd.load_* keys set its contact phases)",
                            choices=("joint_space", "contact_consistent"))
    feedback: str = setting("acceleration", "acceleration: a = q_d'' + K_d e' + K_p e through the model (computed_torque.kp, "
                            "kd: feedback linearisation); pd: tau = ID(q_d'') + K_p e + K_d e' with the PD's gains "
                            "(pd.kp, pd.kd, N m/rad): the model as feedforward", choices=("acceleration", "pd"))


@dataclass(frozen=True)
class NacGroupParams(ConfigRecord):
    """``nac.groups.<name>.*``: one network; None: the controller's value."""

    joints: tuple[str, ...] = setting([], "joints of one network (one network per limb)", kind="str[]",
                                      check=_joint_list, required=True)
    hidden: int | None = setting(None, "hidden neurons L of that network (Atlas: legs 8, arms 10, body 10; "
                                 "default: nac.hidden)", kind="int", minimum=1)
    f: float | None = setting(None, "that network's own F (default: nac.f)", kind="float", check=_positive)
    g: float | None = setting(None, "that network's own G (default: nac.g)", kind="float", check=_positive)
    stance_contact: str = setting("", "a leg's network: the contact link (/nd_sim/contacts, e.g. l_foot) while whose "
                                  "contact the network's output and learning fade out (nd_control.stance_gate); "
                                  "empty: always on")


@dataclass(frozen=True)
class NacParams(ConfigRecord):
    """``nac.*``: the neuro-adaptive controller (thesis ch. 7)."""

    kv: JointValues = joint_values([50.0], "K_v per joint (N m s/rad), eq. 7.11", check=_positive_items,
                                   item_check=_positive)
    lam: JointValues = joint_values([5.0], "Lambda per joint (1/s), filtered error r = e' + Lambda e, eq. 7.2",
                                    name="lambda", check=_positive_items, item_check=_positive)
    kz: float = setting(0.01, "K_z of the robustifying term v = -K_z (||Z||_F + Z_b) r, eq. 7.12", minimum=0.0)
    zb: float = setting(10.0, "Z_b, assumed bound on the ideal weights ||Z||_F, eq. 7.12", minimum=0.0)
    f: float = setting(200.0, "F = f I, output-layer learning rate, eq. 7.25", check=_positive)
    g: float = setting(50.0, "G = g I, input-layer learning rate, eq. 7.26", check=_positive)
    kappa: float = setting(0.01, "kappa, e-modification (weight decay) gain, eq. 7.25-7.26", minimum=0.0)
    hidden: int = setting(10, "hidden neurons L of the single network used when no nac.groups are given", minimum=1)
    seed: int = setting(0, "seed of the small random initial input weights V_hat", minimum=0)
    v_init_scale: float = setting(0.1, "V_hat(0) entries uniform in [-scale, scale]; W_hat(0) = 0", minimum=0.0)
    integrator: str = setting("heun", "weight integrator at the control rate: euler (explicit) or heun (RK2)",
                              choices=INTEGRATORS)
    kernel: str = setting("fused", "fused: the compiled per-network kernels (nd_control.nac_kernels); numpy: the "
                          "reference implementation (same equations, ~40 numpy calls per network and tick)",
                          choices=KERNELS)
    max_step_s: float = setting(0.01, "longest integration step (s); longer gaps between stamps are clipped, counted",
                                check=_positive)
    weight_bound: float = setting(1000.0, "bound on ||Z_hat||_F per network", check=_positive)
    weight_guard: str = setting("project", "what the bound does: project (scale onto the ball) or reset (initial "
                                "weights)", choices=WEIGHT_GUARDS)
    groups: Mapping[str, NacGroupParams] = named_groups(NacGroupParams)
    stance_gate_ramp_s: float = setting(0.1, "the stance gate's fade (s) at each touchdown and lift-off", minimum=0.0)
    prior: str = setting("none", "model term added to the NAC law: none (the thesis's model-free controller), "
                         "fixed_base (g(q) of the model), load_shared (humanoid double support, as pd.gravity_model), "
                         "contact_dynamics (a humanoid's contact-consistent inverse dynamics ID(q, q', q_d'') as "
                         "feedforward, nd_control.contact_dynamics)",
                         choices=("none", "fixed_base", "load_shared", "contact_dynamics"))

    def gains(self, joint_names: Sequence[str]) -> NacGains:
        """The design parameters, K_v and Lambda one per joint in ``joint_names`` order."""
        return NacGains(kv=self.kv.for_joints(joint_names), lam=self.lam.for_joints(joint_names), kz=self.kz,
                        zb=self.zb, f=self.f, g=self.g, kappa=self.kappa)

    def network_groups(self, joint_names: Sequence[str]) -> list[NetworkGroup]:
        """``nac.groups`` in configuration order, or one network over all joints (``nac.hidden``).
        The controller checks them (every joint in exactly one network)."""
        if not self.groups:
            return [NetworkGroup("all", tuple(joint_names), self.hidden)]
        return [NetworkGroup(name, group.joints, self.hidden if group.hidden is None else group.hidden,
                             f=group.f, g=group.g) for name, group in self.groups.items()]


def _unique_names(values: list[str]) -> str | None:
    if any(not v for v in values):
        return "has an empty joint name"
    return "lists a joint twice" if len(set(values)) != len(values) else None


@dataclass(frozen=True)
class StanceDampingParams(ConfigRecord):
    """``stance_damping.*``: extra damping on a foot's joints while it is on the ground
    (nd_control.stance_damping); no joints listed: off."""

    left_joints: tuple[str, ...] = setting([], "joints damped while the left foot touches (e.g. its ankle)",
                                           kind="str[]", check=_unique_names)
    right_joints: tuple[str, ...] = setting([], "joints damped while the right foot touches", kind="str[]",
                                            check=_unique_names)
    left_link: str = setting("l_foot", "the left foot's contact link (/nd_sim/contacts)")
    right_link: str = setting("r_foot", "the right foot's contact link (/nd_sim/contacts)")
    kd: tuple[float, ...] = setting([100.0], "K_s (N m s/rad): one value, or one per listed joint (left, then right)",
                                    kind="float[]", check=_non_negative_items)
    ramp_s: float = setting(0.1, "a foot's damping ramps in (touchdown) and out (lift-off) over this time",
                            minimum=0.0)
    single_support_only: bool = setting(False, "damp a foot only while it is the only foot on the ground")
    full_load_n: float = setting(0.0, "> 0: a foot's damping follows its measured normal force, "
                                 "min(1, F_n / full_load_n), instead of its contact flag; 0 = the flag",
                                 minimum=0.0)

    def build(self, joint_names: Sequence[str]) -> Any:
        """The StanceDamping term, or None when no joints are listed."""
        if not self.left_joints and not self.right_joints:
            return None
        from nd_control.stance_damping import StanceDamping

        try:
            return StanceDamping(joint_names, {self.left_link: self.left_joints, self.right_link: self.right_joints},
                                 self.kd, self.ramp_s, self.single_support_only, self.full_load_n)
        except ControlError as error:
            raise ConfigError("stance_damping", str(error)) from error


def _two_joints(values: list[str]) -> str | None:
    if not values:
        return None
    return None if len(values) == 2 and all(values) else "needs [pitch_joint, roll_joint] (or [] for none)"


@dataclass(frozen=True)
class CopLimitParams(ConfigRecord):
    """``cop_limit.*``: a loaded foot's ankle torques bounded to keep its centre of pressure inside the
    sole (nd_control.cop_limit); no joints listed: off."""

    left_joints: tuple[str, ...] = setting([], "the left ankle's [pitch, roll] joints", kind="str[]",
                                           check=_two_joints)
    right_joints: tuple[str, ...] = setting([], "the right ankle's [pitch, roll] joints", kind="str[]",
                                            check=_two_joints)
    left_link: str = setting("l_foot", "the left foot's contact link (/nd_sim/contacts)")
    right_link: str = setting("r_foot", "the right foot's contact link (/nd_sim/contacts)")
    sole_x_m: tuple[float, ...] = setting([-0.1, 0.1], "the sole's [rear, front] edge along the foot's x from "
                                          "the ankle (m)", kind="float[]", length=2)
    sole_half_width_m: float = setting(0.06, "half the sole's width about the ankle (m)", minimum=0.0)
    margin_m: float = setting(0.01, "the COP is kept this far inside the sole's edges (m)", minimum=0.0)

    def build(self, joint_names: Sequence[str]) -> Any:
        """The CopLimit term, or None when no joints are listed."""
        from nd_control.cop_limit import CopLimit, SoleSpec

        soles = [SoleSpec(link, joints[0], joints[1], self.sole_x_m[0], self.sole_x_m[1], self.sole_half_width_m)
                 for link, joints in ((self.left_link, self.left_joints), (self.right_link, self.right_joints))
                 if joints]
        if not soles:
            return None
        try:
            return CopLimit(joint_names, soles, self.margin_m)
        except ControlError as error:
            raise ConfigError("cop_limit", str(error)) from error


@dataclass(frozen=True)
class FeetParams(ConfigRecord):
    """``feet.*``: a humanoid's foot frames, for the load-shared gravity prior (nd_control.load_sharing)."""

    left_sole_frame: str = setting("l_foot_sole", "the left sole's frame (its origin the sole's centre, z up)")
    right_sole_frame: str = setting("r_foot_sole", "the right sole's frame")
    left_contact: str = setting("l_foot", "the left foot's contact link (/nd_sim/contacts)")
    right_contact: str = setting("r_foot", "the right foot's contact link (/nd_sim/contacts)")


@dataclass(frozen=True)
class ControlParams(ConfigRecord):
    """The controller's parameters (every key of the node but the model's)."""

    NODE = "nd_control"

    type: str = setting("nac", "joint controller: nac (neuro-adaptive, ch. 7), pd, computed_torque",
                        name="controller.type", choices=CONTROLLER_TYPES)
    torque_limit: TorqueLimitParams = nested(TorqueLimitParams)
    pd: PdParams = nested(PdParams)
    computed_torque: ComputedTorqueParams = nested(ComputedTorqueParams)
    nac: NacParams = nested(NacParams)
    stance_damping: StanceDampingParams = nested(StanceDampingParams)
    cop_limit: CopLimitParams = nested(CopLimitParams)
    feet: FeetParams = nested(FeetParams)


@dataclass(frozen=True)
class ControlConfig(ConfigRecord):
    """The control node's configuration: its model and its controller."""

    NODE = "nd_control"

    model: ModelParams = nested(ModelParams, name="")
    control: ControlParams = nested(ControlParams, name="")


#: The node's configuration record and its parameter schema (derived from it).
CONFIG = ControlConfig
PARAMS = ControlConfig.params()
CONTROL_PARAMS = ControlParams.params()


def _gravity_model(kind: str, config: ControlParams, robot_model: RobotModel, joint_names: tuple[str, ...]) -> Any:
    """g(q) in the node's joint order: ``fixed_base`` from the model, ``load_shared`` between the feet
    (``feet.*`` name their frames and contact links); ``contact_dynamics``: the contact-consistent inverse
    dynamics over that load sharing."""
    if kind == "contact_dynamics":
        from nd_control.contact_dynamics import ContactConsistentDynamics

        return ContactConsistentDynamics(_gravity_model("load_shared", config, robot_model, joint_names))
    if kind == "load_shared":
        from nd_control.load_sharing import ContactRampedGravity, LoadSharedGravity, LoadSharingConfig
        from nd_model.robot_model import ModelError

        pd, feet = config.pd, config.feet
        for key in ("left_sole_frame", "right_sole_frame"):
            try:
                robot_model.frame_id(getattr(feet, key))
            except ModelError as error:
                raise ConfigError(f"feet.{key}", "no such frame in the robot model", got=getattr(feet, key)) from error
        shared = LoadSharedGravity(robot_model, joint_names, LoadSharingConfig(
            left_sole_frame=feet.left_sole_frame, right_sole_frame=feet.right_sole_frame))
        return ContactRampedGravity(shared, pd.load_ramp_s, follow_contacts=pd.load_follows_contacts,
                                    contact_ramp_s=pd.contact_ramp_s,
                                    contact_names={feet.left_contact: "left", feet.right_contact: "right"})
    return JointOrderedModel(robot_model, robot_model.joint_names, joint_names)


def _computed_torque(config: ControlParams, robot_model: RobotModel, joint_names: tuple[str, ...],
                     limits: Any) -> ComputedTorqueController:
    ct = config.computed_torque
    model = robot_model
    if ct.model_urdf:
        from nd_model.robot_model import ModelError

        try:
            model = RobotModel(ct.model_urdf, floating_base=robot_model.floating_base)
        except ModelError as error:
            raise ConfigError("computed_torque.model_urdf", str(error)) from error
    if ct.model_mass_scale != 1.0:
        model = model.scaled(mass=ct.model_mass_scale)  # in memory, on the Pinocchio model
    try:
        ordered = JointOrderedModel(model, model.joint_names, joint_names)
    except ControlError as error:
        raise ConfigError("computed_torque.model_urdf", str(error)) from error
    contact_gravity = inverse_dynamics = None
    if ct.dynamics == "contact_consistent":
        if not model.floating_base:
            raise ConfigError("computed_torque.dynamics", "contact_consistent needs a floating-base robot (a humanoid)")
        inverse_dynamics = _gravity_model("contact_dynamics", config, model, joint_names)
        contact_gravity = inverse_dynamics.contacts  # the contact phases it follows
    elif ct.gravity_model == "load_shared":
        contact_gravity = _gravity_model("load_shared", config, model, joint_names)
    torque_gains = None
    if ct.feedback == "pd":
        torque_gains = (config.pd.kp.for_joints(joint_names), config.pd.kd.for_joints(joint_names))
    return ComputedTorqueController(joint_names, limits, ordered, ct.kp.for_joints(joint_names),
                                    ct.kd.for_joints(joint_names), contact_gravity, inverse_dynamics, torque_gains)


def _nac(config: ControlParams, robot_model: RobotModel, joint_names: tuple[str, ...],
         limits: Any) -> NeuroAdaptiveController:
    nac = config.nac
    if nac.prior == "contact_dynamics" and not robot_model.floating_base:
        raise ConfigError("nac.prior", "contact_dynamics needs a floating-base robot (a humanoid)")
    prior = None if nac.prior == "none" else _gravity_model(nac.prior, config, robot_model, joint_names)
    gated = {name: group.stance_contact for name, group in nac.groups.items() if group.stance_contact}
    gate = StanceGate(gated, nac.stance_gate_ramp_s) if gated else None
    try:
        return NeuroAdaptiveController(
            joint_names, limits, nac.network_groups(joint_names), nac.gains(joint_names), seed=nac.seed,
            v_init_scale=nac.v_init_scale, integrator=nac.integrator, max_step_s=nac.max_step_s,
            weight_bound=nac.weight_bound, weight_guard=nac.weight_guard, prior=prior, kernel=nac.kernel,
            stance_gate=gate)
    except NetworkGroupError as error:  # the controller checks the networks; the key names the group
        key = "nac.groups" if error.group is None or not nac.groups else f"nac.groups.{error.group}.{error.field}"
        raise ConfigError(key, error.message, **error.context) from error


def make_controller(config: ControlParams, robot_model: RobotModel, joint_names: Sequence[str]) -> Controller:
    """Build the configured control law (below) plus the optional stance damping."""
    controller = _control_law(config, robot_model, joint_names)
    damping = config.stance_damping.build(tuple(joint_names))
    if damping is not None:
        controller.attach_stance_damping(damping)
    cop_limit = config.cop_limit.build(tuple(joint_names))
    if cop_limit is not None:
        controller.attach_cop_limit(cop_limit)
    return controller


def _control_law(config: ControlParams, robot_model: RobotModel, joint_names: Sequence[str]) -> Controller:
    """Build the configured controller for ``joint_names`` (the node's order).

    ``robot_model``: URDF torque limits; gravity for PD; the model of computed torque unless
    ``computed_torque.model_urdf`` names another URDF.
    """
    joint_names = tuple(joint_names)
    try:
        limits = urdf_torque_limits(robot_model.effort_limit, robot_model.joint_names, joint_names,
                                    config.torque_limit.scale, config.torque_limit.fallback_n_m)
    except ControlError as error:
        raise ConfigError("joint_names", str(error)) from error
    if config.type == "pd":
        gravity = None
        if config.pd.gravity_compensation:
            gravity = _gravity_model(config.pd.gravity_model, config, robot_model, joint_names)
        return PDController(joint_names, limits, config.pd.kp.for_joints(joint_names),
                            config.pd.kd.for_joints(joint_names), gravity)
    if config.type == "computed_torque":
        return _computed_torque(config, robot_model, joint_names, limits)
    return _nac(config, robot_model, joint_names, limits)


def preflight(config: ControlConfig) -> None:
    """The orchestrator's check before any process starts: the model and the controller built from the
    parameters (per-joint gains against the joints, networks, torque limits); errors name the key."""
    robot = config.model.load("nd_control")
    try:
        make_controller(config.control, robot, robot.joint_names)  # its ConfigErrors name the key without the node
    except ConfigError:
        raise
    except NdError as error:
        raise ConfigError("nd_control.controller", str(error)) from error
