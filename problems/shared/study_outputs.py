"""Result files shared by the studies: summary.json, per-foot GRF, joint kinematics, moments and powers as CSV and
OpenSim .sto, and (drawn by `study_figures`) figures and a stick-figure animation.

A study reduces its solution to a `StudyTrajectories` (SI units, named series, nothing indexed by position) and
calls `write_study_outputs`. Every file is written atomically (`gaitjump.files`), so a reader never sees half
a file. Column names carry units as in DESIGN.md; moments are
Winter's net internal moments (hip extension, knee extension, ankle plantarflexion positive) per kg, the
support moment is hip + knee + ankle, and joint power is moment times the angular velocity in the same sense.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from gaitjump import files
from gaitjump.files import write_json as write_json  # re-exported: the studies' summary.json writer
from gaitjump.problems.shared.parallel_figures import FigureJob, draw_figures

SIDES = ("r", "l")
JOINT_ANGLE_NAMES = ("hip_flexion", "knee_flexion", "ankle_dorsiflexion")
JOINT_MOMENT_NAMES = ("hip_extension", "knee_extension", "ankle_plantarflexion")
JOINT_NAMES = ("hip", "knee", "ankle")
GRF_NAMES = ("fx", "fy", "copx")


@dataclass(frozen=True)
class StudyTrajectories:
    """Time series of one solved study in SI units.

    `joint_angles` maps e.g. "knee_flexion_r" to radians; `joint_moments` maps "knee_extension_r" to N m
    (Winter's signs); `grf` maps "r_fx", "r_fy", "r_copx", "l_fx", ... to N and m; `com` is (n, 2) in m;
    `stick_points` maps a chain name to an (n, k, 2) array of points drawn as one polyline per frame.
    `events` are named instants [s] marked on the figures (phase boundaries). `joint_rates` optionally maps
    clinical angle names to their exact rates [rad/s]; without it powers use central differences of the angles.
    The hip angle of `joint_angles` is the thigh against the HAT, the angle the dynamics use (the body's HAT
    carries the pelvis); `pelvis_angles` holds, for a measured pelvis, its anterior tilt
    ("pelvis_anterior_tilt") and the clinical hip flexion against it ("hip_flexion_pelvis_r", "_l"), as OpenSim
    and Plug-in Gait report them. `opensim_coordinates` are the motion as OpenSim's gait models' coordinates
    (`gaitjump.models.opensim_coordinates`, rad and m), written to kinematics.sto.
    """

    time: np.ndarray
    body_mass: float
    joint_angles: Mapping[str, np.ndarray]
    joint_moments: Mapping[str, np.ndarray]
    grf: Mapping[str, np.ndarray]
    com: np.ndarray
    stick_points: Mapping[str, np.ndarray] = field(default_factory=dict)
    events: Mapping[str, float] = field(default_factory=dict)
    joint_rates: Mapping[str, np.ndarray] | None = None
    pelvis_angles: Mapping[str, np.ndarray] = field(default_factory=dict)
    opensim_coordinates: Mapping[str, np.ndarray] = field(default_factory=dict)

    def joint_powers(self) -> dict[str, np.ndarray]:
        """Joint powers [W] = moment x angular velocity in the moment's sense (extension/plantarflexion)."""
        powers = {}
        for side in SIDES:
            for joint, angle_name, moment_name in zip(JOINT_NAMES, JOINT_ANGLE_NAMES, JOINT_MOMENT_NAMES):
                name = f"{angle_name}_{side}"
                rate = self.joint_rates[name] if self.joint_rates is not None else np.gradient(self.joint_angles[name], self.time)
                extension_velocity = -rate
                powers[f"{joint}_{side}"] = self.joint_moments[f"{moment_name}_{side}"] * extension_velocity
        return powers


def write_csv(path: Path, columns: Mapping[str, np.ndarray]) -> Path:
    """A study's CSV table, one column per named series (names carry their units), at 6 significant digits."""
    return files.write_csv(path, columns, digits=6)


def write_sto(path: Path, columns: Mapping[str, np.ndarray], name: str, in_degrees: bool = False) -> Path:
    """An OpenSim storage (.sto, version 1) file at 8 significant digits; the first column must be `time [s]`.
    Units are dropped from the labels, as OpenSim expects plain coordinate names. No NaN is written (OpenSim's
    Storage stops reading at the first one): a column with no known value (a leg without markers) is left out, then
    a row holding an unknown value (NaN, e.g. the force of a foot off the plates), and the header says how many rows
    were (`rows_left_out`); the .csv twin keeps them."""
    labels = [label.split(" [")[0] for label in columns]
    if labels[0] != "time":
        raise ValueError(f"{path}: the first column of an .sto file must be time, got {labels[0]!r}")
    rows = np.column_stack([np.asarray(v, dtype=float) for v in columns.values()])
    some = np.any(np.isfinite(rows), axis=0)
    labels, rows = [label for label, kept in zip(labels, some) if kept], rows[:, some]
    known = np.all(np.isfinite(rows), axis=1)
    left_out = int((~known).sum())
    return files.write_sto(path, dict(zip(labels, rows[known].T)), name, in_degrees=in_degrees,
                           entries={"rows_left_out": left_out} if left_out else None, digits=8)


def grf_table(result: StudyTrajectories) -> dict[str, np.ndarray]:
    """Per-foot ground reaction: time, Fx, Fy [N] and centre of pressure x [m] of each foot."""
    table = {"time [s]": result.time}
    for side in SIDES:
        for quantity in GRF_NAMES:
            unit = "m" if quantity == "copx" else "N"
            table[f"{side}_{quantity} [{unit}]"] = result.grf[f"{side}_{quantity}"]
    return table


def grf_sto_table(result: StudyTrajectories) -> dict[str, np.ndarray]:
    """`grf_table` for OpenSim: an unloaded foot's centre of pressure is 0 (OpenSim's convention: its force is
    zero, below the loaded threshold, so the point does not matter), not NaN."""
    table = grf_table(result)
    for side in SIDES:
        force = table[f"{side}_fy [N]"]
        cop = table[f"{side}_copx [m]"]
        table[f"{side}_copx [m]"] = np.where(np.isnan(cop) & np.isfinite(force), 0.0, cop)
    return table


def kinematics_table(result: StudyTrajectories) -> dict[str, np.ndarray]:
    """Clinical joint angles in degrees (flexion / dorsiflexion positive): with a measured pelvis its anterior
    tilt and the hip against it (`hip_flexion_pelvis_*`, OpenSim's and Plug-in Gait's hip angle), and always the
    hip against the HAT that the dynamics use (`hip_flexion_hat_*`), then knee and ankle."""
    table = {"time [s]": result.time}
    if "pelvis_anterior_tilt" in result.pelvis_angles:
        table["pelvis_anterior_tilt [deg]"] = np.degrees(result.pelvis_angles["pelvis_anterior_tilt"])
    for side in SIDES:
        if f"hip_flexion_pelvis_{side}" in result.pelvis_angles:
            table[f"hip_flexion_pelvis_{side} [deg]"] = np.degrees(result.pelvis_angles[f"hip_flexion_pelvis_{side}"])
        table[f"hip_flexion_hat_{side} [deg]"] = np.degrees(result.joint_angles[f"hip_flexion_{side}"])
        for name in JOINT_ANGLE_NAMES[1:]:
            table[f"{name}_{side} [deg]"] = np.degrees(result.joint_angles[f"{name}_{side}"])
    return table


def opensim_kinematics_table(result: StudyTrajectories) -> dict[str, np.ndarray]:
    """The motion as OpenSim gait-model coordinates (`gaitjump.models.opensim_coordinates`: pelvis_tilt,
    pelvis_tx, pelvis_ty, hip_flexion, knee_angle, ankle_angle, lumbar_extension) in degrees and metres; without
    them (a study that gives no body coordinates) the joint angles alone under OpenSim's names and signs."""
    table = {"time [s]": result.time}
    if result.opensim_coordinates:
        for name, values in result.opensim_coordinates.items():
            translation = name.endswith(("_tx", "_ty", "_tz"))
            table[f"{name} [{'m' if translation else 'deg'}]"] = values if translation else np.degrees(values)
        return table
    for side in SIDES:
        table[f"hip_flexion_{side} [deg]"] = np.degrees(result.joint_angles[f"hip_flexion_{side}"])
        table[f"knee_angle_{side} [deg]"] = -np.degrees(result.joint_angles[f"knee_flexion_{side}"])
        table[f"ankle_angle_{side} [deg]"] = np.degrees(result.joint_angles[f"ankle_dorsiflexion_{side}"])
    return table


def moments_table(result: StudyTrajectories) -> dict[str, np.ndarray]:
    """Net joint moments per kg (Winter's signs) and the support moment of each leg."""
    table = {"time [s]": result.time}
    for side in SIDES:
        for name in JOINT_MOMENT_NAMES:
            table[f"{name}_{side} [Nm/kg]"] = result.joint_moments[f"{name}_{side}"] / result.body_mass
    for side in SIDES:
        table[f"support_{side} [Nm/kg]"] = sum(result.joint_moments[f"{name}_{side}"] for name in JOINT_MOMENT_NAMES) / result.body_mass
    return table


def powers_table(result: StudyTrajectories) -> dict[str, np.ndarray]:
    """Joint powers per kg (positive = the moment generates energy)."""
    powers = result.joint_powers()
    table = {"time [s]": result.time}
    for side in SIDES:
        for joint in JOINT_NAMES:
            table[f"{joint}_{side} [W/kg]"] = powers[f"{joint}_{side}"] / result.body_mass
    return table


TABLE_NAMES = ("grf", "kinematics", "moments", "powers")
STUDY_OUTPUT_NAMES = ("summary.json", *(f"{name}.{suffix}" for name in TABLE_NAMES for suffix in ("csv", "sto")),
                      "grf.png", "com_path.png", "joint_angles.png", "moments.png", "powers.png", "animation.gif",
                      "moments_vs_classical.csv", "joint_forces.csv", "residual.csv", "grf_split.csv", "emg.csv",
                      "forces.csv", "arms.csv")
STUDY_OUTPUT_PATTERNS = ("*_cycle.png", "emg_*.csv", "emg_*.png")
"""Every file a study command may write: `write_study_outputs`' files and the commands' extra tables (names), the
gait-cycle figures and the EMG tables and figures (patterns). A re-run replaces these in a result folder and keeps any other file
(`result_folder`)."""


def write_study_outputs(out_dir: Path, result: StudyTrajectories, summary: Mapping[str, Any],
                        animate: bool = True, more_figures: Sequence[FigureJob] = ()) -> list[Path]:
    """Write the four CSV tables, their .sto twins, the figures (and `more_figures`, the study's own: calls that
    draw and write figures, returning their paths), the animation and, last, summary.json into out_dir; a previous
    summary.json is removed first, so a crash part-way leaves no summary claiming success. The figures and the
    animation are drawn on two cores (`parallel_figures`)."""
    from gaitjump.problems.shared import study_figures  # they import this module
    from gaitjump.problems.shared.stick_animation import write_stick_gif

    out_dir = Path(out_dir)
    (out_dir / "summary.json").unlink(missing_ok=True)
    tables = {"grf": grf_table(result), "kinematics": kinematics_table(result),
              "moments": moments_table(result), "powers": powers_table(result)}
    sto_tables = {**tables, "grf": grf_sto_table(result), "kinematics": opensim_kinematics_table(result)}
    written = []
    for name, table in tables.items():
        written.append(write_csv(out_dir / f"{name}.csv", table))
        written.append(write_sto(out_dir / f"{name}.sto", sto_tables[name], name, in_degrees=name == "kinematics"))
    animation = [partial(write_stick_gif, result, out_dir / "animation.gif")] if animate and result.stick_points else []
    study_figures.pyplot()  # imported before a child is forked
    written += draw_figures([*study_figures.joint_figure_jobs(result, out_dir),
                             partial(study_figures.plot_grf, result, out_dir / "grf.png"),
                             partial(study_figures.plot_com_path, result, out_dir / "com_path.png"),
                             *more_figures, *animation])
    written.append(write_json(out_dir / "summary.json", summary))
    return written
