"""The high-fidelity test arm, its actuator, sensors and disturbances."""
