"""The report's plots (matplotlib, no pyplot state): head acceleration, trajectories, joint angles, contact force.

Each ``*_figure`` function takes :class:`~hbexu.report.data.ReportData` and returns a
:class:`~hbexu.report.blocks.Figure` (PNG); its ``draw_*`` function draws into a matplotlib figure, so that
tests can check what a reader sees (which curve lies on top, that legends sit outside the data). Plots show
channels; every number written on a plot (peaks, reference values, the HIC window) is read from
``results.json``, times to 0.1 ms (the channels' sample interval) from time zero, first vehicle contact
(:data:`TIME_LABEL`; the experiment's and the paper's peak times are drawn converted to it). The experiment's and the paper's peaks
are drawn only when the run is the validation case (:mod:`hbexu.scenarios.validation_case`).
"""

from __future__ import annotations

import io
from contextlib import contextmanager
from typing import Any, Callable, Iterator, Sequence

import numpy as np

from hbexu.report.blocks import Figure
from hbexu.report.data import ReportData

DPI = 200
WIDTH_IN = 7.2
MODEL_COLOUR = "#1f4e8c"
RAW_COLOUR = "#0b1a2e"
#: the CFC 1000 curve: wide and light, so that the raw curve drawn on it stays visible
FILTERED_COLOUR = "#86aee0"
EXPERIMENT_COLOUR = "#c0392b"
PAPER_COLOUR = "#e08e0b"
SEGMENT_COLOURS = {"head": "#1f4e8c", "thorax": "#2e8b57", "pelvis": "#8e44ad"}
AXIS_COLOURS = {"x": "#1f77b4", "y": "#2ca02c", "z": "#d62728"}
VAN_COLOUR = "#7f8c8d"
ZOOM_HALF_WIDTH_S = 0.006
HIC_COLOUR = "#f0c419"
ZOOM_COLOUR = "#888888"
#: the raw signal is drawn above the filtered one, thin and dark, so that both stay visible
RAW_ZORDER, FILTERED_ZORDER = 4, 3
BODY_COLOUR = "#7fb89a"
#: a joint limit further than this from the plotted angles is named in the legend instead of drawn, deg
LIMIT_SHOWN_WITHIN_DEG = 40.0
STYLE = {
    "font.size": 8.5, "axes.titlesize": 9, "axes.labelsize": 8.5, "legend.fontsize": 7.5,
    "xtick.labelsize": 7.5, "ytick.labelsize": 7.5, "axes.grid": True, "grid.color": "#dddddd",
    "grid.linewidth": 0.6, "axes.spines.top": False, "axes.spines.right": False, "axes.edgecolor": "#555555",
    "legend.frameon": False, "lines.linewidth": 1.2, "savefig.facecolor": "white",
}


