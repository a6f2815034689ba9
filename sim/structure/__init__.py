"""Structural dynamics of the parts: the rotating blade beam (finite elements, sampled fields, strain energies, the
modal basis) and the wing (condensed to its tip, or in finite elements). Matrices and energies; no kinematics of the
assembled system."""
