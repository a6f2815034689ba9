"""The physical model of a proprotor on a flexible wing and what is solved on it.

Folders by discipline: ``structure`` (blade beam, wing), ``aerodynamics`` (section loads), ``system`` (coordinates,
kinematics, the blade models' one residual, compiled with exact Jacobians), ``solvers`` (trim, linearisation,
Floquet point, mode names, time integrators), ``workflows`` (sweeps, studies, simulations, cross-checks, the paper's
reproduction); the inputs at the top (``config``, ``parameters``, ``units``) with ``caveats`` and ``errors``.
``sim`` uses ``ident`` for numerics and never imports ``viz``.
"""
