"""`gaitjump inverse`: classical inverse dynamics of a walking trial (markers + per-foot forces) and the seed's
single-support check of the ground reaction computed from kinematics alone."""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from gaitjump.models.joint_angles import JOINT_MOMENTS, SIDES
from gaitjump.models.sagittal_body import sagittal_body
from gaitjump.problems.inverse.body_tables import BODIES
from gaitjump.problems.inverse.classical_inverse_dynamics import (
    InverseDynamics,
    force_complete_mask,
    inverse_dynamics,
    stance_force_from_kinematics,
)
from gaitjump.problems.gait.gait_cycle_figures import gait_cycle_figure_jobs, reference_path
from gaitjump.problems.command_line.gait_trial import (
    add_trial_arguments,
    choose_stride,
    body_trajectories,
    events_in,
    TrialRequest,
    load_trial,
    measured_grf,
    strikes_in,
)
from gaitjump.problems.command_line.seed_body_command import run_seed_body
from gaitjump.problems.split.plate_split import build_plate_split, read_plate_split, solve_plate_split, trial_with_split
from gaitjump.problems.split.split_report import solve_table
from gaitjump.problems.shared.study_outputs import write_csv, write_study_outputs

SEED_RELATIVE_ERROR_PCT = 22.2
"""The seed paper's vertical-force error of its sagittal 7DOF open model in single support (DSTA 2019)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_trial_arguments(parser)
    parser.add_argument("--reference", default=None, help="Winter_normal.csv for the figures (default: the copy shipped with gaitjump)")
    parser.add_argument("--animate", action="store_true", help="also write a stick-figure animation (GIF)")
    parser.add_argument("--body", default="sagittal7", choices=BODIES,
                        help="the seed's sagittal 7-segment (default), sagittal 6-segment or frontal 7-segment body")


def residual_summary(result: InverseDynamics, mass: float, complete: np.ndarray, gravity: float = 9.81
                     ) -> dict[str, float]:
    """RMS and peak of the hip residual force (N, % body weight) and moment (N·m, N·m/kg) over the samples
    where the plates see the whole ground reaction (`complete`)."""
    if not complete.any():
        raise ValueError("forces: no sample where every foot is on a plate or in an observed swing")
    residual = result.hip_residual[complete]
    rms, peak = np.sqrt(np.mean(residual**2, axis=0)), np.max(np.abs(residual), axis=0)
    weight = mass * gravity
    return {"samples": int(complete.sum()), "fx_rms_N": rms[0], "fy_rms_N": rms[1], "mz_rms_Nm": rms[2],
            "fx_rms_bw_pct": 100 * rms[0] / weight, "fy_rms_bw_pct": 100 * rms[1] / weight,
            "mz_rms_Nm_per_kg": rms[2] / mass, "fx_peak_N": peak[0], "fy_peak_N": peak[1], "mz_peak_Nm": peak[2]}


def joint_force_table(result: InverseDynamics) -> dict[str, np.ndarray]:
    """Joint reaction forces on the distal segment (N) and the hip residual, one named column each."""
    table = {"time [s]": result.time}
    for name in JOINT_MOMENTS:
        table[f"{name}_fx [N]"] = result.joint_forces[name][:, 0]
        table[f"{name}_fy [N]"] = result.joint_forces[name][:, 1]
    for k, label in enumerate(("residual_fx [N]", "residual_fy [N]", "residual_mz [Nm]")):
        table[label] = result.hip_residual[:, k]
    return table


def run(args: argparse.Namespace) -> int:
    if args.body != "sagittal7":
        return run_seed_body(args)
    reference = reference_path(args.reference)
    trial = load_trial(TrialRequest.from_arguments(args))
    body = sagittal_body(trial.subject)
    one_plate = None
    if trial.single_plate:   # one plate under both feet: each foot's force from the plate split first
        split = build_plate_split(trial, body)
        split_result = read_plate_split(split, solve_plate_split(split))
        one_plate = {"criterion": split.options.criterion, "double_supports": solve_table(split_result),
                     "skipped": split.skipped}
        trial = trial_with_split(trial, split_result)
    result = inverse_dynamics(body, trial.time, trial.q, trial.qdot, trial.qddot, trial.feet)
    checks = stance_force_from_kinematics(trial.subject, trial.time, trial.q, trial.qdot, trial.qddot, trial.feet)
    window = (float(trial.time[0]), float(trial.time[-1]))
    trajectories = body_trajectories(body, trial.time, trial.q, result.moments, measured_grf(trial), trial.mass_kg,
                                     events_in(trial, window), pelvis_from=trial)
    peaks = {name: {"min_Nm_per_kg": float(np.min(v)) / trial.mass_kg, "max_Nm_per_kg": float(np.max(v)) / trial.mass_kg}
             for name, v in result.moments.items() if np.isfinite(v).all()}
    one_sided = len(trial.marked_sides) < len(SIDES)
    unavailable = {"available": False, "reason": f"only the {', '.join(trial.marked_sides)} leg is marked: this "
                                                 f"check needs both legs' motion and forces"}
    summary = {
        "study": "inverse", "status": "done", "success": True,
        "inputs": {"markers": args.markers, "grf": args.grf, "static": args.static},
        "processing": trial.processing.as_dict(),
        "body_mass_kg": trial.mass_kg, "time_s": list(window), "events": trial.events.as_dict(),
        "marked_sides": list(trial.marked_sides),
        "hip_residual": unavailable if one_sided else
        residual_summary(result, trial.mass_kg, force_complete_mask(trial.feet), body.gravity),
        "moment_range": peaks,
        "stance_force_from_kinematics": unavailable if one_sided else
        {side: check.as_dict() for side, check in checks.items()},
        "seed_vertical_relative_error_pct": SEED_RELATIVE_ERROR_PCT,
        "marker_residual_rms_m": trial.residual_rms, "cutoff_hz": trial.cutoff_hz, "notes": list(trial.notes),
    }
    if one_plate is not None:
        summary["one_plate_split"] = one_plate
    out = Path(args.out)
    write_csv(out / "joint_forces.csv", joint_force_table(result))
    try:
        stride = choose_stride(trial)
    except ValueError:
        stride = None
    cycle_figures = [] if stride is None else gait_cycle_figure_jobs(out, trajectories, stride,
                                                                      strikes_in(trial, stride), reference)
    write_study_outputs(out, trajectories, summary, animate=args.animate, more_figures=cycle_figures)
    for side, check in checks.items():
        print(f"single support {side}: GRF from kinematics vs measured vertical, relative error "
              f"{check.vertical_relative_error_pct:.1f} % (seed 7DOF: {SEED_RELATIVE_ERROR_PCT} %), "
              f"RMSE {check.vertical_rmse_bw_pct:.1f} % BW over {check.samples} samples")
    if one_sided:
        print(f"one side marked ({', '.join(trial.marked_sides)}): hip residual and whole-body checks unavailable; "
              f"results in {args.results.target}")
        return 0
    residual = summary["hip_residual"]
    print(f"hip residual RMS over {residual['samples']} force-complete samples: {residual['fx_rms_N']:.1f} N, {residual['fy_rms_N']:.1f} N, {residual['mz_rms_Nm']:.1f} N·m; "
          f"results in {args.results.target}")
    return 0
