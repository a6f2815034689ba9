"""Physical names of the coupled modes, by participation (paper IV: beta_0, beta_1, zeta_1, b, c, t ...).

Each label is a group of coordinates with a kinetic-energy weight at the rotor speed Omega:
- wing modes b, c, t (and the higher wing_roll, wing_yaw, wing_axial): the in-vacuo, non-rotating modes of the wing
  with pylon and rotor lumped at the hub; the participation of a Floquet mode is |phi_k^T M x_w|^2 (mass-normalised
  modes phi_k), each wing mode named by its dominant tip coordinate (z_h beam, x_h chord, alpha_h torsion ...);
- rotor modes (multiblade): beta0 collective flap (coning), beta1 differential flap (teeter, gimbal tilt, or the
  non-collective blade flap of a hingeless rotor), zeta0 collective lag, zeta1 the non-collective lag, weighted by
  the blades' flap inertia (the hub's share by ``sim.system.hubs.Hub.root_flap_gram``);
- rotor_azimuth / rotor_speed: the free rotor (polar inertia);
- a model with its own rotor coordinates (the elastic-blade modes) gives its rotor groups by
  ``rotor_label_weights()``; eta0 / eta1 name its higher blade modes (torsion, second flap and lag ...).
Labels in files are ASCII: beta0, beta1, zeta0, zeta1, b, c, t, wing_roll, wing_yaw, wing_axial, eta0, eta1,
rotor_azimuth, rotor_speed; a model with more modes than label groups names the others after the group they
participate in most, numbered from 2 (``eta1_2``, ``sim.solvers.mode_naming``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh
from scipy.optimize import linear_sum_assignment

from sim.system.dofs import DofKind

LABEL_NAMES: dict[str, str] = {
    "beta0": "collective flap",
    "beta1": "differential flap (teeter, gimbal tilt)",
    "zeta0": "collective lag",
    "zeta1": "differential lag",
    "b": "wing beam bending",
    "c": "wing chord bending",
    "t": "wing torsion",
    "wing_roll": "wing-tip roll (second beam)",
    "wing_yaw": "wing-tip yaw (second chord)",
    "wing_axial": "wing extension",
    "eta0": "collective higher blade modes",
    "eta1": "differential higher blade modes",
    "rotor_azimuth": "rotor azimuth (neutral)",
    "rotor_speed": "rotor speed",
}
_WING_DOF_LABEL = {"z_h": "b", "x_h": "c", "alpha_h": "t", "phi_h": "wing_roll", "zeta_h": "wing_yaw", "y_h": "wing_axial"}


@dataclass(frozen=True, eq=False)
class LabelGroup:
    """A label and the Hermitian weight W with participation energy mean_t p(t)^H W p(t) (displacement part);
    ``expected_frequency`` [rad/s]: the in-vacuo frequency of a wing mode (what a Floquet mode named after it has
    near zero airspeed), None for the rotor groups."""

    label: str
    name: str
    weight: np.ndarray
    expected_frequency: float | None = None


def label_groups(model) -> tuple[LabelGroup, ...]:
    """The label groups of a model (see module docstring)."""
    layout = model.layout
    n = layout.count
    omega = model.parameters.rotor.rotational_speed
    mass, stiffness = model.wing_structure
    eigenvalues, modes = eigh(stiffness, mass)
    wing_names = [d.name for d in layout.dofs[:6]]
    energy = np.abs(modes) ** 2 * np.diag(mass)[:, None]  # (dof, mode)
    rows, columns = linear_sum_assignment(-energy / energy.sum(axis=0))  # dof -> mode
    groups: list[LabelGroup] = []
    projection = mass @ modes  # eta = modes^T M x
    for dof_index, mode_index in zip(rows, columns):
        label = _WING_DOF_LABEL[wing_names[dof_index]]
        weight = np.zeros((n, n))
        vector = projection[:, mode_index]
        weight[:6, :6] = omega**2 * np.outer(vector, vector)
        groups.append(LabelGroup(label, LABEL_NAMES[label], weight,
                                 float(np.sqrt(max(eigenvalues[mode_index], 0.0)))))
    blade_count = model.blade_count
    inertia = model.blade_flap_inertia_about_hinge
    rotor_weight = blade_count * inertia * omega**2

    def rotor_group(label: str, indices, collective: bool) -> LabelGroup:
        weight = np.zeros((n, n))
        indices = list(indices)
        k = len(indices)
        mean = np.full((k, k), 1.0 / k)
        block = mean if collective else np.eye(k) - mean
        weight[np.ix_(indices, indices)] = rotor_weight * (block if k > 1 else np.eye(1))
        return LabelGroup(label, LABEL_NAMES[label], weight)

    rotor_weights = model.rotor_label_weights()
    if rotor_weights is not None:  # a model with its own rotor coordinates (the elastic blade modes)
        groups.extend(LabelGroup(label, LABEL_NAMES[label], weight) for label, weight in rotor_weights)
    else:
        hub_flap = model.hub.root_flap_gram(layout)
        if np.any(hub_flap):  # the hub flaps the blades cyclically (teeter, gimbal): coning is the collective flap
            groups.append(rotor_group("beta0", [layout.index("coning")], True))
            groups.append(LabelGroup("beta1", LABEL_NAMES["beta1"], inertia * omega**2 * hub_flap))
        else:
            flaps = layout.indices(DofKind.BLADE_FLAP)
            groups.append(rotor_group("beta0", flaps, True))
            groups.append(rotor_group("beta1", flaps, False))
        lags = layout.indices(DofKind.BLADE_LAG)
        groups.append(rotor_group("zeta0", lags, True))
        groups.append(rotor_group("zeta1", lags, False))
    azimuth = layout.index("rotor_azimuth")
    weight = np.zeros((n, n))
    weight[azimuth, azimuth] = rotor_weight
    groups.append(LabelGroup("rotor_speed", LABEL_NAMES["rotor_speed"], weight))
    if model.wing_element_count is not None:  # the wing modes of the wing in finite elements, internal nodes too
        from sim.structure.wing_finite_elements import uncondensed_label_groups

        return uncondensed_label_groups(model, tuple(groups), model.wing_element_count)
    return tuple(groups)


def dominant_coordinate(model, label: str) -> int:
    """Index of the coordinate that shows the mode ``label`` best, the channel its damping is measured on: a wing
    mode's naming tip coordinate (b: z_h, c: x_h, t: alpha_h ...), otherwise the coordinate of largest weight in
    the label's group (beta1: teeter, beta0: coning, zeta1: a lag ...)."""
    for dof, wing_label in _WING_DOF_LABEL.items():
        if wing_label == label:
            return model.layout.index(dof)
    for group in label_groups(model):
        if group.label == label:
            return int(np.argmax(np.abs(np.diag(group.weight))))
    raise KeyError(f"no label group {label!r}; labels: {', '.join(g.label for g in label_groups(model))}")


def participation(groups: tuple[LabelGroup, ...], displacement_samples: np.ndarray) -> np.ndarray:
    """Participation fractions (modes, groups) of periodic eigenvectors sampled as (M, n, modes)."""
    weights = np.stack([g.weight for g in groups])  # (g, n, n)
    covariance = np.einsum("tim,tjm->mij", displacement_samples.conj(), displacement_samples, optimize=True)
    energies = np.einsum("mij,gij->mg", covariance, weights, optimize=True).real
    energies = np.maximum(energies, 0.0)
    return energies / np.maximum(energies.sum(axis=1, keepdims=True), 1e-300)
