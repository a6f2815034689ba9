"""What the paper states about its results (Singh & Chopra, IV-V), each evaluated from computed results.

Every statement has the paper's value or claim, the value of each analysis computed here (from the two sweeps,
studies ... of ``sim.workflows.reproduction``, never typed in) and a verdict:

- ``WITHIN_5_PERCENT``: a number of the paper reproduced within 5 % (every number of the statement);
- ``SAME_TREND``: the claimed behaviour (a trend, an order, a mode stable or unstable) holds, but the paper's number,
  if it gives one, is not within 5 %;
- ``NOT_REPRODUCED``: the claimed behaviour does not hold here;
- ``NOT_COMPUTED``: the results needed are not in the reproduction (a plan without the study).

A statement that depends on the inflow range of the study (the paper's plotted range is not known) says so in its
``note`` with the value found.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from sim.errors import WhirlflutterError
from sim.workflows.input_sensitivity import JudgedQuantity, Measure
from sim.workflows.parametric import ParametricStudy
from sim.workflows.reproduction import ConfigurationResults
from sim.workflows.sweep import SweepResult, critical_by_character


class Verdict(enum.Enum):
    WITHIN_5_PERCENT = "within 5 %"
    SAME_TREND = "same trend"
    NOT_REPRODUCED = "not reproduced"
    NOT_COMPUTED = "not computed"


@dataclass(frozen=True)
class StatementResult:
    """One statement evaluated on one configuration."""

    identifier: str
    statement: str
    paper: str
    rigid: str
    elastic: str
    verdict: Verdict
    note: str = ""
    quantities: tuple[JudgedQuantity, ...] = ()


@dataclass(frozen=True)
class PaperStatement:
    identifier: str
    statement: str
    paper: str
    evaluate: Callable[[ConfigurationResults], tuple[str, str, Verdict, str]]
    quantities: tuple[JudgedQuantity, ...] = ()
    """The baseline quantities of the modes the statement is about: where it is not reproduced, their measured
    sensitivity to the assumed inputs (``sim.workflows.input_sensitivity``) is part of the reason."""

    def on(self, results: ConfigurationResults) -> StatementResult:
        try:
            rigid, elastic, verdict, note = self.evaluate(results)
        except _Missing as missing:
            return StatementResult(self.identifier, self.statement, self.paper, "-", "-", Verdict.NOT_COMPUTED,
                                   str(missing), self.quantities)
        return StatementResult(self.identifier, self.statement, self.paper, rigid, elastic, verdict, note,
                               self.quantities)


class _Missing(Exception):
    pass


def within(value: float | None, reference: float, fraction: float = 0.05) -> bool:
    return value is not None and math.isfinite(value) and abs(value - reference) <= fraction * abs(reference)


def _number(value: float | None) -> str:
    return "stable" if value is None or not math.isfinite(value) else f"{value:.3f}"


def _critical(sweep: SweepResult, label: str) -> float | None:
    try:
        entry = sweep.critical_entry(label)
    except KeyError:
        return None
    return entry.inflow_ratio


def _study(results: ConfigurationResults, parameter: str) -> ParametricStudy:
    try:
        return results.study(parameter)
    except WhirlflutterError:
        raise _Missing(f"no study of {parameter} in this reproduction") from None


def _sweeps(study: ParametricStudy, model: str) -> tuple[SweepResult, ...]:
    """The sweep of every study value; a value whose sweep failed makes the statement not computed (a failed value
    read as a stable one would decide the verdict by a failure)."""
    model_study = study.model(model)
    if model_study.failed:
        raise _Missing(f"the {model}-blade sweep failed at {study.parameter} = "
                       + "; ".join(f"{f.value:g} ({f.reason})" for f in model_study.failed))
    return model_study.sweeps


def _study_values(study: ParametricStudy, model: str, label: str) -> np.ndarray:
    """Critical inflow ratio of ``label`` per study value: NaN where stable over the study's range (or where the
    model has no such mode), -inf where unstable from its start."""
    _sweeps(study, model)
    try:
        curve = study.model(model).curve(label)
    except WhirlflutterError:
        return np.full(len(study.values), np.nan)
    values = np.array(curve.critical_inflow_ratio, dtype=float)
    values[np.asarray(curve.unstable_from_start)] = -np.inf  # unstable below the range
    return values


def _series(values: np.ndarray) -> str:
    return ", ".join("<start" if v == -np.inf else "stable" if not math.isfinite(v) else f"{v:.3f}" for v in values)


def _window(sweep: SweepResult, low: float, high: float) -> np.ndarray:
    """The mask of the sweep's inflow ratios in [low, high]; a sweep without one leaves the statement not computed."""
    mask = (sweep.inflow_ratio >= low - 1e-9) & (sweep.inflow_ratio <= high + 1e-9)
    if not mask.any():
        raise _Missing(f"the {sweep.model}-blade sweep has no inflow ratio in {low:g}-{high:g}")
    return mask


