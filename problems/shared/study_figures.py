"""Figures of a study a biomechanist can read: each y axis names its quantity and sign convention, right and left
differ in colour and line (a coincident pair shows as a dashed red line on a solid blue one), events are marked on
every panel and named above the top one, and fixed margins hold the labels the studies write (PANEL_MARGINS_IN; the
stick-figure GIF, in the same colours, is `stick_animation`'s).

matplotlib is imported when the first figure is drawn (`pyplot`): it takes most of a second, which
`gaitjump --help` and argument errors must not wait for.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from gaitjump.files import write_atomic
from gaitjump.problems.shared.study_outputs import (
    JOINT_ANGLE_NAMES,
    JOINT_MOMENT_NAMES,
    JOINT_NAMES,
    SIDES,
    StudyTrajectories,
)

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

SIDE_STYLES: dict[str, dict[str, Any]] = {"r": {"color": "C0", "ls": "-", "lw": 2.2, "label": "right"},
                                          "l": {"color": "C3", "ls": "--", "lw": 1.4, "label": "left"}}
"""Right solid blue under left dashed red, everywhere, so the two legs stay apart where their curves coincide."""
ANGLE_LABELS = {"hip": "hip flexion [deg]", "knee": "knee flexion [deg]", "ankle": "ankle dorsiflexion [deg]"}
MOMENT_LABELS = {"hip": "hip extension\nmoment [N·m/kg]", "knee": "knee extension\nmoment [N·m/kg]",
                 "ankle": "ankle plantarflexion\nmoment [N·m/kg]"}
POWER_LABELS = {joint: f"{joint} power [W/kg]\n(+ generated)" for joint in JOINT_NAMES}
GRF_LABELS = {"fy": "vertical GRF [BW]", "fx": "horizontal GRF [BW]\n(forward +)"}
GRAVITY = 9.81


def pyplot() -> Any:
    """matplotlib.pyplot on the file-only Agg backend, imported on first use."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot

    return matplotlib.pyplot


def save_figure(figure: Figure, path: Path) -> Path:
    """Write a figure atomically (its type from the suffix) and close it."""
    written = write_atomic(path, lambda f: figure.savefig(f, format=path.suffix.lstrip("."), dpi=110), binary=True)
    pyplot().close(figure)
    return written


PANEL_MARGINS_IN = {"left": 1.0, "right": 0.15, "bottom": 0.5, "top": 0.15, "gap": 0.12}
"""Margins of a column of panels [in]: room for a two-line y label at 9 pt and five-digit or negative tick labels
on the left, the x label and its ticks below. Fixed margins instead of matplotlib's constrained layout, which
measures every text before drawing it (docs/engine.md)."""
EVENT_LABEL_IN_PER_CHARACTER = 0.06
"""Height of one character of a 7 pt event name set vertically above the top panel [in]: enough for the studies'
lower-case names with digits (`strike_l 1.234`, `take-off`); long capitals would need more."""


def panels(rows: int, height: float = 2.3) -> tuple[Figure, list[Axes]]:
    """A column of panels sharing the time axis, with margins that hold their labels (PANEL_MARGINS_IN)."""
    size = (7.5, height * rows + 0.6)
    figure, axes = pyplot().subplots(rows, 1, figsize=size, sharex=True)
    _set_margins(figure, rows, PANEL_MARGINS_IN["top"])
    return figure, list(np.atleast_1d(axes))


def _set_margins(figure: Figure, rows: int, top_in: float) -> None:
    width, height = figure.get_size_inches()
    margins = PANEL_MARGINS_IN
    panel_height = (height - top_in - margins["bottom"] - margins["gap"] * (rows - 1)) / rows
    figure.subplots_adjust(left=margins["left"] / width, right=1.0 - margins["right"] / width,
                           bottom=margins["bottom"] / height, top=1.0 - top_in / height,
                           hspace=margins["gap"] / panel_height)


def mark_events(axes: list[Axes], events: Mapping[str, float]) -> None:
    """A dashed line per event on every panel, its name above the top panel (where it hides no curve)."""
    if not events:
        return
    for axis in axes:
        for instant in events.values():
            axis.axvline(instant, color="0.6", lw=0.8, ls=":")
    top = axes[0].secondary_xaxis("top")
    top.set_xticks(list(events.values()), labels=list(events), rotation=90, fontsize=7, color="0.35")
    longest = max(len(name) for name in events)
    _set_margins(axes[0].figure, len(axes), PANEL_MARGINS_IN["top"] + 0.1 + EVENT_LABEL_IN_PER_CHARACTER * longest)


