"""`gaitjump track`: fit muscle-free joint moments to a measured window as a multi-phase OCP. With one plate under
both feet (a one-plate file, --merge-plates, or --grf-mode sum) each foot's force is first found by the plate split
(`plate_split`) and then tracked; writes the study files and, where the file has per-foot plates, the split's and
the tracking's errors against them."""
from __future__ import annotations

import argparse
from pathlib import Path

from gaitjump.models.sagittal_body import sagittal_body
from gaitjump.problems.gait.gait_cycle_figures import gait_cycle_figure_jobs, reference_path
from gaitjump.problems.command_line.gait_trial import (
    add_trial_arguments,
    body_trajectories,
    check_window_arguments,
    choose_stride,
    events_in,
    TrialRequest,
    load_trial,
    load_truth,
    strikes_in,
)
from gaitjump.problems.gait.gait_tracking import (
    CONTACT_MODELS,
    GRF_MODES,
    TrackingOptions,
    build_gait_tracking,
    read_result,
    solve_gait_tracking,
)
from gaitjump.problems.gait.gait_tracking_report import (
    classical_comparison,
    contact_deviation_mm,
    hip_residual,
    objective_terms,
    phase_table,
    side_by_side,
    split_report,
    tracking_rms,
)
from gaitjump.problems.split.plate_split import SPLIT_CRITERIA as PLATE_SPLIT_CRITERIA
from gaitjump.problems.split.plate_split import (
    SplitOptions,
    build_plate_split,
    read_plate_split,
    solve_plate_split,
    trial_with_split,
)
from gaitjump.problems.split.split_report import criteria_band, evaluation_table, score_lines, solve_table, stance_table
from gaitjump.problems.shared.study_outputs import write_csv, write_json, write_study_outputs


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_trial_arguments(parser)
    parser.add_argument("--start", type=float, default=None,
                        help="window start in s (default: the first stride whose forces are all known, else the "
                             "longest span over which the plates are loaded and every foot's force is known)")
    parser.add_argument("--end", type=float, default=None, help="window end in s")
    parser.add_argument("--grf-mode", default="sum", choices=GRF_MODES,
                        help="sum: the file's plates merged into one under both feet, each foot's force found by the "
                             "plate split, then tracked; per-foot: each foot's plate tracked; none: kinematics only")
    parser.add_argument("--split-criterion", default=SplitOptions.criterion, choices=PLATE_SPLIT_CRITERIA,
                        help="what decides the one-plate split within the plate's equations")
    parser.add_argument("--contact", default=TrackingOptions.contact, choices=CONTACT_MODELS,
                        help="soft: grounded points penalised in units of 5 mm; rigid: held exactly")
    parser.add_argument("--friction", type=float, default=TrackingOptions.friction, help="friction coefficient mu")
    parser.add_argument("--intervals", type=int, default=TrackingOptions.intervals, help="mesh intervals over the stride")
    parser.add_argument("--max-iter", type=int, default=TrackingOptions.max_iter, help="IPOPT iteration limit")
    parser.add_argument("--belt-speed", type=float, default=None,
                        help="treadmill belt speed in m/s, >= 0 with the belt moving backward (default: detected "
                             "from the stance feet; 0 overground)")
    parser.add_argument("--no-band", action="store_true",
                        help="with one plate, skip the split with the other criterion (non-uniqueness band)")
    parser.add_argument("--reference", default=None, help="Winter_normal.csv for the figures (default: the copy shipped with gaitjump)")
    parser.add_argument("--animate", action="store_true", help="also write a stick-figure animation (GIF)")


