"""The blade FE at any collective from five assemblies (``CollectiveFamily``) equals the FE assembled at that
collective, every matrix and load, with and without mass- and tension-centre offsets and with the control-system
spring: the FE is a trigonometric polynomial of degree 2 in the collective. Three assemblies (degree 1) miss the
second harmonic of the principal-axis rotation, which the comparison shows."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from sim.config import load_config
from sim.parameters import TorsionRestraint
from sim.structure.blade_fe_sampling import CollectiveFamily, blade_beam, section_about_mass_centre
from sim.structure.rotating_beam import xv15_section_properties

FIELDS = ("elastic_stiffness", "tension_stiffness", "centrifugal_softening_stiffness", "propeller_moment_stiffness",
          "mass_centre_offset_stiffness", "tension_centre_offset_stiffness", "mass", "coriolis",
          "centrifugal_axial_load", "propeller_moment_load", "mass_centre_offset_load", "tension_centre_offset_load")
COLLECTIVES = (-0.2, 0.05, 0.31, 0.7)  # none of them a sample collective 2 pi j / 5


def _parameters(offsets: bool, control_spring: bool):
    parameters = load_config().parameters
    if offsets:  # the values of tests/sim/test_elastic_offsets.py [m]: mass centre 0.04 ahead, tension centre 0.03 aft
        blade = dataclasses.replace(parameters.blade, mass_centre_forward_of_elastic_axis=0.04,
                                    tension_centre_forward_of_elastic_axis=-0.03)
        parameters = dataclasses.replace(parameters, blade=blade)
    if control_spring:
        elastic = dataclasses.replace(parameters.elastic_blade, torsion_restraint=TorsionRestraint.CONTROL_SYSTEM_AT_PITCH_BEARING)
        parameters = dataclasses.replace(parameters, elastic_blade=elastic)
    return parameters


def _worst_difference(family, parameters, section=None):
    worst = 0.0
    for collective in COLLECTIVES:
        assembled, composed = blade_beam(parameters, collective, 10, section), family.at(collective)
        for name in FIELDS:
            direct = getattr(assembled, name)
            scale = max(float(np.max(np.abs(direct))), 1e-300)
            worst = max(worst, float(np.max(np.abs(getattr(composed, name) - direct))) / scale)
        assert np.array_equal(composed.free_dofs, assembled.free_dofs)
        assert np.array_equal(composed.element_has_torsion, assembled.element_has_torsion)
    return worst


@pytest.mark.parametrize("offsets, control_spring", [(False, False), (True, False), (True, True)])
def test_five_assemblies_give_the_fe_at_every_collective(offsets, control_spring):
    parameters = _parameters(offsets, control_spring)
    beam = blade_beam(parameters, 0.1, 10)
    assert bool(np.any(beam.mass_centre_offset_stiffness)) == bool(np.any(beam.tension_centre_offset_load)) == offsets
    assert bool(np.all(beam.element_has_torsion)) != control_spring
    assert _worst_difference(CollectiveFamily.build(parameters, 10), parameters) < 1e-13
    section = section_about_mass_centre(xv15_section_properties(parameters))
    assert _worst_difference(CollectiveFamily.build(parameters, 10, section), parameters, section) < 1e-13


def test_three_assemblies_miss_the_second_harmonic():
    parameters = _parameters(False, False)
    assert _worst_difference(CollectiveFamily.build(parameters, 10, sample_count=3), parameters) > 1e-2