def plot_per_side(time: np.ndarray, series: Mapping[str, Mapping[str, np.ndarray]], labels: Mapping[str, str],
                  events: Mapping[str, float], path: Path) -> Path:
    """One panel per quantity (series[name] = {"r": values, "l": values}), right and left in SIDE_STYLES."""
    figure, axes = panels(len(series))
    for axis, (name, per_side) in zip(axes, series.items()):
        for side in SIDES:
            axis.plot(time, per_side[side], **SIDE_STYLES[side])
        axis.set_ylabel(labels[name], fontsize=9)
        axis.axhline(0.0, color="k", lw=0.5)
    axes[0].legend(fontsize=8, loc="best")
    mark_events(axes, events)
    axes[-1].set_xlabel("time [s]")
    return save_figure(figure, path)


def joint_figure_jobs(result: StudyTrajectories, out_dir: Path) -> list[Callable[[], Path]]:
    """joint_angles.png (the hip against the pelvis where one was measured, else against the HAT), moments.png
    with the support moment and powers.png, as calls that each draw and write one (`parallel_figures`)."""
    hip_reference = "pelvis" if "hip_flexion_pelvis_r" in result.pelvis_angles else "HAT"
    angles = {joint: {side: np.degrees(result.pelvis_angles[f"hip_flexion_pelvis_{side}"] if joint == "hip" and
                                       hip_reference == "pelvis" else result.joint_angles[f"{name}_{side}"])
                      for side in SIDES} for joint, name in zip(JOINT_NAMES, JOINT_ANGLE_NAMES)}
    angle_labels = {**ANGLE_LABELS, "hip": f"hip flexion [deg]\n(thigh vs {hip_reference})"}
    per_kg = {joint: {side: result.joint_moments[f"{name}_{side}"] / result.body_mass for side in SIDES}
              for joint, name in zip(JOINT_NAMES, JOINT_MOMENT_NAMES)}
    per_kg["support"] = {side: sum(per_kg[joint][side] for joint in JOINT_NAMES) for side in SIDES}
    powers = result.joint_powers()
    power_series = {joint: {side: powers[f"{joint}_{side}"] / result.body_mass for side in SIDES} for joint in JOINT_NAMES}
    out_dir = Path(out_dir)
    return [
        partial(plot_per_side, result.time, angles, angle_labels, result.events, out_dir / "joint_angles.png"),
        partial(plot_per_side, result.time, per_kg,
                {**MOMENT_LABELS, "support": "support moment [N·m/kg]\n(hip + knee + ankle)"}, result.events,
                out_dir / "moments.png"),
        partial(plot_per_side, result.time, power_series, POWER_LABELS, result.events, out_dir / "powers.png"),
    ]


def plot_grf(result: StudyTrajectories, path: Path) -> Path:
    """Vertical and horizontal GRF of each foot and their sum, in body weights."""
    weight = result.body_mass * GRAVITY
    figure, axes = panels(2)
    for axis, quantity in zip(axes, ("fy", "fx")):
        for side in SIDES:
            axis.plot(result.time, result.grf[f"{side}_{quantity}"] / weight, **SIDE_STYLES[side])
        total = (result.grf[f"r_{quantity}"] + result.grf[f"l_{quantity}"]) / weight
        axis.plot(result.time, total, color="k", lw=1.0, label="total")
        axis.set_ylabel(GRF_LABELS[quantity], fontsize=9)
        axis.axhline(0.0, color="k", lw=0.5)
    axes[0].legend(fontsize=8, loc="best")
    mark_events(axes, result.events)
    axes[-1].set_xlabel("time [s]")
    return save_figure(figure, path)


def plot_com_path(result: StudyTrajectories, path: Path) -> Path:
    """Centre-of-mass path in the sagittal plane (equal axes), the events marked on it."""
    figure, axis = pyplot().subplots(figsize=(7.5, 3.8), layout="constrained")
    axis.plot(result.com[:, 0], result.com[:, 1], "k")
    for number, (name, instant) in enumerate(result.events.items()):
        k = int(np.argmin(np.abs(result.time - instant)))
        axis.plot(result.com[k, 0], result.com[k, 1], "o", color=f"C{number % 10}", label=name)
    axis.set_xlabel("forward x [m]")
    axis.set_ylabel("centre of mass height y [m]")
    axis.set_aspect("equal", adjustable="datalim")
    if result.events:
        axis.legend(fontsize=7, loc="best")
    return save_figure(figure, path)