def run(args: argparse.Namespace) -> int:
    check_window_arguments(args.start, args.end)
    if args.belt_speed is not None and not args.belt_speed >= 0:
        raise ValueError(f"--belt-speed: expected a speed >= 0 m/s (the belt moving backward), got {args.belt_speed}")
    reference = reference_path(args.reference)
    request = TrialRequest.from_arguments(args, merge_plates=True if args.grf_mode == "sum" else None)
    trial = load_trial(request)
    body = sagittal_body(trial.subject)
    one_plate: dict[str, object] | None = None
    truth = None
    if trial.single_plate and args.grf_mode != "none":
        split_options = SplitOptions(criterion=args.split_criterion)
        split = build_plate_split(trial, body, split_options)
        split_result = read_plate_split(split, solve_plate_split(split))
        one_plate = {"criterion": split_options.criterion, "double_supports": solve_table(split_result),
                     "skipped": split.skipped, "stances": stance_table(trial)}
        if not args.no_band and split_result.solves:
            one_plate["criteria_band"] = criteria_band(trial, body, split_options, split_result, split=split)
        truth = load_truth(request, trial.mass_kg, kinematics_from=trial)
        if truth is not None:
            one_plate["split_against_per_foot_plates"] = evaluation_table(split, split_result, trial, truth, body)
        trial = trial_with_split(trial, split_result)
    window = choose_stride(trial, args.start, args.end)
    ocp_mode = "per-foot" if one_plate is not None else args.grf_mode
    options = TrackingOptions(grf_mode=ocp_mode, friction=args.friction, contact=args.contact,
                              intervals=args.intervals, belt_speed=args.belt_speed, max_iter=args.max_iter)
    tracking = build_gait_tracking(trial, body, window, options)
    solution = solve_gait_tracking(tracking)
    out = Path(args.out)
    summary: dict[str, object] = {
        "study": "track", **solution.stats().as_dict(),
        "objective_terms": objective_terms(tracking, solution.terms) if solution.success else None,
        "grf_mode": args.grf_mode, "single_plate": trial.single_plate,
        "friction": options.friction, "contact": options.contact, "window_s": list(window),
        "belt_speed_m_s": tracking.plan.belt_speed,
        "nodes": sum(phase.intervals for _, phase in tracking.phases) + 1, "phases": phase_table(tracking),
        "body_mass_kg": trial.mass_kg, "inputs": {"markers": args.markers, "grf": args.grf, "static": args.static},
        "processing": trial.processing.as_dict(),
        "notes": list(trial.notes),
    }
    if one_plate is not None:
        summary["one_plate_split"] = one_plate
    if not solution.success:
        summary["reason"] = f"IPOPT: {solution.status}: {solution.message}"
        write_json(out / "summary.json", summary)
        print(f"gaitjump track: solve failed ({solution.status}); summary in {args.results.failure_summary}")
        return 1
    result = read_result(tracking, solution)
    summary["tracking_rms"] = tracking_rms(result, trial, options.grf_mode)
    summary["hip_residual"] = hip_residual(result, trial.mass_kg)
    summary["contact_deviation_mm"] = contact_deviation_mm(tracking, solution.terms)
    comparison = classical_comparison(tracking, result, trial)
    summary["classical_inverse_dynamics"] = {key: value for key, value in comparison.items() if key != "classical_moments"}
    if truth is not None:
        summary["tracked_against_per_foot_plates"] = split_report(tracking, result, truth)
    trajectories = body_trajectories(body, result.time, result.q, result.moments, result.grf, trial.mass_kg,
                                     events_in(trial, window), pelvis_from=trial)
    write_csv(out / "moments_vs_classical.csv", side_by_side(result, comparison["classical_moments"], trial.mass_kg))
    write_study_outputs(out, trajectories, summary, animate=args.animate, more_figures=gait_cycle_figure_jobs(
        out, trajectories, window, strikes_in(trial, window), reference))
    angles = summary["tracking_rms"]["joint_angles_max"]["rms"]
    print(f"gaitjump track: {solution.status} in {solution.iterations} iterations, {solution.wall_time:.2f} s; "
          f"window {window[0]:.3f}-{window[1]:.3f} s; worst joint angle RMS {angles:.2f} deg; results in {args.results.target}")
    if one_plate is not None and "split_against_per_foot_plates" in one_plate:
        print("\n".join(score_lines(one_plate["split_against_per_foot_plates"], "one-plate split ")))
    if truth is not None:
        tracked = summary["tracked_against_per_foot_plates"]
        print(f"tracked per-foot vertical GRF in double support against the per-foot plates: "
              f"{tracked['optimised_bw_pct']:.1f} % BW RMSE")
    return 0