@contextmanager
def styled_figure(height_in: float, width_in: float = WIDTH_IN) -> Iterator[Any]:
    """A matplotlib figure with the report style (no global state is changed)."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure as MplFigure

    with matplotlib.rc_context(STYLE):
        figure = MplFigure(figsize=(width_in, height_in), layout="constrained")
        FigureCanvasAgg(figure)
        yield figure


def png_bytes(figure: Any) -> bytes:
    """The figure as PNG at the report resolution."""
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=DPI, facecolor="white")
    return buffer.getvalue()


def plotted(draw: Callable[[ReportData, Any], None], data: ReportData, height_in: float) -> bytes:
    """PNG of ``draw(data, figure)`` in a report-style figure ``height_in`` inches high."""
    return plotted_figure(lambda figure: draw(data, figure), height_in)


def plotted_figure(draw: Callable[[Any], None], height_in: float) -> bytes:
    """PNG of ``draw(figure)`` in a report-style figure ``height_in`` inches high."""
    with styled_figure(height_in) as figure:
        draw(figure)
        return png_bytes(figure)


#: the time axis of every plot
TIME_LABEL = "time from first vehicle contact, T0 [ms]"


def _ms(time_s: np.ndarray | float) -> Any:
    return np.asarray(time_s) * 1000.0


def _whole_run(ax: Any, time_s: np.ndarray) -> None:
    """The x axis of a whole-run panel: from the start of the simulation (before T0) to its end."""
    ax.set_xlim(_ms(time_s[0]), _ms(time_s[-1]))


def _below(figure: Any, handles: list, labels: list, columns: int) -> None:
    """One legend for the whole figure, below every panel (outside the data)."""
    figure.legend(handles, labels, loc="outside lower center", ncols=columns, fontsize=6.8)


def _above(ax: Any, title: str, columns: int = 3) -> None:
    """The panel's legend above its axes (outside the data), titled with the panel's name."""
    ax.legend(loc="lower left", bbox_to_anchor=(0.0, 1.0), ncols=columns, fontsize=6.2, title=title,
              title_fontsize=7.6, alignment="left", borderaxespad=0.2, handlelength=1.6, columnspacing=1.0)


def draw_head_acceleration(data: ReportData, figure: Any) -> None:
    """Whole run and a zoom around the peak: raw (thin, on top) and CFC 1000, the HIC15 window shaded in the
    zoom (the zoomed interval is boxed in the whole-run panel), and the references where they apply."""
    raw = data.channels["head_acceleration_resultant_g"]
    filtered = data.channels["head_acceleration_cfc1000_resultant_g"]
    peak_t, peak_g = data.get("head_acceleration_peak_cfc1000_time_s"), data.get("head_acceleration_peak_cfc1000_g")
    t1, t2, hic = data.get("hic15_t1_s"), data.get("hic15_t2_s"), data.get("hic15")
    references = []
    if data.references_apply:
        references = [(f"experiment (printed at {_ms(data.get('reference_experiment_peak_time_s')):.1f} ms)",
                       data.get("reference_experiment_peak_time_from_t0_s"),
                       data.get("reference_experiment_peak_g"), "*", EXPERIMENT_COLOUR, 10),
                      (f"paper's model (printed at {_ms(data.get('reference_seed_simulation_peak_time_s')):.1f} ms)",
                       data.get("reference_seed_simulation_peak_time_from_t0_s"),
                       data.get("reference_seed_simulation_peak_g"), "D", PAPER_COLOUR, 5.5)]
    overview, zoom = figure.subplots(1, 2, width_ratios=[1.2, 1.0])
    window = (min(peak_t, t1) - ZOOM_HALF_WIDTH_S, max(peak_t, t2) + ZOOM_HALF_WIDTH_S)
    top = 1.1 * max([peak_g, float(np.max(raw.values))] + [r[2] for r in references])
    for ax in (overview, zoom):
        ax.plot(_ms(filtered.time_s), filtered.values, color=FILTERED_COLOUR, lw=2.6, zorder=FILTERED_ZORDER,
                label="CFC 1000 (the validation signal)")
        ax.plot(_ms(raw.time_s), raw.values, color=RAW_COLOUR, lw=0.6, zorder=RAW_ZORDER, label="raw (unfiltered)")
        ax.plot(_ms(peak_t), peak_g, "o", color=MODEL_COLOUR, ms=6, mfc="white", mew=1.5, zorder=6,
                label=f"hbexu peak (CFC 1000) {peak_g:.1f} g at {_ms(peak_t):.1f} ms")
        for label, when, value, marker, colour, size in references:
            inside = ax is overview or window[0] <= when <= window[1]
            ax.plot(_ms(when), value, marker, color=colour, ms=size, zorder=7,
                    label=f"{label} {value:.1f} g at {_ms(when):.1f} ms" + ("" if inside else
                                                                              " (outside the zoom)"))
        ax.set_xlabel(TIME_LABEL)
        ax.set_ylim(-0.02 * top, top)
    zoom.axvspan(_ms(t1), _ms(t2), color=HIC_COLOUR, alpha=0.35, lw=0, zorder=1,
                 label=f"HIC15 window {_ms(t1):.1f}-{_ms(t2):.1f} ms (HIC15 = {hic:.0f})")
    for edge in (t1, t2):
        zoom.axvline(_ms(edge), color=HIC_COLOUR, lw=1.0, zorder=2)
    overview.add_patch(_zoom_box(window, top))
    _whole_run(overview, raw.time_s)
    zoom.set_xlim(_ms(window[0]), _ms(window[1]))
    overview.set_title("whole run", loc="left")
    zoom.set_title("around the peak", loc="left")
    overview.set_ylabel("resultant head CG acceleration [g]")
    handles, labels = zoom.get_legend_handles_labels()
    _below(figure, handles, labels, 2)


def _zoom_box(window: tuple[float, float], top: float) -> Any:
    from matplotlib.patches import Rectangle

    return Rectangle((_ms(window[0]), 0.0), _ms(window[1] - window[0]), 0.98 * top, fill=False, ec=ZOOM_COLOUR,
                     lw=0.9, ls="--", zorder=5)


def head_acceleration_figure(data: ReportData) -> Figure:
    """Resultant head CG acceleration, raw and CFC 1000, over the run and around the peak."""
    caption = ("Resultant head CG acceleration: CFC 1000 (SAE J211-1; thick) and raw (thin, drawn on top) over the "
               "whole run and around the peak, with the HIC15 window shaded; the dashed box in the left panel is the "
               "interval of the right one")
    if data.references_apply:
        caption += (", the peak of the experiment (Kovanda et al. 2005) and of the paper's ADAMS model (its time "
                    "may lie outside the right panel), their times moved to T0 as the fitted gap places the "
                    "experiment's unstated time origin: at the start of the simulation")
    else:
        caption += ("; the experiment and the paper's model are not shown: they are references for the validation "
                    "case only")
    return Figure("head_acceleration", caption + ".", plotted(draw_head_acceleration, data, 3.9))


def _vehicle_outline(data: ReportData) -> np.ndarray:
    """Closed side outline (x, z) of the run's vehicle front, vehicle frame, m."""
    from hbexu.scenarios.pedestrian_van import ImpactConfig

    profile = ImpactConfig.from_mapping(data.get("configuration")).vehicle.geometry().profile_m
    return np.vstack([[profile[0, 0], 0.0], profile, [profile[-1, 0] - 0.25, profile[-1, 1]]])