def _at(study: ParametricStudy, value: float) -> int:
    index = int(np.argmin(np.abs(np.asarray(study.values) - value)))
    if abs(study.values[index] - value) > 1e-9:
        raise _Missing(f"the study of {study.parameter} has no value {value:g}")
    return index


# --- the statements ------------------------------------------------------------------------------------------------

def _baseline_boundary(label: str, paper_rigid: float, paper_elastic: float):
    def evaluate(results):
        rigid = _critical(results.baseline_sweep("rigid"), label)
        elastic = _critical(results.baseline_sweep("elastic"), label)
        both = within(rigid, paper_rigid) and within(elastic, paper_elastic)
        ordered = rigid is not None and elastic is not None and ((elastic > rigid) == (paper_elastic > paper_rigid))
        verdict = Verdict.WITHIN_5_PERCENT if both else (Verdict.SAME_TREND if ordered else Verdict.NOT_REPRODUCED)
        note = "" if both else ("the order of the two analyses holds" if ordered else
                                "neither the values nor the order of the two analyses")
        return _number(rigid), _number(elastic), verdict, note
    return evaluate


def _beam_stable_elastic_damping_falls(results):
    rigid = results.baseline_sweep("rigid")
    elastic = results.baseline_sweep("elastic")
    stable = _critical(rigid, "b") is None and _critical(elastic, "b") is None
    decay = {}
    for name, sweep in (("rigid", rigid), ("elastic", elastic)):
        curve = sweep.curve("b")
        ratio = sweep.inflow_ratio
        high = _window(sweep, 1.0, math.inf)
        rate = -curve.real_part_per_rev[high]
        decay[name] = (float(rate[-1]), float(np.max(rate)), float(ratio[high][int(np.argmax(rate))]))
    elastic_falls = decay["elastic"][0] < decay["elastic"][1] - 1e-4
    rigid_rises = decay["rigid"][0] >= decay["rigid"][1] - 1e-4
    text = {name: f"-Re(s)/Omega {value[1]:.4f} at {value[2]:.2f}, {value[0]:.4f} at the end" for name, value in
            decay.items()}
    verdict = Verdict.SAME_TREND if stable and elastic_falls and rigid_rises else Verdict.NOT_REPRODUCED
    note = "" if verdict is Verdict.SAME_TREND else (
        ("b unstable" if not stable else "") + ("; elastic beam decay rate does not fall" if not elastic_falls else "")
        + ("; rigid beam decay rate does not keep rising" if not rigid_rises else ""))
    return text["rigid"], text["elastic"], verdict, note.strip("; ")


def _chord_peak_larger_elastic(results):
    peaks = {}
    for name in ("rigid", "elastic"):
        sweep = results.baseline_sweep(name)
        window = _window(sweep, 0.1, 0.4)
        rate = -sweep.curve("c").real_part_per_rev[window]
        k = int(np.argmax(rate))
        peaks[name] = (float(rate[k]), float(sweep.inflow_ratio[window][k]))
    holds = peaks["elastic"][0] > peaks["rigid"][0]
    return (f"{peaks['rigid'][0]:.4f} at {peaks['rigid'][1]:.2f}", f"{peaks['elastic'][0]:.4f} at "
            f"{peaks['elastic'][1]:.2f}", Verdict.SAME_TREND if holds else Verdict.NOT_REPRODUCED,
            "peak decay rate -Re(s)/Omega of c over inflow ratios 0.1-0.4")


