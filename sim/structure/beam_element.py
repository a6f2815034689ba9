"""The 15-DOF Euler-Bernoulli beam element of a rotating blade and its linear structural matrices (paper eq 19).

Element degrees of freedom, in the order of the paper's eq 19 (Sivaneri & Chopra; the paper's Ref. 23):

    q_e = [u1 u2 u3 u4 | v1 v1' v2 v2' | w1 w1' w2 w2' | phi1 phi2 phi3]

- axial displacement u: cubic Lagrange polynomial through 4 equally spaced nodes, xi = 0, 1/3, 2/3, 1
  (u1 and u4 at the element ends, u2 and u3 inside);
- lag v (in the rotor plane, positive towards the leading edge, i.e. in the direction of rotation) and flap w
  (normal to the rotor plane, positive towards the thrust side): cubic Hermite polynomials in the end values and
  slopes;
- elastic torsion phi (nose up positive): quadratic Lagrange polynomial through xi = 0, 1/2, 1 (phi1 and phi3 at
  the ends, phi2 at the middle).

xi = (x - x_start) / l is the local coordinate, x the distance from the rotation axis [m] (no precone) and l the
element length. Slopes and all derivatives are with respect to x.

Linear structural matrices (Hodges & Dowell 1974, NASA TN D-7818, "Nonlinear equations of motion for the elastic
bending and torsion of twisted nonuniform rotor blades", in the rotating frame, linearised about the undeformed
blade; zero precone, no warping: lambda_T = 0 in eqs 13-15; chordwise mass-centre and tension-centre offsets e_g
and e_A from the elastic axis) come from the energies below. Section axes: eta along the chord towards the leading
edge, zeta normal to it; the section is pitched by the total pitch theta1 = theta_control + theta_pretwist about the
blade axis (eq 9 without the elastic torsion, eq 3). Equations of motion: M q_tt + G q_t + K q = F.

Strain energy, from the linear part of the axial strain eq 13,
    eps_xx = u' - v'' (eta cos th1 - zeta sin th1) - w'' (eta sin th1 + zeta cos th1),
and the shear strains eqs 14-15 (eps_x_eta = -zeta phi', eps_x_zeta = eta phi'), integrated over the section with
EI_lag = int E eta^2 dA (bending in the chord direction), EI_flap = int E zeta^2 dA (bending out of the chord plane),
int E eta zeta dA = 0 (principal axes):
    U = 1/2 int [ EA u'^2 + EI_vv v''^2 + 2 EI_vw v'' w'' + EI_ww w''^2 + GJ phi'^2 ] dx,
    EI_vv = EI_lag cos^2 th1 + EI_flap sin^2 th1,
    EI_ww = EI_flap cos^2 th1 + EI_lag sin^2 th1,
    EI_vw = (EI_lag - EI_flap) sin th1 cos th1                (structural flap-lag coupling)
gives the elastic stiffness. The nonlinear term (v'^2 + w'^2)/2 of eq 13 times the steady centrifugal tension
T(x) = Omega^2 int_x^R m r dr gives the geometric (centrifugal stiffening) term
    U_T = 1/2 int T (v'^2 + w'^2) dx.

Kinetic energy of a blade rotating at Omega about the shaft (the flap axis z). The section mass m sits at the mass
centre, the chordwise offset e_g from the elastic axis along the eta row of the deformed-section transformation
T_dc (paper eq 8, second order in the slopes, exact in the total pitch th = th1 + phi); in the rotating frame it is at
    X = x + u + d_x,  Y = v + d_y,  Z = w + d_z,
    d_x = -e_g (cos th v' + sin th w'),  d_y = e_g [cos th (1 - v'^2/2) - sin th v' w'],  d_z = e_g sin th (1 - w'^2/2),
and
    T_kin = 1/2 int m [ (X_t - Omega Y)^2 + (Y_t + Omega X)^2 + Z_t^2 ] dx + 1/2 int (I_theta - m e_g^2) phi_t^2 dx
          + 1/2 int Omega^2 [ (I_c - m e_g^2) cos^2 th + I_t sin^2 th ] dx                    (_t = d/dt)
(the point mass supplies m e_g^2 of the torsional inertia and of the propeller moment, the rest is the section
inertia about the mass centre), with I_c = int eta^2 dm and I_t = int zeta^2 dm per length about the elastic axis
(mass moments along the chord and through the thickness; I_c includes m e_g^2), I_theta = I_c + I_t. Bending rotary
inertia is neglected (Euler-Bernoulli). Expanded to second order in (u, v, w, phi) about the undeformed blade, with
c = cos th1, s = sin th1 and the first-order parts of the mass-centre position
    X1 = u - e_g (c v' + s w'),  Y1 = v - e_g s phi,  Z1 = w + e_g c phi,
and the second-order parts X2 = e_g phi (s v' - c w'), Y2 = -e_g c phi^2 / 2 - e_g (c v'^2 / 2 + s v' w')
(X0 = x, Y0 = e_g c), the kinetic
energy is, up to total time derivatives (x Y1_t, Y0 X1_t, ..., which do not enter the equations of motion),
    1/2 m (X1_t^2 + Y1_t^2 + Z1_t^2) + 1/2 (I_theta - m e_g^2) phi_t^2   -> mass matrix
        (on the elastic axis m (u_t^2 + v_t^2 + w_t^2)/2 and I_theta phi_t^2/2; from the offset the static-moment
        couplings m e_g (c w_t - s v_t) phi_t, the slope coupling -m e_g u_t (c v'_t + s w'_t) and
        m e_g^2 (c v'_t + s w'_t)^2 / 2; the m e_g^2 phi_t^2 / 2 of the offset completes I_theta);
    m Omega (X1 Y1_t - Y1 X1_t)                         -> Coriolis (gyroscopic) matrix
        G = 2 Omega int m (N_Y1^T N_X1 - N_X1^T N_Y1) (N_X1, N_Y1 the rows with X1 = N_X1 q, Y1 = N_Y1 q): the u-v
        coupling G_uv = -2 Omega int m N_u^T N_v, G_vu = -G_uv^T on the elastic axis, and with the offset u-phi,
        v-v', v-w', phi-v', phi-w' couplings;
    m Omega^2 (x X1 + Y0 Y1)                            -> steady loads: F_u = Omega^2 int m x N_u (centrifugal
        axial load) and the mass-centre offset load Omega^2 int m e_g [ c N_v - x (c N_v' + s N_w') ]
        (the in-plane centrifugal force m Omega^2 e_g c of the offset mass, and the moment of the radial force
        m Omega^2 x about the elastic axis); its -m Omega^2 e_g^2 s c phi is part of the propeller moment;
    m Omega^2 (X1^2 + Y1^2 + 2 x X2 + 2 Y0 Y2) / 2      -> centrifugal stiffness terms: on the elastic axis the
        axial and in-plane softening -Omega^2 int m N_u^T N_u, -Omega^2 int m N_v^T N_v; from the offset the
        mass-centre offset stiffness, from
            U_g = Omega^2 int m [ e_g u (c v' + s w') - e_g^2 (c v' + s w')^2 / 2 + e_g s v phi
                                  - x e_g phi (s v' - c w') + e_g^2 (c^2 v'^2 / 2 + s c v' w') ] dx
        (the last term from Y0 Y2: the slope terms of eq 8's d_y);
        its m e_g^2 (s^2 - c^2) phi^2 / 2 is part of the propeller moment;
    Omega^2 (I_c cos^2 th + I_t sin^2 th)/2             -> propeller (tennis-racket) moment, the sum of the section
        term of T_kin and the m e_g^2 parts above (so I_c is about the elastic axis): expanded about th = th1, a
        torsion stiffness Omega^2 (I_c - I_t) cos 2 th1 int N_phi^T N_phi and the steady moment
        F_phi = -Omega^2 (I_c - I_t) sin th1 cos th1 int N_phi (it turns the chord into the rotor plane).
With e_g = 0 this is the kinetic energy of the elastic axis at (x + u, v, w),
    T_kin = 1/2 int m [ (u_t - Omega v)^2 + (v_t + Omega (x + u))^2 + w_t^2 ] dx
          + 1/2 int [ I_theta phi_t^2 + Omega^2 (I_c cos^2 th + I_t sin^2 th) ] dx.

Tension-centre offset e_A (int E eta dA = EA e_A): the cross term -int E eps_0 eta kappa_c dA of the strain energy
of eq 13 (eps = eps_0 - eta kappa_c, kappa_c = v'' cos th + w'' sin th the curvature in the chord direction), with
EA eps_0 taken as the steady centrifugal tension T (Hodges & Dowell):
    U_A = - int T e_A [ v'' cos th + w'' sin th ] dx,   th = th1 + phi,
expanded to second order: the tension-centre offset load F_A = int T e_A (c N_v'' + s N_w'') and, from
    - int T e_A phi (c w'' - s v'') dx,
the tension-centre offset stiffness (v''-phi and w''-phi couplings, the classical T e_A terms of Hodges & Dowell).

Control system (``ControlPitch.control_system_stiffness`` K_c): without it the torsion field runs continuously from
the root through the pitch bearing (the yoke twists). With it the yoke inboard of the bearing does not pitch: the
torsion shape functions of the elements inboard of the bearing are zero, so these elements carry no GJ, torsional
inertia, propeller moment or offset-torsion terms, and the blade's torsion starts at the bearing node, where
``sim.structure.rotating_beam`` adds the spring U_c = K_c phi_bearing^2 / 2 to the elastic stiffness.

Terms of Hodges & Dowell not represented here (they need section data the XV-15 deck does not give, or are
nonlinear): the offset of the aerodynamic centre from the elastic axis (an aerodynamic term), the trapeze effect
T k_A^2 phi'^2 and the pretwist-extension coupling EA k_A^2 th1' u' phi', warping, the moderate-deflection terms
of eqs 13-15 (v'w'' products, u'-v'^2 couplings about a deflected state), second-order slope terms of the
mass-centre position (d_y, d_z above are exact in th but first order in the slopes) and precone.

Quadrature: Gauss-Legendre on each part of the element between the stations of the (piecewise linear) section
properties, so the integrals of piecewise polynomial integrands are exact: with n points per part, up to degree
2n - 1 (n = 4 integrates linearly varying m, EI, GJ with the cubic tension exactly).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, fields

import numpy as np

from sim.errors import BeamModelError

ELEMENT_DOF_COUNT = 15
AXIAL_DOFS = slice(0, 4)
LAG_DOFS = slice(4, 8)
FLAP_DOFS = slice(8, 12)
TORSION_DOFS = slice(12, 15)
_FIELD_DOFS = {"axial": AXIAL_DOFS, "lag": LAG_DOFS, "flap": FLAP_DOFS, "torsion": TORSION_DOFS}
AXIAL_NODE_POSITIONS = (0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0)
TORSION_NODE_POSITIONS = (0.0, 0.5, 1.0)
DEFAULT_QUADRATURE_POINTS = 5


def _lagrange_coefficients(nodes: tuple[float, ...]) -> np.ndarray:
    """Power-series coefficients in xi (row i: the polynomial that is 1 at node i and 0 at the others)."""
    vandermonde = np.vander(np.asarray(nodes), increasing=True)
    return np.linalg.solve(vandermonde, np.eye(len(nodes))).T


def _frozen(array: np.ndarray) -> np.ndarray:
    array = np.array(array, dtype=float)
    array.flags.writeable = False
    return array


_AXIAL_COEFFICIENTS = _frozen(_lagrange_coefficients(AXIAL_NODE_POSITIONS))
_TORSION_COEFFICIENTS = _frozen(_lagrange_coefficients(TORSION_NODE_POSITIONS))
# cubic Hermite in xi; the slope functions (rows 1 and 3) are multiplied by the element length when evaluated
_HERMITE_COEFFICIENTS = _frozen(
    [
        [1.0, 0.0, -3.0, 2.0],
        [0.0, 1.0, -2.0, 1.0],
        [0.0, 0.0, 3.0, -2.0],
        [0.0, 0.0, -1.0, 1.0],
    ]
)


def _evaluate(coefficients: np.ndarray, xi: np.ndarray, derivative: int) -> np.ndarray:
    """Values of d^k/dxi^k of each polynomial (rows of ``coefficients``) at ``xi``: shape xi.shape + (rows,). All rows
    at once (Horner's rule on the columns; the same arithmetic as row by row)."""
    columns = coefficients.T
    if derivative:
        columns = np.polynomial.polynomial.polyder(columns, derivative, axis=0)
    return np.moveaxis(np.polynomial.polynomial.polyval(xi, columns), 0, -1)


@dataclass(frozen=True, eq=False)
class ElementShapeFunctions:
    """Shape functions of the 15-DOF element and their x-derivatives at points xi of elements of length l.

    Arrays have shape xi.shape + (functions,): axial N_u (4), bending H (4, on [q1, q1', q2, q2'], the same for v
    and w), torsion N_phi (3). Derivatives are d/dx = (1/l) d/dxi.
    """

    axial: np.ndarray
    axial_slope: np.ndarray
    bending: np.ndarray
    bending_slope: np.ndarray
    bending_curvature: np.ndarray
    torsion: np.ndarray
    torsion_slope: np.ndarray


def shape_functions(local_coordinate: np.ndarray, length: np.ndarray) -> ElementShapeFunctions:
    """Shape functions at ``local_coordinate`` xi in [0, 1] of elements of ``length`` l [m] (broadcast together).

    Axial: cubic Lagrange, N_u,i(xi_j) = delta_ij at xi_j = 0, 1/3, 2/3, 1. Bending (cubic Hermite):
    H1 = 1 - 3 xi^2 + 2 xi^3, H2 = l (xi - 2 xi^2 + xi^3), H3 = 3 xi^2 - 2 xi^3, H4 = l (xi^3 - xi^2).
    Torsion: quadratic Lagrange through xi = 0, 1/2, 1.
    """
    xi, length = np.broadcast_arrays(np.asarray(local_coordinate, float), np.asarray(length, float))
    l = length[..., None]
    hermite_scale = np.concatenate([np.ones_like(l), l, np.ones_like(l), l], axis=-1)
    return ElementShapeFunctions(
        axial=_evaluate(_AXIAL_COEFFICIENTS, xi, 0),
        axial_slope=_evaluate(_AXIAL_COEFFICIENTS, xi, 1) / l,
        bending=_evaluate(_HERMITE_COEFFICIENTS, xi, 0) * hermite_scale,
        bending_slope=_evaluate(_HERMITE_COEFFICIENTS, xi, 1) * hermite_scale / l,
        bending_curvature=_evaluate(_HERMITE_COEFFICIENTS, xi, 2) * hermite_scale / l**2,
        torsion=_evaluate(_TORSION_COEFFICIENTS, xi, 0),
        torsion_slope=_evaluate(_TORSION_COEFFICIENTS, xi, 1) / l,
    )


@functools.lru_cache(maxsize=None)
def _gauss_legendre(point_count: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on [-1, 1] (read-only; computed once per count: an eigenvalue problem
    that the blade's modal basis would otherwise solve a few dozen times per rebuild)."""
    nodes, weights = np.polynomial.legendre.leggauss(point_count)
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights


def gauss_legendre_on_interval(start: np.ndarray, end: np.ndarray, point_count: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre points and weights on [start, end] (arrays broadcast): shapes start.shape + (point_count,).

    Exact for polynomials of degree 2 point_count - 1.
    """
    if point_count < 1:
        raise BeamModelError(f"quadrature needs at least one point per interval, got {point_count}")
    nodes, weights = _gauss_legendre(point_count)
    start = np.asarray(start, float)[..., None]
    end = np.asarray(end, float)[..., None]
    half = 0.5 * (end - start)
    return start + half * (nodes + 1.0), half * weights


@dataclass(frozen=True, eq=False)
class SpanwiseSectionProperties:
    """Blade (or beam) section properties at radial stations, linearly interpolated between them (SI).

    radius [m] from the rotation axis, strictly increasing; mass_per_length m [kg/m]; flap_bending_stiffness
    EI_flap = int E zeta^2 dA and lag_bending_stiffness EI_lag = int E eta^2 dA [N m^2] in the section principal axes
    (eta along the chord); torsional_stiffness GJ [N m^2]; axial_stiffness EA [N]; chordwise_mass_moment
    I_c = int eta^2 dm and thicknesswise_mass_moment I_t = int zeta^2 dm per length [kg m] about the elastic axis
    (torsional inertia I_theta = I_c + I_t); pretwist theta_t [rad], the built-in pitch of the principal axes, nose up;
    mass_centre_offset e_g and tension_centre_offset e_A [m], the chordwise distances of the section mass centre and
    of the tension centre (the centroid of the axial stiffness, int E eta dA = EA e_A) from the elastic axis, positive
    towards the leading edge. I_c is about the elastic axis, so it holds the parallel-axis part: I_c >= m e_g^2.
    The last station is the blade tip (the tension T vanishes there).
    """

    radius: np.ndarray
    mass_per_length: np.ndarray
    flap_bending_stiffness: np.ndarray
    lag_bending_stiffness: np.ndarray
    torsional_stiffness: np.ndarray
    axial_stiffness: np.ndarray
    chordwise_mass_moment: np.ndarray
    thicknesswise_mass_moment: np.ndarray
    pretwist: np.ndarray
    mass_centre_offset: np.ndarray
    tension_centre_offset: np.ndarray

    def __post_init__(self) -> None:
        names = [f.name for f in fields(self)]
        arrays = {name: np.atleast_1d(np.array(getattr(self, name), dtype=float)) for name in names}
        count = arrays["radius"].size
        if count < 2:
            raise BeamModelError("section properties need at least two stations (root and tip)")
        for name, array in arrays.items():
            if array.shape != (count,):
                raise BeamModelError(
                    f"section property '{name}' has {array.size} values but there are {count} radial stations"
                )
            if not np.all(np.isfinite(array)):
                raise BeamModelError(f"section property '{name}' holds a non-finite value")
        if np.any(np.diff(arrays["radius"]) <= 0.0):
            raise BeamModelError("section stations must have strictly increasing radius")
        if arrays["radius"][0] < 0.0:
            raise BeamModelError(f"section stations start at radius {arrays['radius'][0]} m; must be >= 0")
        for name in ("mass_per_length", "flap_bending_stiffness", "lag_bending_stiffness", "torsional_stiffness",
                     "axial_stiffness"):
            if np.any(arrays[name] <= 0.0):
                raise BeamModelError(f"section property '{name}' must be positive at every station")
        for name in ("chordwise_mass_moment", "thicknesswise_mass_moment"):
            if np.any(arrays[name] < 0.0):
                raise BeamModelError(f"section property '{name}' must be non-negative at every station")
        if np.any(arrays["chordwise_mass_moment"] + arrays["thicknesswise_mass_moment"] <= 0.0):
            raise BeamModelError(
                "torsional inertia I_c + I_t is zero at a station: give the section mass moments of inertia"
            )
        parallel_axis = arrays["mass_per_length"] * arrays["mass_centre_offset"] ** 2
        short = np.flatnonzero(arrays["chordwise_mass_moment"] < parallel_axis * (1.0 - 1e-12))
        if short.size:
            station = short[0]
            raise BeamModelError(
                f"at radius {arrays['radius'][station]:.6g} m the chordwise mass moment about the elastic axis "
                f"I_c = {arrays['chordwise_mass_moment'][station]:.6g} kg m is smaller than m e_g^2 = "
                f"{parallel_axis[station]:.6g} kg m of the mass-centre offset alone: I_c must be taken about the "
                "elastic axis (parallel-axis theorem), or the offset is too large"
            )
        for name, array in arrays.items():
            array.flags.writeable = False
            object.__setattr__(self, name, array)

    @classmethod
    def uniform(
        cls,
        root_radius: float,
        tip_radius: float,
        mass_per_length: float,
        flap_bending_stiffness: float,
        lag_bending_stiffness: float,
        torsional_stiffness: float,
        axial_stiffness: float,
        chordwise_mass_moment: float,
        thicknesswise_mass_moment: float,
        pretwist: float = 0.0,
        *,
        mass_centre_offset: float = 0.0,
        tension_centre_offset: float = 0.0,
    ) -> "SpanwiseSectionProperties":
        """A uniform beam from ``root_radius`` to ``tip_radius`` [m] with constant properties (SI); untwisted and
        with the mass and tension centres on the elastic axis unless given."""
        values = dict(
            mass_per_length=mass_per_length,
            flap_bending_stiffness=flap_bending_stiffness,
            lag_bending_stiffness=lag_bending_stiffness,
            torsional_stiffness=torsional_stiffness,
            axial_stiffness=axial_stiffness,
            chordwise_mass_moment=chordwise_mass_moment,
            thicknesswise_mass_moment=thicknesswise_mass_moment,
            pretwist=pretwist,
            mass_centre_offset=mass_centre_offset,
            tension_centre_offset=tension_centre_offset,
        )
        return cls(radius=np.array([root_radius, tip_radius]), **{k: np.full(2, v, float) for k, v in values.items()})

    @property
    def tip_radius(self) -> float:
        return float(self.radius[-1])

    def interpolate(self, name: str, radius: np.ndarray) -> np.ndarray:
        """Linear interpolation of the property ``name`` at ``radius`` [m] (inside the stations)."""
        return np.interp(radius, self.radius, getattr(self, name))

    def check_span(self, start: float, end: float) -> None:
        """Raise ``BeamModelError`` unless [start, end] lies within the stations."""
        tolerance = 1e-12 * max(1.0, self.tip_radius)
        if start < self.radius[0] - tolerance or end > self.tip_radius + tolerance:
            raise BeamModelError(
                f"the beam spans {start:.6g} m to {end:.6g} m but the section properties are given from "
                f"{self.radius[0]:.6g} m to {self.tip_radius:.6g} m; extend the section table or move the root"
            )


@dataclass(frozen=True)
class ControlPitch:
    """Control (collective) pitch theta_control [rad], applied outboard of the pitch bearing at
    ``pitch_bearing_radius`` [m]; inboard the structure (yoke, flexbeam) does not pitch.

    theta1(x) = theta_pretwist(x) + theta_control H(x - x_pitch_bearing)  (paper eq 9 without elastic torsion).

    ``control_system_stiffness`` K_c [N m/rad] is how the blade is held in torsion:
    - None: no control-system flexibility; the structure is continuous in torsion through the bearing (the yoke twists
      with the blade's elastic torsion phi), which the root boundary holds;
    - K_c > 0: the control system (pitch link) holds the blade at the bearing: the yoke inboard does not pitch, phi = 0
      there (the torsion field of the elements inboard of the bearing is removed), and the blade's phi, which starts at
      the bearing, is tied to the rigid control input by the torsion spring of strain energy
          U_c = K_c phi(x_bearing+)^2 / 2.
    """

    collective: float
    pitch_bearing_radius: float = 0.0
    control_system_stiffness: float | None = None

    def __post_init__(self) -> None:
        stiffness = self.control_system_stiffness
        if stiffness is not None and not (math.isfinite(stiffness) and stiffness > 0.0):
            raise BeamModelError(
                f"the control-system stiffness must be a positive finite torsion stiffness [N m/rad], got {stiffness}; "
                "give None for a blade held in torsion through the yoke from the root"
            )

    @property
    def has_control_system_spring(self) -> bool:
        """True when the control-system spring holds the torsion at the bearing (no torsion inboard of it)."""
        return self.control_system_stiffness is not None

    def at(self, radius: np.ndarray) -> np.ndarray:
        radius = np.asarray(radius, float)
        return np.where(radius >= self.pitch_bearing_radius, self.collective, 0.0)

    def element_has_torsion(self, start_radius: np.ndarray, end_radius: np.ndarray) -> np.ndarray:
        """Whether each element [start, end] [m] carries the elastic torsion field: all of them without a control-system
        spring; with one, those outboard of the bearing. An element across the bearing is an error (the torsion field
        is discontinuous there: the mesh needs a node at the bearing)."""
        start, end = np.asarray(start_radius, float), np.asarray(end_radius, float)
        if not self.has_control_system_spring:
            return np.ones(start.shape, dtype=bool)
        bearing = self.pitch_bearing_radius
        tolerance = 1e-12 * max(1.0, abs(bearing), float(np.max(np.abs(end))))
        across = (start < bearing - tolerance) & (end > bearing + tolerance)
        if np.any(across):
            raise BeamModelError(
                f"an element spans {start[across][0]:.6g} m to {end[across][0]:.6g} m across the pitch bearing at "
                f"{bearing:.6g} m, where the control-system spring holds the torsion: put a node at the bearing"
            )
        return start >= bearing - tolerance


def centrifugal_tension(
    properties: SpanwiseSectionProperties, radius: np.ndarray, rotational_speed: float
) -> np.ndarray:
    """Steady centrifugal tension T(x) = Omega^2 int_x^R m(r) r dr [N] at ``radius`` x [m] (R the tip station).

    Exact for the piecewise linear m(r) of the stations (two-point Gauss on each part integrates m r exactly).
    """
    radius = np.asarray(radius, float)
    stations = properties.radius
    properties.check_span(float(np.min(radius)), float(np.max(radius)))
    points, weights = gauss_legendre_on_interval(stations[:-1], stations[1:], 2)
    segment = np.sum(weights * points * properties.interpolate("mass_per_length", points), axis=-1)
    outboard_of_station = np.concatenate([np.cumsum(segment[::-1])[::-1], [0.0]])
    upper_index = np.clip(np.searchsorted(stations, radius, side="right"), 1, stations.size - 1)
    upper = stations[upper_index]
    points, weights = gauss_legendre_on_interval(radius, upper, 2)
    partial = np.sum(weights * points * properties.interpolate("mass_per_length", points), axis=-1)
    return rotational_speed**2 * (outboard_of_station[upper_index] + partial)


@dataclass(frozen=True, eq=False)
class RotatingBeamElementMatrices:
    """Linear structural matrices of a batch of elements, each (elements, 15, 15) or (elements, 15), SI.

    Stiffness parts (see the module docstring for each origin): ``elastic_stiffness`` (EA, EI in the pitched
    principal axes, GJ), ``tension_stiffness`` (centrifugal stiffening T on v', w'), ``centrifugal_softening_stiffness``
    (-m Omega^2 on u and v), ``propeller_moment_stiffness`` (Omega^2 (I_c - I_t) cos 2 theta1 on phi, I_c about the
    elastic axis), ``mass_centre_offset_stiffness`` (the centrifugal terms of the mass-centre offset e_g: u-v', u-w',
    v'-v', v'-w', w'-w', v-phi, v'-phi, w'-phi) and ``tension_centre_offset_stiffness`` (T e_A on v''-phi, w''-phi).
    ``mass`` (m on u, v, w; I_theta on phi; the mass-centre offset couplings), ``coriolis`` (skew gyroscopic matrix G,
    M q_tt + G q_t + K q = F). Loads: ``centrifugal_axial_load`` (Omega^2 int m x N_u), ``propeller_moment_load``
    (-Omega^2 (I_c - I_t) sin theta1 cos theta1 int N_phi), ``mass_centre_offset_load``
    (Omega^2 int m e_g [cos theta1 N_v - x (cos theta1 N_v' + sin theta1 N_w')]) and ``tension_centre_offset_load``
    (int T e_A (cos theta1 N_v'' + sin theta1 N_w'')). The offset parts are exactly zero without offsets.
    """

    elastic_stiffness: np.ndarray
    tension_stiffness: np.ndarray
    centrifugal_softening_stiffness: np.ndarray
    propeller_moment_stiffness: np.ndarray
    mass_centre_offset_stiffness: np.ndarray
    tension_centre_offset_stiffness: np.ndarray
    mass: np.ndarray
    coriolis: np.ndarray
    centrifugal_axial_load: np.ndarray
    propeller_moment_load: np.ndarray
    mass_centre_offset_load: np.ndarray
    tension_centre_offset_load: np.ndarray

    @property
    def stiffness(self) -> np.ndarray:
        """K = K_elastic + K_tension + K_softening + K_propeller + K_mass_centre_offset + K_tension_centre_offset."""
        return (self.elastic_stiffness + self.tension_stiffness + self.centrifugal_softening_stiffness
                + self.propeller_moment_stiffness + self.mass_centre_offset_stiffness
                + self.tension_centre_offset_stiffness)

    @property
    def load(self) -> np.ndarray:
        """Steady load F = F_centrifugal + F_propeller + F_mass_centre_offset + F_tension_centre_offset (the right
        side of K q = F for the steady state)."""
        return (self.centrifugal_axial_load + self.propeller_moment_load + self.mass_centre_offset_load
                + self.tension_centre_offset_load)


def _element_quadrature(
    start: np.ndarray, end: np.ndarray, breakpoints: np.ndarray, point_count: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gauss points of every element, split at the ``breakpoints`` inside it.

    Returns (element index, radius, weight) of all points, grouped by element in order.
    """
    element_index, lower, upper = [], [], []
    for index, (a, b) in enumerate(zip(start, end)):
        inside = breakpoints[(breakpoints > a) & (breakpoints < b)]
        edges = np.concatenate([[a], inside, [b]])
        element_index.append(np.full(edges.size - 1, index))
        lower.append(edges[:-1])
        upper.append(edges[1:])
    element_index = np.concatenate(element_index)
    radius, weight = gauss_legendre_on_interval(np.concatenate(lower), np.concatenate(upper), point_count)
    return np.repeat(element_index, point_count), radius.ravel(), weight.ravel()


def rotating_beam_element_matrices(
    start_radius: np.ndarray,
    length: np.ndarray,
    properties: SpanwiseSectionProperties,
    control_pitch: ControlPitch,
    rotational_speed: float,
    quadrature_points: int = DEFAULT_QUADRATURE_POINTS,
) -> RotatingBeamElementMatrices:
    """Linear structural matrices of the 15-DOF elements [start_radius, start_radius + length] [m].

    Properties vary along each element as given by ``properties`` (linear between stations); the total pitch is
    theta1 = pretwist + control pitch (``control_pitch``); ``rotational_speed`` Omega [rad/s] (0: a non-rotating
    beam, e.g. the wing). Terms and their origin are listed in the module docstring (Hodges & Dowell 1974), including
    the mass-centre offset e_g (mass, Coriolis, stiffness and load) and the tension-centre offset e_A (stiffness and
    load) of the section properties. With a control-system spring in ``control_pitch`` the elements inboard of the
    pitch bearing carry no torsion (``ControlPitch.element_has_torsion``); the spring itself is a nodal term of the
    assembly (``sim.structure.rotating_beam.assemble_rotating_beam``).
    """
    start = np.atleast_1d(np.asarray(start_radius, float))
    length = np.atleast_1d(np.asarray(length, float))
    start, length = np.broadcast_arrays(start, length)
    if np.any(length <= 0.0):
        raise BeamModelError("every element must have a positive length")
    end = start + length
    properties.check_span(float(start.min()), float(end.max()))
    breakpoints = np.concatenate([properties.radius, [control_pitch.pitch_bearing_radius]])
    element, radius, weight = _element_quadrature(start, end, breakpoints, quadrature_points)
    element_length = length[element]
    shapes = shape_functions((radius - start[element]) / element_length, element_length)
    # the torsion field phi: zero on the elements inboard of the bearing held by a control-system spring
    has_torsion = control_pitch.element_has_torsion(start, end)[element][:, None].astype(float)
    torsion_shape, torsion_slope = shapes.torsion * has_torsion, shapes.torsion_slope * has_torsion

    def value(name: str) -> np.ndarray:
        return properties.interpolate(name, radius)

    omega2 = rotational_speed**2
    mass_per_length = value("mass_per_length")
    chordwise, thicknesswise = value("chordwise_mass_moment"), value("thicknesswise_mass_moment")
    # theta1 at a Gauss point just outboard of the bearing must see the collective: evaluate at the point itself
    pitch = value("pretwist") + control_pitch.at(radius)
    cos, sin = np.cos(pitch), np.sin(pitch)
    flap, lag = value("flap_bending_stiffness"), value("lag_bending_stiffness")
    stiffness_vv = lag * cos**2 + flap * sin**2
    stiffness_ww = flap * cos**2 + lag * sin**2
    stiffness_vw = (lag - flap) * sin * cos
    tension = centrifugal_tension(properties, radius, rotational_speed)

    count = start.size
    starts = np.flatnonzero(np.r_[True, element[1:] != element[:-1]])

    def integrate(weights: np.ndarray, left: np.ndarray, right: np.ndarray) -> np.ndarray:
        products = np.einsum("p,pi,pj->pij", weight * weights, left, right)
        return np.add.reduceat(products, starts, axis=0)

    def integrate_vector(weights: np.ndarray, shape: np.ndarray) -> np.ndarray:
        return np.add.reduceat((weight * weights)[:, None] * shape, starts, axis=0)

    def blank() -> np.ndarray:
        return np.zeros((count, ELEMENT_DOF_COUNT, ELEMENT_DOF_COUNT))

    H, dH, ddH = shapes.bending, shapes.bending_slope, shapes.bending_curvature
    elastic = blank()
    elastic[:, AXIAL_DOFS, AXIAL_DOFS] = integrate(value("axial_stiffness"), shapes.axial_slope, shapes.axial_slope)
    elastic[:, LAG_DOFS, LAG_DOFS] = integrate(stiffness_vv, ddH, ddH)
    elastic[:, FLAP_DOFS, FLAP_DOFS] = integrate(stiffness_ww, ddH, ddH)
    coupling = integrate(stiffness_vw, ddH, ddH)
    elastic[:, LAG_DOFS, FLAP_DOFS] = coupling
    elastic[:, FLAP_DOFS, LAG_DOFS] = np.swapaxes(coupling, 1, 2)
    elastic[:, TORSION_DOFS, TORSION_DOFS] = integrate(value("torsional_stiffness"), torsion_slope, torsion_slope)

    geometric = blank()
    tension_block = integrate(tension, dH, dH)
    geometric[:, LAG_DOFS, LAG_DOFS] = tension_block
    geometric[:, FLAP_DOFS, FLAP_DOFS] = tension_block

    softening = blank()
    softening[:, AXIAL_DOFS, AXIAL_DOFS] = -omega2 * integrate(mass_per_length, shapes.axial, shapes.axial)
    softening[:, LAG_DOFS, LAG_DOFS] = -omega2 * integrate(mass_per_length, H, H)

    propeller = blank()
    propeller[:, TORSION_DOFS, TORSION_DOFS] = omega2 * integrate(
        (chordwise - thicknesswise) * np.cos(2.0 * pitch), torsion_shape, torsion_shape
    )

    mass = blank()
    mass[:, AXIAL_DOFS, AXIAL_DOFS] = integrate(mass_per_length, shapes.axial, shapes.axial)
    bending_mass = integrate(mass_per_length, H, H)
    mass[:, LAG_DOFS, LAG_DOFS] = bending_mass
    mass[:, FLAP_DOFS, FLAP_DOFS] = bending_mass
    mass[:, TORSION_DOFS, TORSION_DOFS] = integrate(chordwise + thicknesswise, torsion_shape, torsion_shape)

    coriolis = blank()
    axial_lag = 2.0 * rotational_speed * integrate(mass_per_length, shapes.axial, H)
    coriolis[:, AXIAL_DOFS, LAG_DOFS] = -axial_lag
    coriolis[:, LAG_DOFS, AXIAL_DOFS] = np.swapaxes(axial_lag, 1, 2)

    centrifugal_load = np.zeros((count, ELEMENT_DOF_COUNT))
    centrifugal_load[:, AXIAL_DOFS] = omega2 * integrate_vector(mass_per_length * radius, shapes.axial)
    propeller_load = np.zeros((count, ELEMENT_DOF_COUNT))
    propeller_load[:, TORSION_DOFS] = -omega2 * integrate_vector((chordwise - thicknesswise) * sin * cos, torsion_shape)

    # mass-centre offset: rows N of the first-order mass-centre position, X1 = N_X q etc., split into the
    # elastic-axis part (X_ea = u, Y_ea = v, Z_ea = w) and the offset part (d_x, d_y, d_z to first order)
    offset = value("mass_centre_offset")
    points = radius.size

    def row(**blocks: np.ndarray) -> np.ndarray:
        full = np.zeros((points, ELEMENT_DOF_COUNT))
        for name, block in blocks.items():
            full[:, _FIELD_DOFS[name]] = block
        return full

    axial_row, lag_row, flap_row = row(axial=shapes.axial), row(lag=H), row(flap=H)
    torsion_row, lag_slope_row = row(torsion=torsion_shape), row(lag=dH)
    x_offset = row(lag=-(offset * cos)[:, None] * dH, flap=-(offset * sin)[:, None] * dH)
    y_offset = row(torsion=-(offset * sin)[:, None] * torsion_shape)
    z_offset = row(torsion=(offset * cos)[:, None] * torsion_shape)

    def symmetric(weights: np.ndarray, left: np.ndarray, right: np.ndarray) -> np.ndarray:
        product = integrate(weights, left, right)
        return product + np.swapaxes(product, 1, 2)

    # 1/2 m (X1_t^2 + Y1_t^2 + Z1_t^2) less the elastic-axis part; the m e_g^2 phi_t^2 of d_y, d_z is in I_theta
    # int m (2 u d_x + d_x^2): the same form in the kinetic energy of the velocities and in the centrifugal potential
    axial_offset = symmetric(mass_per_length, axial_row, x_offset) + integrate(mass_per_length, x_offset, x_offset)
    mass_offset = (axial_offset + symmetric(mass_per_length, lag_row, y_offset)
                   + symmetric(mass_per_length, flap_row, z_offset))
    mass = mass + mass_offset
    # m Omega (X1 Y1_t - Y1 X1_t) less the elastic-axis part: G = 2 Omega int m (N_Y^T N_X - N_X^T N_Y)
    gyroscopic = (integrate(mass_per_length, lag_row, x_offset) + integrate(mass_per_length, y_offset, axial_row)
                  + integrate(mass_per_length, y_offset, x_offset))
    coriolis = coriolis + 2.0 * rotational_speed * (gyroscopic - np.swapaxes(gyroscopic, 1, 2))
    # -m Omega^2 (X1^2 + Y1^2 + 2 x X2)/2 less the elastic-axis part; the m e_g^2 phi^2 terms are in the propeller
    slope_twist = row(lag=sin[:, None] * dH, flap=-cos[:, None] * dH)
    mass_centre_stiffness = -omega2 * (
        axial_offset + symmetric(mass_per_length, lag_row, y_offset)
        + symmetric(mass_per_length * offset * radius, slope_twist, torsion_row)
    ) + omega2 * (  # Y0 Y2: the second-order slope terms of d_y (paper eq 8)
        integrate(mass_per_length * offset**2 * cos**2, lag_slope_row, lag_slope_row)
        + symmetric(mass_per_length * offset**2 * sin * cos, lag_slope_row, row(flap=dH))
    )
    mass_centre_load = omega2 * (
        integrate_vector(mass_per_length * radius, x_offset) + integrate_vector(mass_per_length * offset * cos, lag_row)
    )

    # tension-centre offset: U_A = -int T e_A [v'' cos th + w'' sin th]
    tension_moment = tension * value("tension_centre_offset")
    tension_centre_load = integrate_vector(
        tension_moment, row(lag=cos[:, None] * ddH, flap=sin[:, None] * ddH)
    )
    tension_centre_stiffness = -symmetric(
        tension_moment, row(lag=-sin[:, None] * ddH, flap=cos[:, None] * ddH), torsion_row
    )

    return RotatingBeamElementMatrices(
        elastic_stiffness=elastic,
        tension_stiffness=geometric,
        centrifugal_softening_stiffness=softening,
        propeller_moment_stiffness=propeller,
        mass_centre_offset_stiffness=mass_centre_stiffness,
        tension_centre_offset_stiffness=tension_centre_stiffness,
        mass=mass,
        coriolis=coriolis,
        centrifugal_axial_load=centrifugal_load,
        propeller_moment_load=propeller_load,
        mass_centre_offset_load=mass_centre_load,
        tension_centre_offset_load=tension_centre_load,
    )
