"""Gait-cycle figures: joint angles, moments, powers and per-foot vertical GRF against % of one stride, with
Winter's adult normal-cadence ensemble behind (Winter 1991, The Biomechanics and Motor Control of Human Gait;
the curves as tabulated in mechmotum/gait-closed-loop-id, shipped with the package as reference/Winter_normal.csv
with its source and licence in reference/SOURCE.md, so an installed gaitjump draws them too). Winter's table has
no standard deviations, so no band is drawn around his means.

Both legs are drawn on the one stride given (right strike to right strike, say); each leg's reference curve is
Winter's shifted to that foot's strike within the stride, so like is drawn over like. Winter gives no
powers: his reference power is derived as moment x angular velocity over his 1.1396 s cycle.
"""
from __future__ import annotations

import csv
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from importlib import resources
from pathlib import Path

import numpy as np

from gaitjump.problems.shared.study_figures import (
    ANGLE_LABELS,
    GRF_LABELS,
    MOMENT_LABELS,
    POWER_LABELS,
    SIDE_STYLES,
    panels,
    save_figure,
)
from gaitjump.problems.shared.study_outputs import JOINT_ANGLE_NAMES, JOINT_MOMENT_NAMES, JOINT_NAMES, SIDES, StudyTrajectories

WINTER_CYCLE_S = 1.1396


@dataclass(frozen=True)
class WinterReference:
    """Winter's normal-cadence curves over 0..100 % cycle: angles (deg), moments (N·m/kg), GRF (N/kg)."""

    percent: np.ndarray
    angles: dict[str, np.ndarray]
    moments: dict[str, np.ndarray]
    grf: dict[str, np.ndarray]

    def powers(self) -> dict[str, np.ndarray]:
        """Joint power (W/kg) = moment x angular velocity in the moment's sense (extension/plantarflexion)."""
        time = self.percent / 100.0 * WINTER_CYCLE_S
        return {joint: self.moments[joint] * -np.gradient(np.radians(self.angles[joint]), time) for joint in JOINT_NAMES}


def default_reference_path() -> Path:
    """Winter_normal.csv as shipped with the package."""
    return Path(str(resources.files("gaitjump.problems") / "reference" / "Winter_normal.csv"))


def reference_path(argument: str | None) -> Path:
    """The --reference file if given (which must exist, checked before any work), else `default_reference_path`."""
    if argument is None:
        return default_reference_path()
    if not Path(argument).is_file():
        raise ValueError(f"--reference: no such file {argument}")
    return Path(argument)


def read_winter_reference(path: Path) -> WinterReference:
    """Parse Winter_normal.csv (header rows, then sample, % cycle, hip/knee/ankle angle, GRF x/y, moments)."""
    rows = []
    with open(path, newline="", encoding="utf-8-sig") as stream:
        for row in csv.reader(stream):
            if row and row[0].strip().isdigit():
                rows.append([float(row[k]) for k in (1, 4, 5, 6, 7, 8, 9, 10, 11)])
    if len(rows) < 10:
        raise ValueError(f"{path}: expected Winter's table of about 51 samples, found {len(rows)} numeric rows")
    data = np.array(rows)
    return WinterReference(percent=data[:, 0], angles=dict(zip(JOINT_NAMES, data[:, 1:4].T)),
                           grf={"fx": data[:, 4], "fy": data[:, 5]}, moments=dict(zip(JOINT_NAMES, data[:, 6:9].T)))


def _percent(result: StudyTrajectories, stride: tuple[float, float]) -> np.ndarray:
    return 100.0 * (result.time - stride[0]) / (stride[1] - stride[0])


