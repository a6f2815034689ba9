"""The assembled proprotor/pylon/wing system: generalised coordinates (``dofs``), frames and Taylor jets of the
kinematic chain (``frames``, ``jets``); the one system residual R(t, q, qdot, qddot), a pure function of its data
that owns the virtual-work sum (``system_residual``: wing tip, azimuth, hub frames and flap, pylon and hub bodies,
linear structure, air and section theory), with the blades as a component behind ``BladeComponent``
(``rigid_blades``, ``elastic_blades``); the parts it is made of: the hub types (``hubs``), the rotor frames and rigid
bodies (``rotor_kinematics``), the wing tip, wing and section data (``system_parts``); the two blade models, which
build the data and hold the declared contract (``models``, ``rigid_blade_model``, ``elastic_blade_model``); the
compiled evaluation with exact Jacobians (``compiled_residual``, ``model_evaluation``) and the one finite-difference
rule (``finite_differences``)."""
