"""The once-per-revolution map of a trimmed point as a discrete-time ``control.StateSpace``, for flutter-suppression
controller design with python-control.

About the windmill trim the linearised periodic system with generalised forces u on the six wing-tip coordinates
(forces [N] on x_h, y_h, z_h and moments [N m] on alpha_h, phi_h, zeta_h, e.g. from a wing-tip actuator or flaperon),

    x' = A(t) x + B(t) u,   x = (q - q*, qdot),   B(t) = [0; M(t)^-1 E],

(E selects the wing-tip rows; M the mass matrix of the linearisation, ``sim.solvers.linearization``) is sampled once per
revolution T = 2 pi / Omega with u held constant over each revolution (zero-order hold):

    x_{k+1} = Phi(T) x_k + Gamma u_k,   Gamma = int_0^T Phi(T, tau) B(tau) d tau,
    y_k = C x_k  with y the wing-tip displacements from trim.

Phi(T) is the monodromy matrix (its eigenvalues are the Floquet multipliers) and Gamma comes from the same Magnus
integration of the augmented system d/dt (x, u) = [[A, B], [0, 0]] (x, u) over one period, whose monodromy is
[[Phi, Gamma], [0, I]] (``ident.floquet``).
"""

from __future__ import annotations

import control
import numpy as np

from ident.floquet import floquet
from ident.periodic_matrix import PeriodicMatrix
from sim.solvers.linearization import DEFAULT_AZIMUTH_SAMPLES, linearize
from sim.solvers.trim import TrimResult

WING_TIP_COORDINATES = 6


def once_per_revolution_map(trim: TrimResult, *, azimuth_samples: int = DEFAULT_AZIMUTH_SAMPLES,
                            tolerance: float = 1e-10) -> control.StateSpace:
    """The discrete-time system (sampling time T = 2 pi / Omega) of the trimmed point ``trim`` (module docstring):
    states named ``<dof>`` and ``<dof>_rate`` of the model's layout, inputs ``force_<tip dof>``, outputs the six
    wing-tip displacements."""
    model = trim.model
    n = model.dimension
    system = linearize(model, trim.displacement, azimuth_samples=azimuth_samples)
    inputs = WING_TIP_COORDINATES
    selection = np.zeros((n, inputs))
    selection[:inputs, :inputs] = np.eye(inputs)
    augmented = np.zeros((azimuth_samples, 2 * n + inputs, 2 * n + inputs))
    augmented[:, : 2 * n, : 2 * n] = system.state_matrices
    augmented[:, n : 2 * n, 2 * n :] = np.linalg.solve(system.mass, np.broadcast_to(selection, (azimuth_samples, n,
                                                                                               inputs)))
    period = system.period
    monodromy = floquet(PeriodicMatrix.from_samples(augmented, period), period, tolerance=tolerance).monodromy
    transition = monodromy[: 2 * n, : 2 * n]
    input_matrix = monodromy[: 2 * n, 2 * n :]
    output_matrix = np.zeros((inputs, 2 * n))
    output_matrix[:, :inputs] = np.eye(inputs)
    names = list(model.layout.names)
    return control.ss(transition, input_matrix, output_matrix, np.zeros((inputs, inputs)), period,
                      states=names + [f"{name}_rate" for name in names],
                      inputs=[f"force_{name}" for name in names[:inputs]], outputs=names[:inputs],
                      name=f"{model.name} once-per-revolution map at inflow ratio {trim.inflow_ratio:.4g}")