def draw_trajectories(data: ReportData, figure: Any) -> None:
    """Head, thorax and pelvis CG paths in the vehicle frame (side view x-z) and their components against time."""
    names = ("head", "thorax", "pelvis")
    channels = {n: data.channels[f"{n}_position_relative_to_vehicle"] for n in names}
    instants = data.key_instants()
    path, components = figure.subplots(1, 2, width_ratios=[1.0, 1.25])
    outline = _vehicle_outline(data)
    path.fill(np.r_[outline[:, 0], outline[-1, 0]], np.r_[outline[:, 1], 0.0], color="#eceff1",
              ec=VAN_COLOUR, lw=1.0, label=f"vehicle front ({data.get('configuration.vehicle.name')})")
    markers = ("o", "s", "^", "v")
    for name, channel in channels.items():
        xyz = channel.values
        path.plot(xyz[:, 0], xyz[:, 2], color=SEGMENT_COLOURS[name], label=f"{name} CG")
        for marker, instant in zip(markers, instants):
            index = min(int(np.searchsorted(channel.time_s, instant.time_s)), len(channel.time_s) - 1)
            path.plot(xyz[index, 0], xyz[index, 2], marker, color=SEGMENT_COLOURS[name], ms=4.5, mfc="white")
    for marker, instant in zip(markers, instants):
        path.plot([], [], marker, color="#444444", ms=4.5, mfc="white",
                  label=f"t = {instant.time_s * 1000:.1f} ms: {instant.label}")
    path.set_aspect("equal", adjustable="datalim")
    path.set_xlabel("x, direction of travel [m]")
    path.set_ylabel("z, height above the road [m]")
    path.set_title("side view, vehicle frame", loc="left")
    handles, labels = path.get_legend_handles_labels()
    _below(figure, handles, labels, 4)
    for name, channel in channels.items():
        for index, (axis, style) in enumerate(zip("xyz", ("-", ":", "--"))):
            components.plot(_ms(channel.time_s), channel.values[:, index], style, color=SEGMENT_COLOURS[name],
                            label=f"{name} {axis}")
    components.set_xlabel(TIME_LABEL)
    components.set_ylabel("position relative to the vehicle [m]")
    _whole_run(components, channels["head"].time_s)
    _above(components, "components: x solid, y dotted, z dashed")


def trajectories_figure(data: ReportData) -> Figure:
    """Head, thorax and pelvis CG paths in the vehicle frame and their components against time."""
    return Figure("trajectories", "Head, thorax and pelvis CG relative to the vehicle (vehicle frame: origin on the road below "
                  "the foremost bumper point, x in the direction of travel, y to the left, z up).",
                  plotted(draw_trajectories, data, 4.6))


