"""Joint controllers: neuro-adaptive (two-layer NN, online tuning), PD, computed torque."""
