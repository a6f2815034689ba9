"""The default Rerun layout of a flutter-onset recording: the onset, the prediction and the measured damping on one
screen.

Left: the deformed geometry in 3-D (nacelle, spinner, wing surface, blades, the hub's whirl orbit) above tabs with
the event log (shown first: the predicted zero crossings, the amplitude limit), the run's config TOML and the scene
note (frame convention, display factors). Right, three rows:

1. the last ``FOLLOW_REVOLUTIONS`` revolutions before the time cursor of the wing tip translations, wing tip
   rotations and rotor teeter (the views follow the cursor, so a growth fills its view instead of the last pixels
   of a whole-run plot, and the y range fits what is shown);
2. the whole run of the damping Re(s)/Omega (the Floquet prediction along the run's inflow ratio as lines, the
   damping identified from the response as points, the predicted zero crossings as crosses on zero) beside the
   growth ln(amplitude / amplitude limit) of the dominant coordinates;
3. whole-run views of every signal group in tabs, beside the frequencies (Floquet and identified).

A view is made only for data the recording has: no empty and no all-zero panels (the writer leaves out signals
that are zero throughout, such as the excitation of an unforced run). Legends sit at the top left, away from the
newest data at the right; the damping view starts in the y range the recording proposes (centred on zero, where the
modes cross). The time panel is collapsed to its bar (more room for the views) on ``sim_time``; a ramp also has the
timeline ``inflow_ratio_x1e4``, which puts the inflow ratio on the x axis when selected.
"""

from __future__ import annotations

import rerun.blueprint as rrb

from viz import rerun_layout
from viz.recording_data import RecordingHeader

FOLLOW_REVOLUTIONS = 4.0
"""The follow-the-cursor views show this many revolutions before the cursor."""
FOLLOW_AHEAD_REVOLUTIONS = 0.05
"""... and this little after it, so the newest sample is not on the frame."""
FOLLOWED_GROUPS = (rerun_layout.WING_TIP_TRANSLATIONS, rerun_layout.WING_TIP_ROTATIONS, rerun_layout.ROTOR_FLAP)
FOLLOW_INFLOW_STEPS = 100
"""On the inflow-ratio timeline the follow views span 0.01 in lambda."""
LEGEND = rrb.PlotLegend(rrb.Corner2D.LeftTop, visible=True)
ANALYSIS_LEGENDS = {
    "damping": rrb.PlotLegend(rrb.Corner2D.LeftTop, visible=True),
    "frequency": rrb.PlotLegend(rrb.Corner2D.RightTop, visible=True),
    "growth": rrb.PlotLegend(rrb.Corner2D.LeftBottom, visible=True),
}
"""Legend corners of the analysis views, in the corner their initial y range leaves empty
(``viz.simulation_analysis.analysis_view_ranges``): the damping's upper left (before the crossings), above the highest
frequency, below the start of the growth."""



def _follow_ranges(header: RecordingHeader) -> list[rrb.VisibleTimeRange]:
    period = header.seconds_per_revolution
    ranges = [
        rrb.VisibleTimeRange(
            rerun_layout.SIM_TIME_TIMELINE,
            start=rrb.TimeRangeBoundary.cursor_relative(seconds=-FOLLOW_REVOLUTIONS * period),
            end=rrb.TimeRangeBoundary.cursor_relative(seconds=FOLLOW_AHEAD_REVOLUTIONS * period)),
        rrb.VisibleTimeRange(
            rerun_layout.REVOLUTION_TIMELINE,
            start=rrb.TimeRangeBoundary.cursor_relative(seq=-int(FOLLOW_REVOLUTIONS)),
            end=rrb.TimeRangeBoundary.cursor_relative(seq=1)),
    ]
    if header.parameter_timeline is not None:
        ranges.append(rrb.VisibleTimeRange(
            header.parameter_timeline.name,
            start=rrb.TimeRangeBoundary.cursor_relative(seq=-FOLLOW_INFLOW_STEPS),
            end=rrb.TimeRangeBoundary.cursor_relative(seq=1)))
    return ranges


def _units(header: RecordingHeader, members: tuple[int, ...]) -> str:
    return ", ".join(sorted({header.signals[index].unit for index in members}))


def default_blueprint(header: RecordingHeader) -> rrb.Blueprint:
    """The layout described in the module docstring, for the signals and derived series of ``header``."""
    groups = rerun_layout.grouped_signals(header.signals)
    followed = [(group, members) for group, members in groups if group in FOLLOWED_GROUPS] or list(groups[:3])
    follow_views = [
        rrb.TimeSeriesView(
            origin=group.entity,
            name=f"{group.short_title} [{_units(header, members)}], last {FOLLOW_REVOLUTIONS:g} rev",
            plot_legend=LEGEND,
            time_ranges=_follow_ranges(header),
        )
        for group, members in followed
    ]
    whole_run_views = [
        rrb.TimeSeriesView(origin=group.entity, name=f"{group.title} [{_units(header, members)}]", plot_legend=LEGEND)
        for group, members in groups
    ]
    analysis_units = {}
    for spec in header.analysis:
        analysis_units.setdefault(spec.view, set()).add(spec.unit)
    ranges = {view_range.view: view_range for view_range in header.analysis_ranges}
    analysis_views = {
        view.key: rrb.TimeSeriesView(
            origin=view.entity, name=f"{view.title} [{', '.join(sorted(analysis_units[view.key]))}]",
            plot_legend=ANALYSIS_LEGENDS[view.key],
            axis_y=rrb.ScalarAxis(range=(ranges[view.key].low, ranges[view.key].high)) if view.key in ranges else None)
        for view in rerun_layout.ANALYSIS_VIEWS if view.key in analysis_units
    }
    rows = [rrb.Horizontal(*follow_views)]
    middle = [analysis_views[key] for key in ("damping", "growth") if key in analysis_views]
    if middle:
        rows.append(rrb.Horizontal(*middle))
    bottom = [rrb.Tabs(*whole_run_views)]
    if "frequency" in analysis_views:
        bottom.append(analysis_views["frequency"])
    rows.append(rrb.Horizontal(*bottom))
    geometry = rrb.Spatial3DView(
        origin=rerun_layout.SCENE_ROOT,
        name=(f"Whirl: wing and pylon deflections x{header.deflection_scale:g}, "
              f"blades x{header.blade_deflection_scale:g}"),
    )
    notes = rrb.Tabs(
        rrb.TextLogView(origin=rerun_layout.EVENTS_ROOT, name="Events"),
        rrb.TextDocumentView(origin=rerun_layout.CONFIG_ENTITY, name="Config TOML"),
        rrb.TextDocumentView(origin=rerun_layout.SCENE_NOTE_ENTITY, name="Scene note"),
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(geometry, notes, row_shares=[3.0, 1.0]),
            rrb.Vertical(*rows),
            column_shares=[2.0, 3.0],
        ),
        rrb.TimePanel(state="collapsed", timeline=rerun_layout.SIM_TIME_TIMELINE, play_state="paused"),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        collapse_panels=False,
    )
