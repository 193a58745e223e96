"""Dynamic neural network trajectory generator: relay-feedback RNN oscillator, shaping FFNNs, intelligent feedback."""
