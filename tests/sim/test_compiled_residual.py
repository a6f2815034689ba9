"""The compiled residuals of both blade models (``sim.system.compiled_residual``) against the NumPy residual they
replaced, and their exact Jacobians against the finite-difference rule.

``data/residual_reference_fd7ed67.npz`` holds residuals of the NumPy-only code (commit fd7ed67, before the
residual was compiled) at random times, displacements, velocities and accelerations for the variants of
``reference_variants`` (written by running ``write_reference`` on that commit): the baseline, large offsets (precone,
delta-3, hinge offset, pylon centre of mass), no offsets, a three-bladed hingeless hub, and the elastic-blade model.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from sim.system.compiled_residual import padded_batch
from sim.config import load_config
from sim.system.finite_differences import difference_jacobians
from sim.system.models import build_model
from sim.parameters import HubType
from sim.system.operating_point import OperatingPoint
from sim.system.system_residual import system_residual

REFERENCE = Path(__file__).parent / "data" / "residual_reference_fd7ed67.npz"
OPERATING_POINT = OperatingPoint(1.1, 0.55, 0.4)


def reference_variants(parameters):
    """(key, model name, parameters) of the reference file."""
    rotor, pylon, rigid = parameters.rotor, parameters.pylon, parameters.rigid_blade
    yield "rigid_baseline", "rigid", parameters
    yield "rigid_offsets", "rigid", replace(parameters, rotor=replace(rotor, precone_deg=2.3, tan_delta3=0.3),
                                            rigid_blade=replace(rigid, hinge_offset=0.3),
                                            pylon=replace(pylon, centre_of_mass_forward_of_elastic_axis=0.9))
    yield "rigid_no_offsets", "rigid", replace(parameters, rotor=replace(rotor, precone_deg=0.0),
                                               rigid_blade=replace(rigid, hinge_offset=0.0),
                                               pylon=replace(pylon, centre_of_mass_forward_of_elastic_axis=0.0))
    yield "rigid_hingeless_three_blades", "rigid", replace(parameters, rotor=replace(rotor, hub=HubType.HINGELESS,
                                                                                   blade_count=3))
    yield "elastic_baseline", "elastic", parameters


def random_states(model, seed: int, count: int = 8):
    """Times in one revolution and states of the size of a perturbed flight (0.02 m, 0.05 rad; rates x 40 /s,
    accelerations x 1600 /s^2)."""
    rng = np.random.default_rng(seed)
    n = model.dimension
    period = 2.0 * math.pi / model.parameters.rotor.rotational_speed
    scale = np.array([0.02 if dof.unit == "m" else 0.05 for dof in model.layout.dofs])
    q, qd, qdd = (scale * rng.standard_normal((count, n)) * factor for factor in (1.0, 40.0, 1600.0))
    return rng.uniform(0.0, period, count), q, qd, qdd


def write_reference(path) -> None:
    """The reference file of the module docstring, from the code it runs on."""
    out = {}
    for key, name, parameters in reference_variants(load_config().parameters):
        model = build_model(parameters, name).with_operating_point(OPERATING_POINT)
        t, q, qd, qdd = random_states(model, seed=7)
        out.update({f"{key}/time": t, f"{key}/displacement": q, f"{key}/velocity": qd, f"{key}/acceleration": qdd,
                    f"{key}/residual": model.residual(t, q, qd, qdd)})
    np.savez_compressed(path, **out)


def _row_scaled_difference(a, b):
    """max |a - b| per coordinate over the samples, relative to the coordinate's largest |b|."""
    return float(np.max(np.abs(a - b) / np.max(np.abs(b), axis=0)))


@pytest.fixture(scope="module")
def parameters():
    return load_config().parameters


@pytest.mark.parametrize("variant", [v[0] for v in reference_variants(load_config().parameters)])
def test_residual_equals_the_numpy_code_it_replaced(parameters, variant):
    """Equivalence (the compilation changes no physics): at the stored random states the residual equals the one of
    the NumPy-only code to 1e-10 relative per coordinate (measured <= 3e-15)."""
    reference = np.load(REFERENCE)
    key, name, variant_parameters = next(v for v in reference_variants(parameters) if v[0] == variant)
    model = build_model(variant_parameters, name).with_operating_point(OPERATING_POINT)
    t, q, qd, qdd = (reference[f"{key}/{field}"] for field in ("time", "displacement", "velocity", "acceleration"))
    assert _row_scaled_difference(model.residual(t, q, qd, qdd), reference[f"{key}/residual"]) < 1e-10


