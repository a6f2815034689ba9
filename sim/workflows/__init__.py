"""Studies built from the solvers: inflow sweeps and parametric studies (with the point cache and executors),
time simulations with their perturbations and monitors, onset prediction, Floquet/identification cross-checks, the
paper's statements, their measured reasons and the whole reproduction."""