def _zeta1_better_damped_elastic(results):
    means = {}
    stable = True
    for name in ("rigid", "elastic"):
        sweep = results.baseline_sweep(name)
        window = _window(sweep, 0.3, 1.5)
        means[name] = float(np.mean(-sweep.curve("zeta1").real_part_per_rev[window]))
        stable = stable and _critical(sweep, "zeta1") is None
    holds = stable and means["elastic"] > means["rigid"]
    return (f"mean decay {means['rigid']:.4f}", f"mean decay {means['elastic']:.4f}",
            Verdict.SAME_TREND if holds else Verdict.NOT_REPRODUCED, "-Re(s)/Omega of zeta1 over 0.3-1.5")


def _eib_rigid_mild_elastic_jump(results):
    study = _study(results, "wing.beam_stiffness_factor")
    rigid_c = _study_values(study, "rigid", "c")
    elastic_c = _study_values(study, "elastic", "c")
    finite = rigid_c[np.isfinite(rigid_c)]
    mild = finite.size > 1 and (finite.max() - finite.min()) < 0.1 * np.mean(finite)
    index = _at(study, 1.2)
    below = [i for i, v in enumerate(study.values) if v < 1.2 - 1e-9]
    jump = bool(below) and all(elastic_c[i] > elastic_c[index] + 0.1 or not math.isfinite(elastic_c[i])
                               for i in below)
    at_1_2 = within(elastic_c[index], 1.15)
    verdict = (Verdict.WITHIN_5_PERCENT if mild and jump and at_1_2 else
               Verdict.SAME_TREND if mild and jump else Verdict.NOT_REPRODUCED)
    return (f"c: {_series(rigid_c)}", f"c: {_series(elastic_c)}", verdict,
            f"values {', '.join(f'{v:g}' for v in study.values)}; paper: elastic c 1.15 at EI_b 1.2, a sudden rise "
            "below it; rigid: a mild effect")


def _eic_chord_more_stable_when_softer(results):
    study = _study(results, "wing.chord_stiffness_factor")
    texts, holds = [], []
    for name in ("rigid", "elastic"):
        c = _study_values(study, name, "c")
        c = np.where(np.isfinite(c), c, np.inf)  # stable: the most stable
        texts.append(f"c: {_series(_study_values(study, name, 'c'))}")
        holds.append(bool(np.all(np.diff(c) <= 1e-9)))
    verdict = Verdict.SAME_TREND if all(holds) else Verdict.NOT_REPRODUCED
    return texts[0], texts[1], verdict, f"values {', '.join(f'{v:g}' for v in study.values)} (rising EI_c)"


def _gj_torsion_falls(results):
    study = _study(results, "wing.torsion_stiffness_factor")
    texts, holds = [], []
    for name in ("rigid", "elastic"):
        t = _study_values(study, name, "t")
        texts.append(f"t: {_series(t)}")
        finite = np.isfinite(t) & (t > -np.inf)
        holds.append(finite.sum() >= 2 and bool(np.all(np.diff(t[finite]) > 0)))
    return texts[0], texts[1], Verdict.SAME_TREND if all(holds) else Verdict.NOT_REPRODUCED, (
        f"values {', '.join(f'{v:g}' for v in study.values)}: the torsion boundary rises with GJ")


def _gj_beam_unstable_elastic_only(results):
    study = _study(results, "wing.torsion_stiffness_factor")
    rigid_b = _study_values(study, "rigid", "b")
    elastic_b = _study_values(study, "elastic", "b")
    low = np.asarray(study.values) < 1.0 - 1e-9
    holds = bool(np.all(~np.isfinite(rigid_b)) and np.any(np.isfinite(elastic_b[low]) | (elastic_b[low] == -np.inf)))
    return f"b: {_series(rigid_b)}", f"b: {_series(elastic_b)}", (
        Verdict.SAME_TREND if holds else Verdict.NOT_REPRODUCED), (
        f"values {', '.join(f'{v:g}' for v in study.values)}; over the study's inflow range "
        f"{study.inflow_ratio[0]:g}-{study.inflow_ratio[-1]:g}")


