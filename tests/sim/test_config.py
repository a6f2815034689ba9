"""Configuration loading: the embedded baseline holds Table 1 of the paper; bad input names the key and file."""

import dataclasses
import math
import subprocess
import sys

import numpy as np
import pytest

from sim.structure.beam_element import ControlPitch
from sim.config import load_config, load_config_text
from sim.structure.blade_fe_sampling import blade_beam
from sim.system.elastic_blade_model import ElasticBladeModel
from sim.errors import ConfigError
from sim.system.operating_point import OperatingPoint
from sim.structure.rotating_beam import RootBoundary, assemble_rotating_beam, xv15_blade_mesh, xv15_section_properties
from sim.units import FOOT, POUND_FORCE


def test_baseline_holds_table_1():
    """Singh & Chopra, Table 1 (baseline tiltrotor system)."""
    p = load_config().parameters
    assert p.rotor.blade_count == 2 and p.rotor.hub.value == "teetering"
    assert p.rotor.radius == pytest.approx(12.5 * FOOT)
    assert p.rotor.lock_number == 3.83 and p.rotor.solidity == 0.089
    assert p.rotor.tan_delta3 == -0.268 and p.rotor.pitch_flap_coupling == 0.268
    assert p.rotor.precone_deg == 0.0
    assert p.rotor.rotational_speed == 48.0
    assert p.rotor.rotational_speed * p.rotor.radius == pytest.approx(600 * FOOT, rel=1e-12)
    assert p.wing.semispan == pytest.approx(16.65 * FOOT)
    assert p.wing.chord == pytest.approx(5.16 * FOOT)
    assert p.pylon.mast_height == pytest.approx(4.28 * FOOT)
    lbft2 = POUND_FORCE * FOOT**2
    assert p.wing.beam_bending_stiffness == pytest.approx(3.13e7 * lbft2)
    assert p.wing.chord_bending_stiffness == pytest.approx(8.48e7 * lbft2)
    assert p.wing.torsional_stiffness == pytest.approx(1.62e7 * lbft2)


def test_derived_chord_and_density_reproduce_solidity_and_lock_number():
    """sigma = N_b c / (pi R) and gamma = rho a c R^4 / I_beta hold exactly; the implied density is sea level
    (1.225 kg/m^3, ISA) within 2 %, and the chord is 1.5 x the XV-15's 14 in (reference/README)."""
    p = load_config().parameters
    c = p.blade_chord
    assert p.rotor.blade_count * c / (math.pi * p.rotor.radius) == pytest.approx(0.089)
    gamma = p.air_density * p.blade.lift_curve_slope * c * p.rotor.radius**4 / p.blade_flap_inertia
    assert gamma == pytest.approx(3.83)
    assert p.air_density == pytest.approx(1.225, rel=0.025)
    assert c / 0.0254 == pytest.approx(21.0, rel=0.002)


def _write(tmp_path, text):
    path = tmp_path / "user.toml"
    path.write_text(text)
    return path


def test_user_file_overrides_a_subset(tmp_path):
    path = _write(tmp_path, '[wing]\ntorsion_stiffness_factor = 0.8\nsemispan = "5 m"\n')
    p = load_config(path).parameters
    assert p.wing.torsion_stiffness_factor == 0.8 and p.wing.semispan == 5.0
    assert p.rotor.lock_number == 3.83  # untouched


def test_a_user_file_is_named_by_its_own_name_or_its_file_name(tmp_path):
    """A file that changes the baseline is shown under its ``name``, or without one under its file name, never under
    the baseline's (``xv15-two-blade``); the merged TOML keeps that name, so a reloaded result says the same."""
    unnamed = tmp_path / "soft-wing.toml"
    unnamed.write_text("[wing]\ntorsion_stiffness_factor = 0.8\n")
    loaded = load_config(unnamed)
    assert loaded.parameters.name == "soft-wing"
    assert load_config_text(loaded.merged_toml, "<merged>").parameters.name == "soft-wing"
    named = tmp_path / "other.toml"
    named.write_text('name = "my rotor"\n[wing]\ntorsion_stiffness_factor = 0.8\n')
    assert load_config(named).parameters.name == "my rotor"
    assert load_config().parameters.name == "xv15-two-blade"


