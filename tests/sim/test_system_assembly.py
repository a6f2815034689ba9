"""The system residual assembled once (``sim.system.system_residual``), with the blades as components behind
``BladeComponent``, against the code it replaced, in which each blade model wrote its own residual.

``data/system_reference_f6256fd.npz`` holds, for the variants of ``reference_variants``, the residual (NumPy
evaluation of the one source), the kinetic plus strain energy and, for the two baselines, the rotor thrust and
torque of that code (commit f6256fd) at random times, displacements, velocities and accelerations; it was written by
``write_reference`` on that commit. The variants cover what the assembly routes differently per blade model: both
hubs, the rigid blades' hinge offset and precone, the elastic blades' mass- and tension-centre offsets, the wing in
finite elements and the vacuum.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from sim.config import load_config
from sim.parameters import HubType
from sim.system.models import build_model
from sim.system.operating_point import OperatingPoint

REFERENCE = Path(__file__).parent / "data" / "system_reference_f6256fd.npz"
OPERATING_POINT = OperatingPoint(1.05, 0.6, 0.35)


def reference_variants(parameters):
    """(key, model name, parameters, wing elements, vacuum) of the reference file."""
    rotor, rigid, blade = parameters.rotor, parameters.rigid_blade, parameters.blade
    three_hingeless = replace(parameters, rotor=replace(rotor, hub=HubType.HINGELESS, blade_count=3))
    offsets = replace(parameters, rotor=replace(rotor, precone_deg=2.1, tan_delta3=0.25),
                      rigid_blade=replace(rigid, hinge_offset=0.25))
    section_offsets = replace(parameters, blade=replace(blade, mass_centre_forward_of_elastic_axis=0.04,
                                                        tension_centre_forward_of_elastic_axis=-0.03))
    yield "rigid_baseline", "rigid", parameters, None, False
    yield "rigid_offsets", "rigid", offsets, None, False
    yield "rigid_hingeless_three_blades", "rigid", three_hingeless, None, False
    yield "rigid_wing_elements", "rigid", parameters, 3, False
    yield "rigid_vacuum", "rigid", offsets, None, True
    yield "elastic_baseline", "elastic", parameters, None, False
    yield "elastic_section_offsets", "elastic", section_offsets, None, False
    yield "elastic_hingeless_three_blades", "elastic", three_hingeless, None, False
    yield "elastic_wing_elements", "elastic", parameters, 2, False
    yield "elastic_vacuum", "elastic", section_offsets, None, True


def variant_model(name, parameters, wing_element_count, vacuum):
    model = build_model(parameters, name, wing_element_count=wing_element_count).with_operating_point(OPERATING_POINT)
    if vacuum:
        model = type(model)(model.parameters, model.operating_point, vacuum=True,
                            wing_element_count=wing_element_count)
    return model


def random_states(model, seed: int, count: int = 6):
    """Times in one revolution and states of the size of a perturbed flight (0.02 m, 0.05 rad, blade modes 0.3
    kg^1/2 m; rates x 40 /s, accelerations x 1600 /s^2)."""
    rng = np.random.default_rng(seed)
    n = model.dimension
    period = 2.0 * math.pi / model.parameters.rotor.rotational_speed
    scale = np.array([0.02 if dof.unit == "m" else 0.05 if dof.unit == "rad" else 0.3 for dof in model.layout.dofs])
    q, qd, qdd = (scale * rng.standard_normal((count, n)) * factor for factor in (1.0, 40.0, 1600.0))
    return rng.uniform(0.0, period, count), q, qd, qdd


def write_reference(path) -> None:
    """The reference file of the module docstring, from the code it runs on."""
    out = {}
    for key, name, parameters, elements, vacuum in reference_variants(load_config().parameters):
        model = variant_model(name, parameters, elements, vacuum)
        t, q, qd, qdd = random_states(model, seed=23)
        out.update({f"{key}/time": t, f"{key}/displacement": q, f"{key}/velocity": qd, f"{key}/acceleration": qdd,
                    f"{key}/residual": model.numpy_residual(t, q, qd, qdd),
                    f"{key}/energy": model.mechanical_energy(t, q, qd)})
        if key.endswith("baseline"):
            loads = [model.rotor_loads(t[k], q[k], qd[k], qdd[k]) for k in range(len(t))]
            out[f"{key}/rotor_loads"] = np.array([[load.thrust, load.torque] for load in loads])
    np.savez_compressed(path, **out)


def _row_scaled_difference(a, b):
    """max |a - b| per column over the samples, relative to the column's largest |b|."""
    a, b = np.atleast_2d(a.T).T, np.atleast_2d(b.T).T
    return float(np.max(np.abs(a - b) / np.max(np.abs(b), axis=0)))


@pytest.fixture(scope="module")
def parameters():
    return load_config().parameters


@pytest.fixture(scope="module")
def reference():
    return np.load(REFERENCE)


def _stored(reference, key):
    return tuple(reference[f"{key}/{field}"] for field in ("time", "displacement", "velocity", "acceleration"))


@pytest.mark.parametrize("variant", [v[0] for v in reference_variants(load_config().parameters)])
def test_the_assembled_residual_and_energy_equal_the_code_they_replaced(parameters, reference, variant):
    """Equivalence (the assembly changes no physics): residual and mechanical energy at the stored states equal
    those of the per-model code to 1e-10 relative per coordinate."""
    key, name, variant_parameters, elements, vacuum = next(v for v in reference_variants(parameters)
                                                          if v[0] == variant)
    model = variant_model(name, variant_parameters, elements, vacuum)
    t, q, qd, qdd = _stored(reference, key)
    assert _row_scaled_difference(model.numpy_residual(t, q, qd, qdd), reference[f"{key}/residual"]) < 1e-10
    assert _row_scaled_difference(model.mechanical_energy(t, q, qd), reference[f"{key}/energy"]) < 1e-10


@pytest.mark.parametrize("name", ["rigid", "elastic"])
def test_the_rotor_loads_equal_those_of_the_code_they_replaced(parameters, reference, name):
    """Rotor thrust and torque, now one function of the system for every blade component, equal the per-model
    functions' to 1e-10 relative."""
    key = f"{name}_baseline"
    model = variant_model(name, parameters, None, False)
    t, q, qd, qdd = _stored(reference, key)
    loads = [model.rotor_loads(t[k], q[k], qd[k], qdd[k]) for k in range(len(t))]
    assert _row_scaled_difference(np.array([[load.thrust, load.torque] for load in loads]),
                                  reference[f"{key}/rotor_loads"]) < 1e-10


def test_the_equivalence_check_detects_a_changed_physics(parameters, reference):
    """The comparison can fail: a pylon 1 % heavier changes the residual far beyond the tolerance."""
    key = "rigid_baseline"
    heavier = replace(parameters, pylon=replace(parameters.pylon, mass=1.01 * parameters.pylon.mass))
    model = variant_model("rigid", heavier, None, False)
    t, q, qd, qdd = _stored(reference, key)
    assert _row_scaled_difference(model.numpy_residual(t, q, qd, qdd), reference[f"{key}/residual"]) > 1e-4


def test_reference_file_is_reproduced_by_its_recipe(parameters, reference):
    """The stored states are those ``random_states`` draws (so the reference can be rewritten on any commit)."""
    model = variant_model("elastic", parameters, None, False)
    t, q, qd, qdd = random_states(model, seed=23)
    assert np.array_equal(t, reference["elastic_baseline/time"])
    assert np.array_equal(qdd, reference["elastic_baseline/acceleration"])