def _gj_chord_stable_below_0_7(results):
    study = _study(results, "wing.torsion_stiffness_factor")
    elastic_c = _study_values(study, "elastic", "c")
    low = np.asarray(study.values) < 0.7 - 1e-9
    at_and_above = ~low
    holds = bool(np.all(~np.isfinite(elastic_c[low])) and np.any(np.isfinite(elastic_c[at_and_above])))
    found = ", ".join(f"{v:g}: {_number(c) if c != -np.inf else '<start'}" for v, c in zip(study.values, elastic_c))
    return "-", f"c: {found}", Verdict.SAME_TREND if holds else Verdict.NOT_REPRODUCED, (
        f"depends on the inflow range (here up to {study.inflow_ratio[-1]:g}; the paper's plotted range is unknown)")


def _nub_chord_falls_then_rises(results):
    study = _study(results, "rotor.teeter_frequency_factor")
    texts, holds = [], []
    for name in ("rigid", "elastic"):
        sweeps = _sweeps(study, name)
        chord = np.array([_chord_boundary(s) for s in sweeps])
        texts.append(f"c (chord character): {_series(chord)}")
        finite = np.isfinite(chord)
        first_min = int(np.nanargmin(np.where(finite, chord, np.nan))) if finite.any() else -1
        holds.append(finite.any() and 0 < first_min and chord[first_min] < chord[0] and
                     (not finite[-1] or chord[-1] > chord[first_min]))
    return texts[0], texts[1], Verdict.SAME_TREND if all(holds) else Verdict.NOT_REPRODUCED, (
        f"values {', '.join(f'{v:g}' for v in study.values)}; the chord instability is the unstable mode of chord "
        "character at its boundary, whatever its name from low inflow")


def _chord_boundary(sweep: SweepResult) -> float:
    entry = critical_by_character(sweep, "c")
    if entry is None:
        return math.inf
    return -math.inf if entry.unstable_from_start else entry.inflow_ratio


def _nub_torsion_stable_beyond(results):
    study = _study(results, "rotor.teeter_frequency_factor")
    texts, found = [], {}
    for name, paper in (("rigid", 1.6), ("elastic", 1.9)):
        t = _study_values(study, name, "t")
        texts.append(f"t: {_series(t)}")
        stable_from = None
        for value, critical in zip(study.values, t):
            if not math.isfinite(critical) and critical != -np.inf:
                stable_from = value if stable_from is None else stable_from
            else:
                stable_from = None
        found[name] = stable_from
    values = list(study.values)
    rigid_ok = found["rigid"] is not None and abs(found["rigid"] - 1.6) <= 0.2 + 1e-9
    elastic_ok = found["elastic"] is not None and abs(found["elastic"] - 1.9) <= 0.2 + 1e-9
    order = found["rigid"] is not None and (found["elastic"] is None or found["elastic"] > found["rigid"])
    verdict = (Verdict.WITHIN_5_PERCENT if rigid_ok and elastic_ok else Verdict.SAME_TREND if order
               else Verdict.NOT_REPRODUCED)
    def stable_from(value):
        return "unstable at the last value" if value is None else f"stable from {value:g}"

    return (texts[0] + f" ({stable_from(found['rigid'])})", texts[1] + f" ({stable_from(found['elastic'])})", verdict,
            f"values {', '.join(f'{v:g}' for v in values)}: 'within' means within one study step of the paper's")