def test_si_unit_system_allows_bare_numbers(tmp_path):
    path = _write(tmp_path, 'unit_system = "SI"\n[wing]\nsemispan = 5.0\n')
    loaded = load_config(path)
    assert loaded.parameters.wing.semispan == 5.0
    assert 'semispan = "5.0 m"' in loaded.merged_toml  # self-contained merged file keeps the meaning


def test_merged_toml_reloads_to_the_same_parameters(tmp_path):
    loaded = load_config(_write(tmp_path, "[rotor]\nteeter_frequency_factor = 1.5\n"))
    again = load_config(_write(tmp_path, loaded.merged_toml))
    assert again.parameters.rotor == loaded.parameters.rotor
    assert again.parameters.wing == loaded.parameters.wing


@pytest.mark.parametrize(
    "text, words",
    [
        ("[wing]\nsemispann = \"5 m\"\n", ["wing.semispann", "unknown"]),
        ("[wings]\n", ["wings", "unknown"]),
        ("[wing]\nsemispan = 5.0\n", ["wing.semispan", "unit"]),
        ("[wing]\nsemispan = \"-5 m\"\n", ["wing.semispan", "positive"]),
        ("[rotor]\nradius = \"0 m\"\n", ["rotor.radius", "positive"]),
        ("[rotor]\nlock_number = nan\n", ["rotor.lock_number", "finite"]),
        ("[rotor]\nblade_count = 2.5\n", ["rotor.blade_count", "integer"]),
        ("[rotor]\nhub = \"gimbal\"\n", ["rotor.hub", "teetering"]),
        ("[wing]\naerodynamics = 1\n", ["wing.aerodynamics", "true or false"]),
        ("[rotor]\ntip_speed = \"700 ft/s\"\n", ["rotor.tip_speed", "disagrees"]),
        ("[rotor]\nblade_count = 3\n", ["teetering hub", "blade_count"]),
        ("[wing\n", ["not valid TOML"]),
        # the mass-centre offset must fit the chordwise inertia about the elastic axis (I_c >= m e_g^2; the assumed
        # radius of gyration is 3.5 in)
        ("[blade]\nmass_centre_forward_of_elastic_axis = \"4 in\"\n",
         ["blade.mass_centre_forward_of_elastic_axis", "parallel-axis"]),
    ],
)
def test_bad_input_names_key_and_file(tmp_path, text, words):
    path = _write(tmp_path, text)
    with pytest.raises(ConfigError) as error:
        load_config(path)
    message = str(error.value)
    assert str(path) in message or "<embedded" in message
    for word in words:
        assert word in message


def test_cli_rejects_bad_config_with_exit_code_2_and_writes_nothing(tmp_path):
    path = _write(tmp_path, "[wing]\nsemispan = -3\n")
    out = tmp_path / "out"
    run = subprocess.run(
        [sys.executable, "-m", "viz.cli", "sweep", "--config", str(path), "--out", str(out), "--inflow", "0.5"],
        capture_output=True, text=True,
    )
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and "wing.semispan" in run.stderr
    assert not out.exists()


