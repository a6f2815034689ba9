"""Section aerodynamics: quasi-steady strip theory of a blade section in its deformed frame (``quasi_steady``).
A theory with states would be another module here, fed the same section kinematics."""