def test_reference_file_is_reproduced_by_its_recipe(parameters):
    """The stored states are those ``random_states`` draws (so the reference can be rewritten on any commit)."""
    reference = np.load(REFERENCE)
    model = build_model(parameters, "rigid").with_operating_point(OPERATING_POINT)
    t, q, qd, qdd = random_states(model, seed=7)
    assert np.array_equal(t, reference["rigid_baseline/time"])
    assert np.array_equal(qdd, reference["rigid_baseline/acceleration"])


@pytest.mark.parametrize("name", ["rigid", "elastic"])
def test_compiled_and_numpy_evaluations_of_the_one_source_agree(parameters, name):
    """The same source evaluated by NumPy and by XLA: equal to rounding (1e-12 relative per coordinate)."""
    model = build_model(parameters, name).with_operating_point(OPERATING_POINT)
    t, q, qd, qdd = random_states(model, seed=11, count=5)
    assert _row_scaled_difference(model.residual(t, q, qd, qdd), model.numpy_residual(t, q, qd, qdd)) < 1e-12


def test_padded_batches_do_not_change_the_rows(parameters):
    """Batches are padded to powers of two (3 -> 4, 5 -> 8): each row equals its evaluation alone to rounding (a
    batch of 8 and one of 1 are different compiled programs, whose vectorised loops may round differently: 1e-14
    relative per coordinate), and the same batch twice gives the same numbers bit for bit."""
    model = build_model(parameters, "rigid").with_operating_point(OPERATING_POINT)
    t, q, qd, qdd = random_states(model, seed=3, count=5)
    batched = model.residual(t, q, qd, qdd)
    single = np.stack([model.residual(t[k], q[k], qd[k], qdd[k]) for k in range(5)])
    assert _row_scaled_difference(batched, single) < 1e-14
    assert np.array_equal(model.residual(t, q, qd, qdd), batched)
    assert [padded_batch(b) for b in (1, 2, 3, 5, 8, 9, 888)] == [1, 2, 4, 8, 8, 16, 1024]


def test_another_operating_point_and_parameter_set_reuse_the_compiled_code(parameters):
    """The numbers are an argument of the compiled code: a new inflow, collective and a changed pylon mass compile
    nothing new (the count of compilations of the structure stays), and give another residual."""
    model = build_model(parameters, "rigid").with_operating_point(OPERATING_POINT)
    t, q, qd, qdd = random_states(model, seed=5, count=2)
    first = model.residual(t, q, qd, qdd)
    compiled = model.evaluation.compiled
    before = compiled.compilations
    other = model.with_operating_point(OperatingPoint(0.6, 0.3, 0.1))
    heavier = model.with_parameters(replace(parameters, pylon=replace(parameters.pylon,
                                                                      mass=1.2 * parameters.pylon.mass)))
    assert not np.allclose(other.residual(t, q, qd, qdd), first)
    assert not np.allclose(heavier.residual(t, q, qd, qdd), first)
    assert compiled.compilations == before
    assert compiled.compile_seconds > 0.0


@pytest.mark.parametrize("name, hub", [("rigid", HubType.TEETERING), ("rigid", HubType.HINGELESS),
                                       ("elastic", HubType.TEETERING)])
def test_exact_jacobians_agree_with_the_finite_difference_rule(parameters, name, hub):
    """K, C, M by automatic differentiation against the one finite-difference rule (central differences with
    eps^(1/3) steps, relative error ~ eps^(2/3) ~ 4e-11 of the entries, times the curvature): 1e-6 of the largest
    entry of each row (measured ~1e-9); M exactly as linear (the FD quotient of a linear function) to 1e-9."""
    changed = replace(parameters, rotor=replace(parameters.rotor, hub=hub))
    model = build_model(changed, name).with_operating_point(OPERATING_POINT)
    t, q, qd, qdd = random_states(model, seed=13, count=3)
    exact = model.jacobians(t, q, qd, qdd)
    differences = difference_jacobians(model.residual, t, q, qd, qdd)[:3]
    for name, a, b, tolerance in zip(("K", "C", "M"), exact, differences, (1e-6, 1e-6, 1e-9)):
        scale = np.max(np.abs(b), axis=2, keepdims=True)
        assert np.max(np.abs(a - b) / scale) < tolerance, name


def test_exact_jacobians_detect_a_wrong_derivative(parameters):
    """The comparison above can fail: the Jacobians of another operating point differ from the finite differences
    at this one by far more than the tolerance."""
    model = build_model(parameters, "rigid").with_operating_point(OPERATING_POINT)
    t, q, qd, qdd = random_states(model, seed=13, count=1)
    wrong = model.with_operating_point(OperatingPoint(0.5, 0.3, 0.4)).jacobians(t, q, qd, qdd)[0]
    right = difference_jacobians(model.residual, t, q, qd, qdd)[0]
    assert np.max(np.abs(wrong - right) / np.max(np.abs(right), axis=2, keepdims=True)) > 1e-3


