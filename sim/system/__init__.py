"""The assembled proprotor/pylon/wing system: generalised coordinates (``dofs``), frames and Taylor jets of the
kinematic chain (``frames``, ``jets``), the parts shared by the blade models (``system_parts``: wing tip, pylon and
hub bodies, stations, teeter spring), the two blade models and their declared contract (``models``), each one
residual R(t, q, qdot, qddot); the compiled evaluation with exact Jacobians (``compiled_residual``) and the one
finite-difference rule (``finite_differences``)."""
