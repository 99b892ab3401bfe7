"""Where the time of `gaitjump track` on subject01's stride goes: import, trial reduction, plate split, criteria
band, tracking build and solve, reports, figures; medians of several runs.

Run: python benchmarks/bench_track_command.py [--repeats 3] [--data ../shared/data]
The command is the one in results/regenerate.sh (subject01 walk1, 0.618-1.853 s, --grf-mode sum). Each repeat
runs `track_command.run` in this process with its stages wrapped in timers, so the figures are the command's own
code; the import of the command and the whole command in a fresh process (`gaitjump track ...`, wall time) are
timed in subprocesses. "without figures" is the whole command less the time spent writing figures and the GIF,
the figure the issue's 2 s goal refers to. A fixed reference workload (`reference_seconds`: building and solving
an SX Rosenbrock chain with IPOPT, the same kinds of work) is timed before each repeat, so that a figure measured
on a loaded machine can be judged by its ratio to it.
"""
from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

from reference_workload import reference_seconds

DATA = Path(os.environ.get("GAITJUMP_SHARED_DATA", Path(__file__).resolve().parents[1] / ".." / "shared" / "data"))
STAGES = {
    "load_trial": "trial reduction (markers, IK, plate)",
    "load_truth": "per-foot plates for the scores",
    "build_plate_split": "plate split: build",
    "solve_plate_split": "plate split: solve",
    "criteria_band": "criteria band",
    "evaluation_table": "split scores",
    "build_gait_tracking": "tracking OCP: declare",
    "read_result": "tracking: read result",
    "classical_comparison": "classical inverse dynamics",
    "write_study_outputs": "study files + figures (gait cycle too)",
}
FIGURE_STAGES = ("write_study_outputs",)


def command_arguments(data: Path, out: Path) -> list[str]:
    folder = data / "gait" / "opensim_subject01"
    return ["track", "--markers", str(folder / "subject01_walk1.trc"), "--grf", str(folder / "subject01_walk1_grf.mot"),
            "--static", str(folder / "subject01_static.trc"), "--mass", "72.6", "--start", "0.618", "--end", "1.853",
            "--grf-mode", "sum", "--out", str(out)]


def timed(name: str, function: Callable, spent: dict[str, float]) -> Callable:
    def wrapper(*args, **kwargs):
        started = time.perf_counter()
        try:
            return function(*args, **kwargs)
        finally:
            spent[name] += time.perf_counter() - started
    return wrapper


def fresh_process(arguments: list[str]) -> float:
    started = time.perf_counter()
    subprocess.run(arguments, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - started


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--data", type=Path, default=DATA)
    args = parser.parse_args()
    from gaitjump.problems.command_line import cli, track_command
    from gaitjump.problems.command_line.result_folder import ResultFolder

    runs: list[dict[str, float]] = []
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "track"
        for repeat in range(args.repeats):
            spent: dict[str, float] = defaultdict(float)
            spent["reference workload"] = reference_seconds()
            originals = {name: getattr(track_command, name) for name in STAGES}
            solutions = []
            solve = track_command.solve_gait_tracking
            for name, function in originals.items():
                setattr(track_command, name, timed(name, function, spent))
            track_command.solve_gait_tracking = lambda tracking: solutions.append(solve(tracking)) or solutions[-1]
            try:
                parsed = cli.build_parser("track").parse_args(command_arguments(args.data, out))
                results = ResultFolder(parsed.out)
                with results:   # as `gaitjump track --out` writes: a staging folder, swapped in at the end
                    parsed.out, parsed.results = results.staging, results
                    started = time.perf_counter()
                    code = track_command.run(parsed)
                    spent["whole run()"] = time.perf_counter() - started
                    if code == 0:
                        results.commit()
            finally:
                for name, function in originals.items():
                    setattr(track_command, name, function)
                track_command.solve_gait_tracking = solve
            if code != 0:
                raise SystemExit(f"gaitjump track exited {code}")
            spent["tracking OCP: transcribe + nlpsol"] = solutions[-1].build_time
            spent["tracking OCP: IPOPT"] = solutions[-1].wall_time
            spent["run() without figures"] = spent["whole run()"] - sum(spent[name] for name in FIGURE_STAGES)
            runs.append(dict(spent))
            print(f"repeat {repeat + 1}: run() {spent['whole run()']:.2f} s, without figures "
                  f"{spent['run() without figures']:.2f} s, {solutions[-1].iterations} IPOPT iterations", flush=True)
        gaitjump = [sys.executable, "-m", "gaitjump.problems.command_line.cli"]
        imports = [fresh_process([sys.executable, "-c", "import gaitjump.problems.command_line.track_command"])
                   for _ in range(args.repeats)]
        helps = [fresh_process(gaitjump + ["--help"]) for _ in range(args.repeats)]
        wholes = [fresh_process(gaitjump + command_arguments(args.data, out)) for _ in range(args.repeats)]
    print(f"\nmedians of {args.repeats} runs [s]")
    for name, label in {**STAGES, "tracking OCP: transcribe + nlpsol": "", "tracking OCP: IPOPT": "",
                        "whole run()": "", "run() without figures": ""}.items():
        print(f"  {label or name:40s} {statistics.median(run.get(name, 0.0) for run in runs):7.2f}")
    figures = statistics.median(sum(run[name] for name in FIGURE_STAGES) for run in runs)
    print(f"  {'import gaitjump.problems.command_line.track_command':40s} {statistics.median(imports):7.2f}  (fresh process)")
    print(f"  {'gaitjump --help':40s} {statistics.median(helps):7.2f}  (fresh process)")
    print(f"  {'gaitjump track (whole command)':40s} {statistics.median(wholes):7.2f}  (fresh process)")
    print(f"  {'whole command less figures':40s} {statistics.median(wholes) - figures:7.2f}  (goal <= 2 s)")
    reference = statistics.median(run["reference workload"] for run in runs)
    print(f"  {'reference workload':40s} {reference:7.2f}  (ratio of run() without figures to it: "
          f"{statistics.median(run['run() without figures'] / run['reference workload'] for run in runs):.1f})")


if __name__ == "__main__":
    main()
