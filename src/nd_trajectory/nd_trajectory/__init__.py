"""Dynamic neural network trajectory generator: relay-feedback RNN oscillator, shaping FFNNs, intelligent feedback.

The math is ROS-free (numpy only); ``node.py`` is the ROS adapter. Entry points:
``DnnSpec.from_mapping`` / ``DnnSpec.from_params`` (flat keys / the ``DnnParams`` record),
``load_or_train`` / ``train`` (cached training), ``DynamicNeuralNetwork.step`` (the reference),
``SPEC_PARAMS`` (the node's parameter declarations, derived from the records).
"""

from nd_trajectory.dnn import DnnOutput, DynamicNeuralNetwork
from nd_trajectory.spec import SPEC_PARAMS, DnnSpec
from nd_trajectory.training import TRAINING_CODE_VERSION, build_dnn, load_or_train, train

__all__ = ["SPEC_PARAMS", "TRAINING_CODE_VERSION", "DnnOutput", "DnnSpec", "DynamicNeuralNetwork", "build_dnn",
           "load_or_train", "train"]