def test_elastic_blade_table_holds_the_xv15_data_and_the_documented_assumptions():
    """[elastic_blade] of the baseline: pitch bearing at 0.11 R and the 14 in chord of the deck's XV-15 blade
    (reference/README, TP-2004-212262), k_m = 0.25 x 14 in, I_t / I_c = 0 and EA = 2.0e8 N (the assumptions written
    next to them), converted exactly: the blade FE and the aerodynamic-centre offsets of the elastic model equal, bit
    for bit, those built from these numbers written out here."""
    p = load_config().parameters
    elastic = p.elastic_blade
    inch = 0.0254
    assert elastic.pitch_bearing_radius_fraction == 0.11
    assert elastic.mass_radius_of_gyration == 0.25 * 14.0 * inch
    assert elastic.thicknesswise_mass_moment_fraction == 0.0
    assert elastic.axial_stiffness == 2.0e8
    assert elastic.section_table_chord == 14.0 * inch
    table = p.blade.section_table
    section = xv15_section_properties(p)
    chordwise = table.mass_per_length * (0.25 * 14.0 * inch) ** 2
    written_out = dataclasses.replace(section, chordwise_mass_moment=chordwise,
                                      thicknesswise_mass_moment=0.0 * chordwise,
                                      axial_stiffness=np.full(table.radius_fraction.size, 2.0e8))
    for collective in (0.0, 0.6):
        beam = blade_beam(p, collective)
        reference = assemble_rotating_beam(written_out, ControlPitch(collective, 0.11 * p.rotor.radius),
                                           p.rotor.rotational_speed, xv15_blade_mesh(p, 10), RootBoundary.CLAMPED)
        for part in ("stiffness", "mass", "coriolis", "load"):
            assert np.array_equal(getattr(beam, part), getattr(reference, part))
    model = ElasticBladeModel(p, OperatingPoint(1.2, 0.6, 0.0))
    radius = model._shared.station_radius
    expected = (-table.interpolate("quarter_chord_aft_of_elastic_axis", radius / p.rotor.radius) * p.rotor.radius
                * p.blade_chord / (14.0 * inch))
    assert np.array_equal(model._shared.station_centre_forward, expected)


@pytest.mark.parametrize(
    "text, words",
    [
        ("[elastic_blade]\nmass_radius_of_gyraton = \"3 in\"\n", ["elastic_blade.mass_radius_of_gyraton", "unknown"]),
        ("[elastic_blade]\nmass_radius_of_gyration = 0.09\n", ["elastic_blade.mass_radius_of_gyration", "unit"]),
        ("[elastic_blade]\nmass_radius_of_gyration = \"-3 in\"\n", ["elastic_blade.mass_radius_of_gyration",
                                                                     "positive"]),
        ("[elastic_blade]\naxial_stiffness = \"2e8 N*m\"\n", ["elastic_blade.axial_stiffness", "is not a unit of"]),
        ("[elastic_blade]\nthicknesswise_mass_moment_fraction = 1.5\n",
         ["elastic_blade.thicknesswise_mass_moment_fraction", "[0, 1]"]),
        ("[elastic_blade]\nsection_table_chord = \"0 in\"\n", ["elastic_blade.section_table_chord", "positive"]),
        ("[elastic_blade]\npitch_bearing_radius_fraction = \"0.11\"\n",
         ["elastic_blade.pitch_bearing_radius_fraction", "pure number"]),
        # the pitch bearing must lie on the blade, inboard of the pitched aerodynamic stations
        ("[elastic_blade]\npitch_bearing_radius_fraction = 0.2\n",
         ["elastic_blade.pitch_bearing_radius_fraction", "root cut-out"]),
        ("[elastic_blade]\npitch_bearing_radius_fraction = 0.0\n",
         ["elastic_blade.pitch_bearing_radius_fraction", "outboard of the blade root"]),
        # a radius of gyration too small for the mass-centre offset (I_c >= m e_g^2) names both keys
        ("[elastic_blade]\nmass_radius_of_gyration = \"0.5 in\"\n[blade]\n"
         "mass_centre_forward_of_elastic_axis = \"1 in\"\n",
         ["blade.mass_centre_forward_of_elastic_axis", "elastic_blade.mass_radius_of_gyration", "parallel-axis"]),
    ],
)
def test_bad_elastic_blade_input_names_key_and_file(tmp_path, text, words):
    path = _write(tmp_path, text)
    with pytest.raises(ConfigError) as error:
        load_config(path)
    message = str(error.value)
    assert str(path) in message
    for word in words:
        assert word in message
