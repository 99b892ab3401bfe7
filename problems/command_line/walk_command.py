"""`gaitjump walk`: predict a subject's walking stride at a prescribed speed (no data needed) and write its report."""
from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from gaitjump import ocp
from gaitjump.models.anthropometry import SEXES
from gaitjump.problems.gait.gait_cycle_figures import gait_cycle_figure_jobs, read_winter_reference, reference_path
from gaitjump.problems.walk.predictive_walking import PredictiveWalk, WalkOptions, predictive_walking
from gaitjump.problems.shared.study_outputs import write_json, write_study_outputs
from gaitjump.problems.walk.walk_continuation import reference_from_winter, track_to_predict
from gaitjump.problems.walk.walk_guesses import GUESS_LADDER, Attempt, solve_with_ladder, winter_sketch_reference
from gaitjump.problems.walk.walk_report import newton_residual, walk_trajectories, winter_validation

HELP = ("predict a walking stride at a prescribed average speed (torque-driven, smooth ground contact, free stride "
        "time and length) and write its report against Winter's normal adults")
DEFAULTS = WalkOptions()


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--speed", type=float, default=DEFAULTS.speed, help=f"average speed in m/s (default {DEFAULTS.speed})")
    parser.add_argument("--mass", type=float, default=DEFAULTS.mass_kg, help=f"body mass in kg (default {DEFAULTS.mass_kg})")
    parser.add_argument("--height", type=float, default=DEFAULTS.height_m,
                        help=f"standing height in m (default {DEFAULTS.height_m})")
    parser.add_argument("--sex", default=DEFAULTS.sex, help=f"one of {', '.join(SEXES)} (default {DEFAULTS.sex})")
    parser.add_argument("--symmetric", action="store_true",
                        help="a left-right symmetric half stride instead of a whole stride")
    parser.add_argument("--nodes", type=int, default=None,
                        help=f"mesh intervals of the simulated stretch (default {DEFAULTS.intervals} for a stride, "
                             "half as many for --symmetric)")
    parser.add_argument("--guess", default=None,
                        help=f"start from one rung of the guess ladder ({', '.join(GUESS_LADDER)}) instead of trying "
                             "them in turn")
    parser.add_argument("--continuation", action="store_true",
                        help="start from a stride tracking Winter's normal angles (the --reference file, else the "
                             "built-in sketch of them) and lower the tracking weight to zero over warm-started solves")
    parser.add_argument("--reference", default=None,
                        help="Winter_normal.csv for the validation and figures (default: ../shared/data/reference)")
    parser.add_argument("--no-animation", action="store_true", help="skip the stick-figure GIF")
    parser.add_argument("--out", type=Path, required=True, help="output folder (created if missing)")


def walk_options(args: argparse.Namespace) -> WalkOptions:
    """Validated options from the command line (one clear line per bad value)."""
    if args.sex not in SEXES:
        raise ValueError(f"--sex must be one of {', '.join(SEXES)}; got {args.sex!r}")
    if not 0.1 <= args.speed <= 3.0:
        raise ValueError(f"--speed must be a walking speed from 0.1 to 3.0 m/s; got {args.speed}")
    if args.guess is not None and args.guess not in GUESS_LADDER:
        raise ValueError(f"--guess must be one of {', '.join(GUESS_LADDER)}; got {args.guess!r}")
    nodes = args.nodes if args.nodes is not None else DEFAULTS.intervals // (2 if args.symmetric else 1)
    if nodes < 10:
        raise ValueError(f"--nodes must be at least 10; got {nodes}")
    return WalkOptions(speed=args.speed, mass_kg=args.mass, height_m=args.height, sex=args.sex,
                       symmetric=args.symmetric, intervals=nodes)


def walk_summary(walk: PredictiveWalk, solution: ocp.Solution, attempts: list[Attempt], build_s: float,
                 validation: dict[str, Any] | None, newton: dict[str, Any] | None) -> dict[str, Any]:
    """summary.json: status, timing, the named objective terms, stride figures, validation and Newton's check."""
    options = walk.options
    stride_time = solution.duration(walk.phase) / options.simulated_fraction if solution.success else None
    return {
        "study": walk.problem.name, **solution.stats().as_dict(), "declare_time_s": build_s,
        "terms": dict(solution.terms) if solution.success else None,
        "guess_attempts": [vars(a) for a in attempts],
        "subject": {"mass_kg": options.mass_kg, "height_m": options.height_m, "sex": options.sex},
        "speed_mps": options.speed, "symmetric": options.symmetric, "intervals": options.intervals,
        "scheme": options.scheme, "ground": vars(options.ground),
        "stride_time_s": stride_time,
        "stride_length_m": None if stride_time is None else options.speed * stride_time,
        "cadence_steps_per_min": None if stride_time is None else 120.0 / stride_time,
        "validation_against_winter": validation, "newton_check": newton,
    }


def run(args: argparse.Namespace) -> int:
    started = time.perf_counter()
    options = walk_options(args)
    reference_file = reference_path(args.reference)
    walk = predictive_walking(options)
    build_s = time.perf_counter() - started
    if args.continuation:
        tracked = reference_from_winter(reference_file) if reference_file is not None else winter_sketch_reference()
        steps = track_to_predict(options, tracked)
        walk, solution = steps[-1].walk, steps[-1].solution
        attempts = [Attempt(f"tracking weight {step.tracking_weight:g}", step.solution.success, step.solution.status,
                            step.solution.iterations, step.solution.wall_time) for step in steps]
    else:
        ladder = GUESS_LADDER if args.guess is None else (args.guess,)
        solution, attempts = solve_with_ladder(walk, ladder)
    if not solution.success:
        write_json(args.out / "summary.json", walk_summary(walk, solution, attempts, build_s, None, None))
        print(f"predictive walking: solve failed ({solution.message}); see {args.results.failure_summary}")
        return 1
    trajectories = walk_trajectories(walk, solution)
    reference = read_winter_reference(reference_file) if reference_file is not None else None
    validation = winter_validation(trajectories, reference, options.speed)
    summary = walk_summary(walk, solution, attempts, build_s, validation, newton_residual(walk, solution))
    left = trajectories.events.get("left strike")
    cycle_figures = gait_cycle_figure_jobs(args.out, trajectories,
                                           (float(trajectories.time[0]), float(trajectories.time[-1])),
                                           {"r": 0.0, "l": left}, reference_file)
    write_study_outputs(args.out, trajectories, summary, animate=not args.no_animation, more_figures=cycle_figures)
    summary["wall_time_s"] = time.perf_counter() - started
    write_json(args.out / "summary.json", summary)
    peaks = validation["vertical_grf_bw"]
    grf = ", ".join(f"{side} {p['first_peak']:.2f} / {p['trough']:.2f} / {p['second_peak']:.2f}" for side, p in peaks.items())
    print(f"predictive walking at {options.speed:.2f} m/s: stride {summary['stride_length_m']:.2f} m in "
          f"{summary['stride_time_s']:.3f} s ({summary['cadence_steps_per_min']:.0f} steps/min), vertical GRF peak / "
          f"trough / peak {grf} BW; solved in {solution.wall_time:.1f} s, "
          f"{solution.iterations} iterations ({attempts[-1].guess} guess), {summary['wall_time_s']:.1f} s in all; "
          f"files in {args.results.target}")
    return 0