def _figure(result: StudyTrajectories, stride: tuple[float, float], series: dict[str, dict[str, np.ndarray]],
            reference: dict[str, tuple[np.ndarray, np.ndarray]] | None, shifts: dict[str, float],
            labels: dict[str, str], path: Path) -> Path:
    percent = _percent(result, stride)
    figure, axes = panels(len(series))
    for axis, (name, per_side) in zip(axes, series.items()):
        for side in SIDES:
            style = SIDE_STYLES[side]
            if reference is not None:
                x, y = _shifted_reference(reference[name], shifts[side])
                axis.plot(x, y, color=style["color"], lw=5, alpha=0.18, label=f"Winter normal, {style['label']}")
            axis.plot(percent, per_side[side], **style)
        axis.set_ylabel(labels[name], fontsize=9)
        axis.axhline(0.0, color="k", lw=0.5)
    axes[0].legend(fontsize=7, loc="best", ncol=2)
    axes[-1].set_xlabel("% gait cycle")
    axes[-1].set_xlim(0.0, 100.0)
    return save_figure(figure, path)


def _shifted_reference(values: tuple[np.ndarray, np.ndarray], shift_percent: float) -> tuple[np.ndarray, np.ndarray]:
    """A reference curve with its 0 % placed at shift_percent of the plotted stride (wrapping around)."""
    percent, curve = values
    shifted = (percent[:-1] + shift_percent) % 100.0
    order = np.argsort(shifted)
    return shifted[order], curve[:-1][order]


def gait_cycle_figure_jobs(out_dir: Path, result: StudyTrajectories, stride: tuple[float, float],
                           strikes: dict[str, float | None], reference_path: Path | None) -> list[Callable[[], Path]]:
    """angles_cycle.png, moments_cycle.png, powers_cycle.png and grf_cycle.png over the stride (s, s), as calls that
    each draw and write one (`parallel_figures`); `strikes` gives each foot's strike within it (Winter's curve
    starts there; half a cycle on when unknown)."""
    reference = read_winter_reference(reference_path) if reference_path is not None else None
    shifts = {side: 50.0 if strikes.get(side) is None else 100.0 * (strikes[side] - stride[0]) / (stride[1] - stride[0])
              for side in SIDES}
    powers = result.joint_powers()
    weight = 9.81
    hip = "pelvis" if "hip_flexion_pelvis_r" in result.pelvis_angles else "HAT"
    angle_series = {j: {s: np.degrees(result.pelvis_angles[f"hip_flexion_pelvis_{s}"] if j == "hip" and hip == "pelvis"
                                      else result.joint_angles[f"{n}_{s}"]) for s in SIDES}
                    for j, n in zip(JOINT_NAMES, JOINT_ANGLE_NAMES)}
    moment_series = {j: {s: result.joint_moments[f"{n}_{s}"] / result.body_mass for s in SIDES}
                     for j, n in zip(JOINT_NAMES, JOINT_MOMENT_NAMES)}
    power_series = {j: {s: powers[f"{j}_{s}"] / result.body_mass for s in SIDES} for j in JOINT_NAMES}
    grf_series = {"fy": {s: result.grf[f"{s}_fy"] / (result.body_mass * weight) for s in SIDES},
                  "fx": {s: result.grf[f"{s}_fx"] / (result.body_mass * weight) for s in SIDES}}

    def curves(values: dict[str, np.ndarray]) -> dict[str, tuple[np.ndarray, np.ndarray]] | None:
        return None if reference is None else {name: (reference.percent, v) for name, v in values.items()}

    out_dir = Path(out_dir)
    angle_labels = {**ANGLE_LABELS, "hip": f"hip flexion [deg]\n(thigh vs {hip})"}
    return [
        partial(_figure, result, stride, angle_series, curves(reference.angles) if reference else None, shifts,
                angle_labels, out_dir / "angles_cycle.png"),
        partial(_figure, result, stride, moment_series, curves(reference.moments) if reference else None, shifts,
                MOMENT_LABELS, out_dir / "moments_cycle.png"),
        partial(_figure, result, stride, power_series, curves(reference.powers()) if reference else None, shifts,
                POWER_LABELS, out_dir / "powers_cycle.png"),
        partial(_figure, result, stride, grf_series,
                None if reference is None else {"fy": (reference.percent, reference.grf["fy"] / weight),
                                                "fx": (reference.percent, reference.grf["fx"] / weight)},
                shifts, GRF_LABELS, out_dir / "grf_cycle.png"),
    ]