def _nub_zeta1_critical_rigid(results):
    study = _study(results, "rotor.teeter_frequency_factor")
    sweeps = _sweeps(study, "rigid")
    lines, holds = [], False
    for value, sweep in zip(study.values, sweeps):
        if value < 2.0 - 1e-9:
            continue
        unstable = [c for c in sweep.critical if c.unstable]
        first = min(unstable, key=lambda c: -math.inf if c.unstable_from_start else c.inflow_ratio, default=None)
        if first is not None:
            lines.append(f"{value:g}: {first.label} ({first.dominant_group}) {_number(first.inflow_ratio)}")
            holds = holds or first.dominant_group == "zeta1" or first.label == "zeta1"
    return "; ".join(lines) or "no instability", "-", Verdict.SAME_TREND if holds else Verdict.NOT_REPRODUCED, (
        "the first instability at nu_beta factors 2.0 and above: its name and (character)")


def _nuz_analyses_differ(results):
    study = _study(results, "rotor.lag_frequency_factor")
    rigid_c = _study_values(study, "rigid", "c")
    elastic_c = _study_values(study, "elastic", "c")
    both = np.isfinite(rigid_c) & np.isfinite(elastic_c)
    largest = float(np.max(np.abs(rigid_c[both] - elastic_c[both]))) if both.any() else math.nan
    differ = (both.any() and largest > 0.1) or bool(np.any(np.isfinite(rigid_c) != np.isfinite(elastic_c)))
    return f"c: {_series(rigid_c)}", f"c: {_series(elastic_c)}", (
        Verdict.SAME_TREND if differ else Verdict.NOT_REPRODUCED), (
        f"largest difference of the chord boundary {largest:.3f}" if both.any() else "")


def _precone_lowers_torsion(results):
    study = _study(results, "rotor.precone_deg")
    t = _study_values(study, "elastic", "t")
    zero = _at(study, 0.0)
    full = _at(study, 2.5)
    lowered = math.isfinite(t[zero]) and math.isfinite(t[full]) and t[full] < t[zero]
    slight = lowered and (t[zero] - t[full]) < 0.1 * t[zero]
    verdict = Verdict.SAME_TREND if slight else Verdict.NOT_REPRODUCED
    note = "" if slight else ("lowered, but by more than 10 %" if lowered else "not lowered")
    return f"t: {_series(_study_values(study, 'rigid', 't'))}", f"t: {_series(t)}", verdict, (
        f"values {', '.join(f'{v:g}' for v in study.values)} deg; " + note).strip("; ")


def _flap_factor_beta1_frequency(results):
    frequencies = {}
    for name in ("rigid", "elastic"):
        sweep = results.flap_factor_sweep(name)
        index = int(np.argmin(np.abs(sweep.inflow_ratio - 0.1)))
        frequencies[name] = float(sweep.curve("beta1").frequency_per_rev[index])
    holds = frequencies["elastic"] < frequencies["rigid"]
    return (f"beta1 {frequencies['rigid']:.3f}/rev", f"beta1 {frequencies['elastic']:.3f}/rev",
            Verdict.SAME_TREND if holds else Verdict.NOT_REPRODUCED, "at inflow ratio 0.1, nu_beta factor 1.5")


def both(label: str, kind: Measure, paper_rigid: float | None = None,
         paper_elastic: float | None = None) -> tuple[JudgedQuantity, ...]:
    """The quantity ``kind`` of mode ``label`` in both analyses, with the paper's numbers where it gives them."""
    return (JudgedQuantity("rigid", label, kind, paper_rigid), JudgedQuantity("elastic", label, kind, paper_elastic))


