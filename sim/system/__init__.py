"""The assembled proprotor/pylon/wing system: generalised coordinates (``dofs``), frames and Taylor jets of the
kinematic chain (``frames``, ``jets``); the components every blade model is assembled from: the hub types
(``hubs``), the system's kinematics and rigid bodies (``rotor_kinematics``: azimuth, hub and root frames, pylon and
hub inertia, generalised forces of blade resultants, the stations' motion relative to the air), the wing tip and the
section data (``system_parts``); the two blade models and their declared contract (``models``), each one residual
R(t, q, qdot, qddot) as a pure function of its data (``rigid_blade_model.rigid_residual``,
``elastic_residual.elastic_residual``); the compiled evaluation with exact Jacobians (``compiled_residual``) and the
one finite-difference rule (``finite_differences``)."""