def _side_names(data: ReportData) -> tuple[str, str]:
    struck = data.struck_side
    return struck, ("right" if struck == "left" else "left")


def draw_angles(data: ReportData, figure: Any, panels: Sequence[tuple[str, tuple[str, ...]]]) -> None:
    """Panels of joint angles (deg) per axis with their limits dashed; a limit far from the angles is named only.
    Each panel's legend is above it, outside the data and the limit lines."""
    struck = data.struck_side
    axes = figure.subplots(len(panels) // 2, 2, sharex=True)
    for ax, (joint_name, axis_names) in zip(axes.flat, panels):
        joint = data.subject.joints[joint_name]
        channel = data.channels[f"{joint_name}_angle"]
        limits = {limit.axis: limit for limit in joint.limits}
        shown = np.degrees(channel.values[:, ["xyz".index(a) for a in axis_names]])
        low, high = float(shown.min()), float(shown.max())
        bounds = [np.degrees(b) for a in axis_names for b in (limits[a].lower_rad, limits[a].upper_rad)]
        near = [b for b in bounds if low - LIMIT_SHOWN_WITHIN_DEG <= b <= high + LIMIT_SHOWN_WITHIN_DEG]
        bottom, top = min([low] + near), max([high] + near)
        margin = 0.08 * max(top - bottom, 10.0)
        ax.set_ylim(bottom - margin, top + margin)
        for axis in axis_names:
            index = "xyz".index(axis)
            limit = limits[axis]
            colour = AXIS_COLOURS[axis]
            off = [f"{np.degrees(b):.0f}" for b in (limit.lower_rad, limit.upper_rad) if np.degrees(b) not in near]
            note = f" (limit {', '.join(off)}\u00b0 off scale)" if off else ""
            ax.plot(_ms(channel.time_s), np.degrees(channel.values[:, index]), color=colour,
                    label=f"{axis}: + {limit.upper_motion.replace('_', ' ')}{note}")
            for bound in (limit.lower_rad, limit.upper_rad):
                if np.degrees(bound) in near:
                    ax.axhline(np.degrees(bound), color=colour, ls=(0, (4, 3)), lw=0.8)
        side = " (struck side)" if joint_name.startswith(struck) else ""
        ax.set_ylabel("angle [deg]")
        _above(ax, f"{joint_name.replace('_', ' ')}{side}", columns=1)
    for ax in axes[-1]:
        ax.set_xlabel(TIME_LABEL)
        _whole_run(ax, data.channels["lumbar_angle"].time_s)


ANGLE_CAPTION = ("Joint angles (rotation-vector components in the joint frame, the measure the limits act on); dashed: "
                 "the lower and upper limit of the axis in the same colour (a limit far from the angles reached is "
                 "named in the legend instead). The legend names the anatomical motion of a positive angle.")


NECK_TRUNK_PANELS = (("lower_neck", ("x", "y", "z")), ("head_neck", ("x", "y", "z")),
                     ("lumbar", ("x", "y", "z")), ("waist", ("x", "y", "z")))


def limb_panels(data: ReportData) -> tuple[tuple[str, tuple[str, ...]], ...]:
    """Hips, knees and shoulders: the struck side in the left column, the other side in the right."""
    struck, other = _side_names(data)
    return ((f"{struck}_hip", ("x", "y", "z")), (f"{other}_hip", ("x", "y", "z")),
            (f"{struck}_knee", ("y",)), (f"{other}_knee", ("y",)),
            (f"{struck}_shoulder", ("x", "y", "z")), (f"{other}_shoulder", ("x", "y", "z")))


def neck_trunk_angles_figure(data: ReportData) -> Figure:
    """Neck and trunk joint angles against their limits."""
    return Figure("joint_angles_neck_trunk", "Neck and trunk. " + ANGLE_CAPTION,
                  plotted(lambda d, f: draw_angles(d, f, NECK_TRUNK_PANELS), data, 5.6))


def limb_angles_figure(data: ReportData) -> Figure:
    """Hip, knee and shoulder angles of the struck and the other side against their limits."""
    panels = limb_panels(data)
    return Figure("joint_angles_limbs", "Hips, knees and shoulders, struck side on the left. " + ANGLE_CAPTION,
                  plotted(lambda d, f: draw_angles(d, f, panels), data, 7.8))


def draw_head_contact_force(data: ReportData, figure: Any) -> None:
    """Head contact force around the head impact and, over the whole run, head (on top) and body contact forces;
    the legend below the panels."""
    head = data.channels["head_contact_force_global"]
    body = data.channels.get("body_contact_force_global")
    peak_t = data.get("head_acceleration_peak_cfc1000_time_s")
    peak_n = data.get("head_contact_force_peak_N")
    zoom, overview = figure.subplots(1, 2, width_ratios=[1.0, 1.3])
    resultant_kn = np.linalg.norm(head.values, axis=1) / 1000.0
    zoom.plot(_ms(head.time_s), resultant_kn, color=MODEL_COLOUR, lw=1.8, zorder=4, label="head, resultant")
    for index, axis in enumerate("xyz"):
        zoom.plot(_ms(head.time_s), head.values[:, index] / 1000.0, color=AXIS_COLOURS[axis], lw=0.9,
                  ls="--", zorder=3, label=f"head, {axis} (global)")
    zoom.axhline(peak_n / 1000.0, color="#888888", lw=0.7, ls=":", label=f"head peak {peak_n / 1000:.2f} kN")
    zoom.set_xlim(_ms(peak_t - ZOOM_HALF_WIDTH_S), _ms(peak_t + ZOOM_HALF_WIDTH_S))
    zoom.set_title("head, around the impact", loc="left")
    zoom.set_ylabel("contact force [kN]")
    if body is not None:
        overview.plot(_ms(body.time_s), np.linalg.norm(body.values, axis=1) / 1000.0, color=BODY_COLOUR, lw=1.0,
                      zorder=2, label="whole body, vehicle and road (resultant of the sum)")
    overview.plot(_ms(head.time_s), resultant_kn, color=MODEL_COLOUR, lw=1.4, zorder=4)
    _whole_run(overview, head.time_s)
    overview.set_title("whole run", loc="left")
    for ax in (zoom, overview):
        ax.set_xlabel(TIME_LABEL)
        ax.set_ylim(bottom=min(ax.get_ylim()[0], -0.03 * peak_n / 1000.0))
    handles, labels = zoom.get_legend_handles_labels()
    more, more_labels = overview.get_legend_handles_labels()
    _below(figure, handles + more, labels + more_labels, 3)


def head_contact_force_figure(data: ReportData) -> Figure:
    """Head contact force around the head impact and, over the whole run, head and body contact forces."""
    return Figure("head_contact_force", "Contact force on the head (vehicle, from the head's sphere-triangle pairs, "
                  "global frame; drawn on top) and the vector sum of all contact forces on the body (vehicle and road).",
                  plotted(draw_head_contact_force, data, 3.5))


def draw_loads(data: ReportData, figure: Any) -> None:
    """Upper-neck axial force and moment (Nij's inputs, CFC 600) and both knees' lateral bending moment (CFC 600),
    in SAE J211 signs, over the whole run; the legend of each panel above it."""
    from hbexu.analysis import cfc_filter

    neck, knees = figure.subplots(1, 2)
    force = cfc_filter(data.channels["upper_neck_force_j211"], 600)
    moment = cfc_filter(data.channels["upper_neck_moment_j211"], 600)
    neck.plot(_ms(force.time_s), force.values[:, 2] / 1000.0, color=MODEL_COLOUR, label="Fz [kN] (tension +)")
    neck.plot(_ms(force.time_s), force.values[:, 0] / 1000.0, color=AXIS_COLOURS["x"], lw=0.9, ls="--",
              label="Fx [kN] (shear)")
    neck.plot(_ms(moment.time_s), moment.values[:, 1] / 100.0, color=AXIS_COLOURS["z"], lw=1.0,
              label="My [100 N m] (flexion +)")
    struck, other = _side_names(data)
    for side, style in ((struck, "-"), (other, ":")):
        bending = cfc_filter(data.channels[f"{side}_knee_moment_j211"], 600)
        knees.plot(_ms(bending.time_s), bending.values[:, 0], style, color=SEGMENT_COLOURS["thorax"],
                   label=f"{side} knee Mx" + (" (struck side)" if side == struck else ""))
    tolerance = data.get("injury_criteria.knee.tolerance_Nm")
    for sign in (1, -1):
        knees.axhline(sign * tolerance, color=EXPERIMENT_COLOUR, lw=0.8, ls=(0, (4, 3)),
                      label=f"human knee tolerance ±{tolerance:.0f} N m" if sign > 0 else None)
    neck.set_ylabel("upper neck load (head J211 frame)")
    knees.set_ylabel("lateral bending moment [N m] (lower-leg J211 frame)")
    for ax, title in ((neck, "upper neck, CFC 600"), (knees, "knees, CFC 600")):
        ax.set_xlabel(TIME_LABEL)
        _whole_run(ax, force.time_s)
        _above(ax, title, columns=2)


def loads_figure(data: ReportData) -> Figure:
    """Upper-neck loads and the knees' lateral bending moments."""
    return Figure("loads", "Upper-neck axial force, shear and flexion moment at the occipital condyles (what the neck "
                  "exerts on the head, head SAE J211 frame: Nij's inputs) and the lateral bending moment of each knee "
                  "(what the lower leg exerts on the thigh, lower-leg J211 frame) against the human knee tolerance of "
                  "Kerrigan et al. (2003), all CFC 600.", plotted(draw_loads, data, 3.6))


def draw_event(data: ReportData, figure: Any) -> None:
    """The whole event to rest: head and pelvis CG paths on the road (global side view) with the vehicle at
    first contact and at the end, and the head's CFC 1000 resultant with its vehicle and ground impacts."""
    path, head = figure.subplots(1, 2, width_ratios=[1.4, 1.0])
    vehicle_x = data.channels["vehicle_position_x"].values
    outline = _vehicle_outline(data)
    for index, style, label in ((0, "-", "vehicle front at the start of the run"), (-1, "--", "vehicle front at the end")):
        path.plot(outline[:, 0] + vehicle_x[index], outline[:, 1], style, color=VAN_COLOUR, lw=1.0, label=label)
    for name in ("head", "pelvis"):
        channel = data.channels[f"{name}_position_relative_to_vehicle"]
        path.plot(channel.values[:, 0] + vehicle_x, channel.values[:, 2], color=SEGMENT_COLOURS[name],
                  label=f"{name} CG")
    rest = data.get("rest_position_m")
    path.plot(rest[0], rest[2], "X", color="#c0392b", ms=7, label="body CG at rest")
    path.axhline(0.0, color="#444444", lw=0.8)
    path.set_ylim(-0.1, max(2.2, float(np.max(outline[:, 1])) + 0.3))  # heights to scale of the road, not equal
    path.set_xlabel("x, direction of travel, global [m]")
    path.set_ylabel("z, height above the road [m]")
    path.set_title(f"side view, global: {data.get('trajectory_class')}, thrown {data.get('throw_distance_m'):.2f} m",
                   loc="left")
    handles, labels = path.get_legend_handles_labels()
    _below(figure, handles, labels, 4)
    filtered = data.channels["head_acceleration_cfc1000_resultant_g"]
    head.plot(filtered.time_s, filtered.values, color=SEGMENT_COLOURS["head"], lw=1.0)
    ground = data.get("ground_impact_time_s")
    if ground is not None:
        head.axvline(ground, color="#c0392b", lw=0.8, ls=":")
        head.annotate("head ground impact", (ground, float(np.max(filtered.values))), fontsize=8, color="#c0392b",
                      ha="left", va="top")
    head.set_xlabel("time from first vehicle contact, T0 [s]")
    head.set_ylabel("head CG acceleration, CFC 1000 [g]")
    head.set_title("head, the whole event", loc="left")


def event_figure(data: ReportData) -> Figure | None:
    """The whole event to rest (a run with ``--to-rest``; None otherwise)."""
    if not data.has("trajectory_class"):
        return None
    return Figure("event", "The whole event to rest: head and pelvis CG paths over the road (global frame, side view) "
                  "with the vehicle's front at the start and at the end of the run, the body's rest position, and "
                  "the head's CFC 1000 resultant acceleration through the vehicle and the ground impacts.",
                  plotted(draw_event, data, 4.4))


PLOTS = (head_acceleration_figure, head_contact_force_figure, trajectories_figure, neck_trunk_angles_figure,
         limb_angles_figure, loads_figure, event_figure)