def test_the_traced_function_is_kept_on_disk_and_gives_the_same_numbers(parameters, tmp_path, monkeypatch):
    """A fresh compiled residual traces the source and writes its exported form; another one (a new process, in
    effect) loads it without tracing and gives the same numbers bit for bit, equal to the NumPy evaluation to
    rounding; a corrupted file is replaced, not used."""
    from sim.system.compiled_residual import CompiledResidual, exported_directory

    monkeypatch.setenv("WHIRLFLUTTER_JAX_CACHE", str(tmp_path))
    model = build_model(parameters, "rigid").with_operating_point(OPERATING_POINT)
    t, q, qd, qdd = random_states(model, seed=17, count=2)
    first = CompiledResidual(system_residual, model.residual_structure)
    values = first.evaluate(model._packed_data, t, q, qd, qdd)
    files = sorted(exported_directory().glob("*.jax-exported"))
    assert first.traced == 1 and len(files) == 1
    second = CompiledResidual(system_residual, model.residual_structure)
    assert np.array_equal(second.evaluate(model._packed_data, t, q, qd, qdd), values)
    assert second.traced == 0 and second.compilations == 1
    assert _row_scaled_difference(values, model.numpy_residual(t, q, qd, qdd)) < 1e-12
    files[0].write_bytes(b"not an exported function")
    third = CompiledResidual(system_residual, model.residual_structure)
    assert np.array_equal(third.evaluate(model._packed_data, t, q, qd, qdd), values)
    assert third.traced == 1 and files[0].read_bytes() != b"not an exported function"


def test_a_residual_compiled_for_few_batch_sizes_pads_and_chunks_without_changing_rows(parameters):
    """The elastic residual is compiled for batches of 1, 8 and 16 only: 37 rows go as chunks of 16, 16 and 5 (padded
    to 8), and equal the rows one by one to rounding (1e-13 relative per coordinate); no other size is compiled."""
    from sim.system.elastic_blade_model import COMPILED_BATCH_SIZES

    model = build_model(parameters, "elastic").with_operating_point(OPERATING_POINT)
    t, q, qd, qdd = random_states(model, seed=17, count=37)
    batched = model.residual(t, q, qd, qdd)
    single = np.stack([model.residual(t[k], q[k], qd[k], qdd[k]) for k in range(37)])
    assert _row_scaled_difference(batched, single) < 1e-13
    sizes = {key[-1][0] for key in model._compiled._executables if key[0] == "residual"}
    assert sizes <= set(COMPILED_BATCH_SIZES) and {8, 16} <= sizes


_COMPONENT_SOURCE = '''
from dataclasses import dataclass


@dataclass(frozen=True)
class UserRootFlap:
    """A hub component defined outside sim, as a user's new hub type would be."""

    index: int

    def motion(self, flap_map, q_jet, azimuth):
        return {body}
'''


def test_a_component_defined_outside_sim_keys_the_compiled_code_by_its_source(tmp_path, monkeypatch):
    """The key of a compiled program holds the source of every dataclass component of the structure
    (``component_fingerprints``): the same source gives the same key, an edited component (same name, same repr)
    another one, so an exported program traced from the old source is never loaded for the new; a component without
    a source file keeps nothing on disk (``persistent``)."""
    import importlib
    import sys
    from dataclasses import make_dataclass

    from sim.system.compiled_residual import component_fingerprints, persistent

    module_path = tmp_path / "user_hub_component.py"
    monkeypatch.syspath_prepend(str(tmp_path))
    module_path.write_text(_COMPONENT_SOURCE.format(body="0.0"))
    module = importlib.import_module("user_hub_component")
    baseline_structure = build_model(load_config().parameters, "rigid").evaluation.structure
    first = replace(baseline_structure, root_flap=module.UserRootFlap(3))
    same = replace(baseline_structure, root_flap=module.UserRootFlap(3))
    assert component_fingerprints(first) == component_fingerprints(same) and persistent(component_fingerprints(first))
    module_path.write_text(_COMPONENT_SOURCE.format(body="10.0"))  # another size: no stale bytecode on reload
    edited_module = importlib.reload(module)
    edited = replace(baseline_structure, root_flap=edited_module.UserRootFlap(3))
    assert repr(edited) == repr(first)
    assert component_fingerprints(edited) != component_fingerprints(first)
    sys.modules.pop("user_hub_component", None)
    interactive = make_dataclass("InteractiveRootFlap", [("index", int)], frozen=True)
    assert not persistent(component_fingerprints(replace(baseline_structure, root_flap=interactive(3))))
