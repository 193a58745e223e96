"""The controller node: answers every /joint_states with /joint_commands for the same stamp.

Lock-step: the command for stamp k is computed once both the measured state k and the joint
reference k are in; a re-sent stamp is answered from the cache. Realtime: every state is
answered with the latest reference (none yet: no command, the bridge holds its safe state).
The control law is chosen by the ``controller`` parameter (PD, computed torque, NAC).
"""

from __future__ import annotations

from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from trajectory_msgs.msg import JointTrajectory

from nd_common.lockstep import LockstepInputs
from nd_common.msgs import JointIndex, JointStateBuffer, joint_state_to_sample, msg_to_joint_reference
from nd_common.node import NdNode, main_for
from nd_common.qos import DATA_QOS
from nd_common.records import JointReference, JointSample
from nd_common.stamps import from_ns, seconds, to_ns
from nd_control.config import ControlConfig, make_controller


class ControlNode(NdNode):
    node_name = "nd_control"

    def __init__(self, **kwargs) -> None:
        super().__init__("nd_control", ControlConfig, **kwargs)
        config: ControlConfig = self.config
        self.robot = config.model.load("nd_control")
        self.controller = make_controller(config.control, self.robot, self.robot.joint_names)
        self.index = JointIndex(self.controller.joint_names)
        inputs = ["state", "reference"] + (["contacts"] if self.controller.uses_contacts else [])
        self.inputs = LockstepInputs(inputs, self._on_inputs)
        self.cache = self.inputs.cache
        self.latest_reference: JointReference | None = None
        self.command_pub = self.counted_publisher(JointState, "/joint_commands")
        self._command = JointStateBuffer(self.controller.joint_names)  # re-filled every tick
        self.filtered_error_pub = self.counted_publisher(Float64, "/nd_control/filtered_error")
        self.weight_norm_pub = self.counted_publisher(Float64, "/nd_control/weight_norm")
        self.subscribe(JointState, "/joint_states", self._on_state, DATA_QOS, required=True)
        self.subscribe(JointTrajectory, "/nd_ik/joint_reference", self._on_reference, DATA_QOS, required=True)
        self.latest_contacts: tuple[dict[str, bool], dict[str, float]] = ({}, {})
        if self.controller.uses_contacts:
            self.subscribe(JointState, "/nd_sim/contacts", self._on_contacts, DATA_QOS)
        self.get_logger().info(f"{type(self.controller).__name__} on {len(self.controller.joint_names)} joints")

    def _on_state(self, msg: JointState) -> None:
        sample = joint_state_to_sample(msg)
        if not self.lockstep:
            if self.latest_reference is not None:
                if self.controller.uses_contacts:
                    self.controller.update_contacts(seconds(sample.stamp_ns), *self.latest_contacts)
                self._answer(sample, self.latest_reference)
            return
        self.inputs.offer("state", sample.stamp_ns, sample)

    def _on_reference(self, msg: JointTrajectory) -> None:
        reference = msg_to_joint_reference(msg)
        self.latest_reference = reference
        if self.lockstep:
            self.inputs.offer("reference", reference.stamp_ns, reference)

    def _on_contacts(self, msg: JointState) -> None:
        # /nd_sim/contacts: name = link, position = 1.0 in contact, effort = normal force (N) (see nd_sim_bridge.node)
        flags = {name: value > 0.5 for name, value in zip(msg.name, msg.position, strict=True)}
        forces = dict(zip(msg.name, msg.effort, strict=True)) if len(msg.effort) == len(msg.name) else {}
        contacts = (flags, forces)
        self.latest_contacts = contacts
        if self.lockstep:
            self.inputs.offer("contacts", to_ns(msg.header.stamp), contacts)

    def _on_inputs(self, inputs: dict) -> None:
        if "contacts" in inputs:
            self.controller.update_contacts(seconds(inputs["state"].stamp_ns), *inputs["contacts"])
        self._answer(inputs["state"], inputs["reference"])

    def _answer(self, state: JointSample, reference: JointReference) -> None:
        with self.timed():
            self._compute_and_publish(state, reference)

    def _compute_and_publish(self, state: JointSample, reference: JointReference) -> None:
        q = self.index.reorder(state.names, state.position)
        qdot = self.index.reorder(state.names, state.velocity)
        q_d = self.index.reorder(reference.names, reference.position)
        qdot_d = self.index.reorder(reference.names, reference.velocity)
        qddot_d = self.index.reorder(reference.names, reference.acceleration)
        effort = self.controller.compute(seconds(state.stamp_ns), q, qdot, q_d, qdot_d, qddot_d)
        command = self._command.fill(from_ns(state.stamp_ns), None, None, effort)
        diagnostics = self.controller.diagnostics()
        # diagnostics first: the command lets the bridge step, and unstamped samples get the time of
        # the latest /clock (a later one would overtake them)
        self.cache.start(state.stamp_ns)
        self.cache.send(self.filtered_error_pub.publish, Float64(data=float(diagnostics.filtered_error_norm)))
        weight_norm = diagnostics.weight_norm  # None: not an adaptive controller, published as 0
        self.cache.send(self.weight_norm_pub.publish, Float64(data=0.0 if weight_norm is None else float(weight_norm)))
        self.cache.send(self.command_pub.publish, command)

    def statistics(self) -> dict:
        statistics = {"controller": type(self.controller).__name__, **self.controller.diagnostics().as_dict()}
        if self.controller.cop_limit is not None:
            statistics["cop_limited_samples"] = self.controller.cop_limit.limited_samples
        return statistics


NODE_CLASS = ControlNode


def main() -> None:
    main_for(ControlNode)


if __name__ == "__main__":
    main()