STATEMENTS = (
    PaperStatement("torsion-divergence", "Wing torsion 1/rev divergence (IV, Figs. 4-5)", "elastic 1.22, rigid 1.26",
                   _baseline_boundary("t", 1.26, 1.22),
                   both("t", Measure.BOUNDARY, 1.26, 1.22)),
    PaperStatement("chord-flutter", "Wing chord instability (IV, Fig. 6)", "elastic 1.38, rigid 1.18",
                   _baseline_boundary("c", 1.18, 1.38),
                   both("c", Measure.BOUNDARY, 1.18, 1.38)),
    PaperStatement("beam-stable", "The wing beam mode is stable; with elastic blades its damping falls at high inflow, "
                   "with rigid blades it keeps rising (IV, Figs. 4b, 5b)", "stable; falls above ~1.4 / rises",
                   _beam_stable_elastic_damping_falls,
                   both("b", Measure.BOUNDARY) + both("b", Measure.DECAY_FALL_ABOVE_1)),
    PaperStatement("chord-peak", "The chord damping peak near lambda 0.2 (interaction with zeta1) is larger in the "
                   "elastic analysis (Fig. 6)", "elastic peak > rigid peak", _chord_peak_larger_elastic,
                   both("c", Measure.PEAK_DECAY_LOW_INFLOW)),
    PaperStatement("zeta1-damping", "zeta1 is stable in both and better damped in the elastic analysis (IV)",
                   "elastic > rigid", _zeta1_better_damped_elastic,
                   both("zeta1", Measure.MEAN_DECAY)),
    PaperStatement("eib-chord", "EI_b: a mild effect on the chord mode (rigid); the elastic chord boundary falls "
                   "suddenly to 1.15 at EI_b 1.2 and rises below it (V.A, Fig. 7)", "rigid mild; elastic 1.15 at 1.2",
                   _eib_rigid_mild_elastic_jump,
                   both("c", Measure.BOUNDARY)),
    PaperStatement("eic-chord", "A softer wing in chord makes the chord mode more stable (V.A, Fig. 8)",
                   "both analyses", _eic_chord_more_stable_when_softer,
                   both("c", Measure.BOUNDARY)),
    PaperStatement("gj-torsion", "A softer wing in torsion lowers the torsion divergence significantly (V.A, Fig. 9)",
                   "both analyses", _gj_torsion_falls,
                   both("t", Measure.BOUNDARY)),
    PaperStatement("gj-beam", "At low GJ the beam mode becomes unstable in the elastic analysis only (Fig. 9)",
                   "elastic only", _gj_beam_unstable_elastic_only,
                   both("b", Measure.BOUNDARY)),
    PaperStatement("gj-chord", "Elastic: the chord mode does not become unstable below GJ factor 0.7 (Fig. 9)",
                   "stable below 0.7", _gj_chord_stable_below_0_7,
                   (JudgedQuantity("elastic", "c", Measure.BOUNDARY),)),
    PaperStatement("nub-chord", "Chord stability first falls then rises with the flap frequency factor (V.B, Fig. 10)",
                   "both analyses", _nub_chord_falls_then_rises,
                   both("c", Measure.BOUNDARY)),
    PaperStatement("nub-torsion", "The torsion mode is stable beyond nu_beta factor 1.6 (rigid) and 1.9 (elastic) "
                   "(Fig. 10)", "rigid 1.6, elastic 1.9", _nub_torsion_stable_beyond,
                   both("t", Measure.BOUNDARY)),
    PaperStatement("nub-zeta1", "Rigid: beyond nu_beta factor 2.0 the zeta1 mode is unstable instead of the chord "
                   "mode (Fig. 10)", "zeta1 critical", _nub_zeta1_critical_rigid,
                   (JudgedQuantity("rigid", "zeta1", Measure.BOUNDARY),)),
    PaperStatement("nuz-differences", "The lag frequency factor gives significantly different boundaries in the two "
                   "analyses (V.B, Fig. 13)", "significant differences", _nuz_analyses_differ,
                   both("c", Measure.BOUNDARY)),
    PaperStatement("precone-torsion", "Precone lowers the torsion boundary slightly (elastic, V.C, Fig. 14)",
                   "slightly lower", _precone_lowers_torsion,
                   (JudgedQuantity("elastic", "t", Measure.BOUNDARY),)),
    PaperStatement("flap-factor-beta1", "At nu_beta factor 1.5 the beta1 frequency at lambda 0.1 is lower with "
                   "elastic blades (Figs. 11-12)", "elastic < rigid", _flap_factor_beta1_frequency),
)


def evaluate_statements(results: ConfigurationResults) -> tuple[StatementResult, ...]:
    return tuple(statement.on(results) for statement in STATEMENTS)
