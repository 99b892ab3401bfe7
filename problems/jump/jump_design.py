"""Design sweeps of the standing long jump with a device: distance against peak torque per joint and device kind.

A sweep is a grid of device joints (a joint, a comma-joined set, or `all`), kinds and peak torques per leg. The
nominal jump (zero capacity: every joint's first row) is solved once from the standing guess; every other grid point
is solved from its nearest solved neighbour: the same joint and kind at the next lower peak torque, the first from
the nominal jump (`jump_device.solve_from`). Each joint and kind is one chain of such solves, and the chains run in
parallel on the project's executor (`batch.executor`: worker processes, one BLAS thread and one solver at a time
each; a chain's points are one NLP with other bounds, so they share one solver). A failed point is kept in the
table with its status and no numbers, and the next point of its chain starts from the last one solved.

The default grid (hip, knee, ankle, all x 0:100:25 N m per leg, active devices) runs on the 8-interval mesh
(DESIGN_INTERVALS): docs/exoskeleton.md gives its wall time here and how its distances and gains compare with the
16-interval jump's.
"""
from __future__ import annotations

import csv
import io
import math
import time
import tomllib
from dataclasses import dataclass, field, fields, replace
from functools import partial
from pathlib import Path
from typing import Any


from gaitjump.problems.shared.study_figures import pyplot
from gaitjump import ocp
from gaitjump.ocp.ipopt import ReportingPlace
from gaitjump.models.exoskeleton import DEVICE_JOINTS, DEVICE_KINDS, JointDevice
from gaitjump.problems.jump.jump_device import design_parameters, jump_with_device, solve_from
from gaitjump.problems.jump.jump_report import jump_summary, jump_trajectories
from gaitjump.problems.batch.executor import executor_for, one_at_a_time, run_tasks, stop_now
from gaitjump.problems.batch.process_map import available_workers
from gaitjump.problems.jump.standing_long_jump import JumpOptions, standing_long_jump
from gaitjump.files import write_atomic
from gaitjump.problems.shared.study_outputs import write_json

DESIGN_INTERVALS = 8
"""Mesh intervals of the sweep's heel-off and flight phases (the flat-foot phase gets 3): the coarsest mesh on which
every point of the default grid converged from its neighbour and all but the two largest 'all' devices were
resolved (BALLISTIC_TOLERANCE); on 6 intervals two ankle points failed and three 'all' points were not resolved, on
4 the whole ankle chain failed (docs/exoskeleton.md)."""

DEFAULT_JOINTS: tuple[str, ...] = ("hip", "knee", "ankle", "all")
DEFAULT_PEAK_TORQUES: tuple[float, ...] = (0.0, 25.0, 50.0, 75.0, 100.0)
SWEEP_OUTPUT_NAMES = ("sweep.csv", "sweep.png", "summary.json")

BALLISTIC_TOLERANCE = 0.01
"""Largest relative difference between a solved flight's duration and the ballistic flight time of its take-off
state [-] for a point to count as resolved by its mesh: on the 4-interval mesh a 100 N m hip device reached 3.49 m
with a flight 30 % longer than ballistic (the collocated dynamics hold at the collocation points only, and the
device's fast swings slipped between them); on the 8-interval mesh the same device's flight was ballistic within
0.1 % and its distance 2.28 m."""


def parse_joint_label(label: str) -> tuple[str, ...]:
    """'ankle', 'hip+knee' or 'all' as device joints (DEVICE_JOINTS order)."""
    joints = DEVICE_JOINTS if label == "all" else tuple(part for part in label.split("+") if part)
    if not joints or any(joint not in DEVICE_JOINTS for joint in joints) or len(set(joints)) != len(joints):
        raise ValueError(f"joints: expected {', '.join(DEVICE_JOINTS)}, all, or joints joined by '+', got {label!r}")
    return tuple(joint for joint in DEVICE_JOINTS if joint in joints)


def parse_torques(text: str) -> tuple[float, ...]:
    """'0:100:25' (start:stop:step, stop included) or '0,40,100' as peak torques [N m]."""
    try:
        if ":" in text:
            start, stop, step = (float(part) for part in text.split(":"))
            if not step > 0 or stop < start:
                raise ValueError
            count = int(math.floor((stop - start) / step + 1e-9)) + 1
            values = tuple(start + k * step for k in range(count))
        else:
            values = tuple(float(part) for part in text.split(",") if part.strip())
    except ValueError:
        raise ValueError(f"peak torque: expected start:stop:step (step > 0) or a comma list in N m, got {text!r}") from None
    if not values or any(not (math.isfinite(v) and v >= 0) for v in values):
        raise ValueError(f"peak torque: expected values >= 0 N m, got {text!r}")
    return tuple(sorted(set(values)))


@dataclass(frozen=True)
class SweepSpec:
    """A design grid: joint labels (`parse_joint_label`), device kinds, peak torques per leg [N m]; the jump's mesh
    (`intervals`) and subject (`mass_kg`, `height_m`, `sex`, `strength_factor`), the devices' `extension_only` and
    `mirrored` choices, and the number of worker processes."""

    joints: tuple[str, ...] = DEFAULT_JOINTS
    kinds: tuple[str, ...] = ("active",)
    peak_torques: tuple[float, ...] = DEFAULT_PEAK_TORQUES
    intervals: int = DESIGN_INTERVALS
    workers: int = field(default_factory=lambda: min(2, available_workers()))
    extension_only: bool = False
    mirrored: bool = True
    mass_kg: float = JumpOptions.mass_kg
    height_m: float = JumpOptions.height_m
    sex: str = JumpOptions.sex
    strength_factor: float = JumpOptions.strength_factor

    def __post_init__(self) -> None:
        for label in self.joints:
            parse_joint_label(label)
        unknown = [kind for kind in self.kinds if kind not in DEVICE_KINDS]
        if unknown or not self.kinds:
            raise ValueError(f"kinds: expected some of {', '.join(DEVICE_KINDS)}, got {list(self.kinds)}")
        if not self.peak_torques or any(not (math.isfinite(v) and v >= 0) for v in self.peak_torques):
            raise ValueError(f"peak torques: expected values >= 0 N m, got {list(self.peak_torques)}")
        if self.workers < 1:
            raise ValueError(f"workers: expected at least 1, got {self.workers}")
        JumpOptions(mass_kg=self.mass_kg, height_m=self.height_m, sex=self.sex, intervals=self.intervals,
                    strength_factor=self.strength_factor)

    def jump_options(self) -> JumpOptions:
        """The nominal jump's options."""
        return JumpOptions(mass_kg=self.mass_kg, height_m=self.height_m, sex=self.sex, intervals=self.intervals,
                           strength_factor=self.strength_factor)

    def device(self, label: str, kind: str, peak_torque: float) -> JointDevice:
        """The device of one grid point."""
        return JointDevice(kind=kind, joints=parse_joint_label(label), peak_torque=peak_torque,  # type: ignore[arg-type]
                           extension_only=self.extension_only, mirrored=self.mirrored)


TOML_KEYS = {"joints", "kinds", "peak_torque", "intervals", "workers", "extension_only", "mirrored", "mass_kg",
             "height_m", "sex", "strength_factor"}


def spec_from_toml(path: Path) -> SweepSpec:
    """A SweepSpec from a TOML file: `joints = ["hip", "all"]`, `kinds = ["active"]`, `peak_torque = "0:100:25"` (or
    a list of numbers), and optionally intervals, workers, extension_only, mirrored, mass_kg, height_m, sex,
    strength_factor."""
    try:
        content = tomllib.loads(Path(path).read_text())
    except tomllib.TOMLDecodeError as error:
        raise ValueError(f"{path}: not valid TOML ({error})") from None
    unknown = sorted(set(content) - TOML_KEYS)
    if unknown:
        raise ValueError(f"{path}: unknown key {unknown[0]!r}; expected some of {', '.join(sorted(TOML_KEYS))}")
    values: dict[str, Any] = {key: content[key] for key in content if key != "peak_torque"}
    for key in ("joints", "kinds"):
        if key in values:
            if not isinstance(values[key], list) or not all(isinstance(v, str) for v in values[key]):
                raise ValueError(f"{path}: {key} must be a list of strings, got {values[key]!r}")
            values[key] = tuple(values[key])
    if "peak_torque" in content:
        torque = content["peak_torque"]
        values["peak_torques"] = parse_torques(torque if isinstance(torque, str) else ",".join(str(v) for v in torque))
    try:
        return SweepSpec(**values)
    except TypeError as error:
        raise ValueError(f"{path}: {error}") from None


@dataclass(frozen=True)
class PointResult:
    """One solved (or failed) grid point: its design, the solve's status, and the jump's figures (None on failure).
    `started_from` names the neighbour it was solved from; `solve_time_s` counts building the NLP and solving."""

    joint: str
    kind: str
    peak_torque: float
    status: str
    success: bool
    iterations: int
    solve_time_s: float
    started_from: str
    cpu_time_s: float = 0.0
    distance_m: float | None = None
    gain_m: float | None = None
    takeoff_velocity_mps: float | None = None
    takeoff_angle_deg: float | None = None
    ballistic_error: float | None = None
    design: dict[str, list[float]] = field(default_factory=dict)

    @property
    def resolved(self) -> bool:
        """Solved, and its flight ballistic within BALLISTIC_TOLERANCE (the mesh resolves the motion)."""
        return self.success and self.ballistic_error is not None and self.ballistic_error <= BALLISTIC_TOLERANCE


def _point(joint: str, kind: str, peak: float, solution: ocp.Solution, elapsed: tuple[float, float], started_from: str,
           nominal_distance: float | None, figures: dict[str, Any] | None,
           design: dict[str, list[float]] | None = None) -> PointResult:
    wall, cpu = elapsed
    if not solution.success or figures is None:
        return PointResult(joint, kind, peak, solution.status, False, solution.iterations, wall, started_from, cpu)
    distance = float(figures["distance_m"])
    ballistic = abs(figures["ballistic_flight_time_s"] / figures["flight_time_s"] - 1.0)
    return PointResult(joint, kind, peak, solution.status, True, solution.iterations, wall, started_from, cpu, distance,
                       None if nominal_distance is None else distance - nominal_distance,
                       float(figures["takeoff_velocity_mps"]), float(figures["takeoff_angle_deg"]), ballistic,
                       design or {})


def _figures(jump: Any, solution: ocp.Solution) -> dict[str, Any] | None:
    if not solution.success:
        return None
    return jump_summary(jump, solution, jump_trajectories(jump, solution), "neighbour")


@dataclass(frozen=True)
class ChainTask:
    """One chain of a sweep for a worker: the spec, its joint and kind, the rising peak torques, the nominal jump
    (its first neighbour) and the nominal distance."""

    spec: SweepSpec
    joint: str
    kind: str
    peak_torques: tuple[float, ...]
    nominal: ocp.Solution
    nominal_distance: float
    reports: ReportingPlace = ReportingPlace()


def solve_chain(task: ChainTask) -> list[PointResult]:
    """Solve a chain's points in order of rising peak torque, each from the last one solved (first the nominal); a
    point that fails from its neighbour is tried once more from the nominal jump, the next nearest. The points of a
    chain are one NLP with other bounds, so they share one solver (`ocp.ipopt`); their neighbour's multipliers are
    not taken (docs/exoskeleton.md: on the 8-interval mesh that failed at the ankle and was no faster elsewhere)."""
    with task.reports.enter():
        return _solve_chain(task)


def _solve_chain(task: ChainTask) -> list[PointResult]:
    start, start_name = task.nominal, "nominal"
    results = []
    for peak in task.peak_torques:
        begun, cpu = time.perf_counter(), time.process_time()
        jump = jump_with_device(task.spec.jump_options(), task.spec.device(task.joint, task.kind, peak))
        solution = solve_from(jump, start)
        if not solution.success and start is not task.nominal:
            solution, start_name = solve_from(jump, task.nominal), f"nominal (after failing from {start_name})"
        figures = _figures(jump, solution)
        elapsed = (time.perf_counter() - begun, time.process_time() - cpu)
        results.append(_point(task.joint, task.kind, peak, solution, elapsed, start_name,
                              task.nominal_distance, figures, design_parameters(jump, solution) if figures else None))
        if solution.success:
            start, start_name = solution, f"{task.joint} {task.kind} {peak:g} N m"
    return results


def solve_nominal(spec: SweepSpec, reports: ReportingPlace = ReportingPlace()) -> tuple[ocp.Solution, PointResult]:
    """The sweep's nominal jump from the standing guess, and its row."""
    begun, cpu = time.perf_counter(), time.process_time()
    jump = standing_long_jump(spec.jump_options())
    with reports.enter():
        solution = jump.solve("standing")
    row = _point("none", "none", 0.0, solution, (time.perf_counter() - begun, time.process_time() - cpu),
                 "standing guess", None, _figures(jump, solution))
    return solution, replace(row, gain_m=0.0) if row.success else row


def _chain_error(task: ChainTask, error: BaseException) -> list[PointResult]:
    status = f"error: {type(error).__name__}: {' '.join(str(error).split())[:200]}"
    return [PointResult(task.joint, task.kind, peak, status, False, 0, 0.0, "none") for peak in task.peak_torques]


def _solve_chains(executor: Any, tasks: list[ChainTask]) -> list[list[PointResult]]:
    """Every chain on the executor; a chain whose worker raised or died gets its points as failed rows."""
    rows: list[list[PointResult]] = [[] for _ in tasks]
    for done in run_tasks(executor, solve_chain, tasks):
        rows[done.index] = done.result if done.error is None else _chain_error(tasks[done.index], done.error)
    return rows


@dataclass(frozen=True)
class SweepResult:
    """The nominal jump, every grid point in spec order, and the wall times [s] of the nominal and of the whole."""

    spec: SweepSpec
    nominal: PointResult
    points: list[PointResult]
    nominal_time_s: float
    wall_time_s: float


def run_sweep(spec: SweepSpec) -> SweepResult:
    """The nominal jump, then every chain in parallel (heaviest, 'all', first); zero-capacity points are the nominal.
    Everything runs on the project's executor (`batch.executor`: worker processes with one BLAS thread each, the
    nominal jump on one of them too, so that every distance and gain comes from the same arithmetic)."""
    begun = time.perf_counter()
    chains = [(joint, kind) for joint in spec.joints for kind in spec.kinds]
    chains.sort(key=lambda chain: -len(parse_joint_label(chain[0])))
    positive = tuple(p for p in spec.peak_torques if p > 0)
    results: dict[tuple[str, str], list[PointResult]] = {}
    workers = min(spec.workers, max(1, len(chains) if positive else 1))
    reports = ReportingPlace.here()   # the workers' solves log and show progress where the caller's do
    with executor_for(workers, preload=("gaitjump.problems.jump.jump_design",)) as executor:
        try:
            nominal, nominal_row = executor.submit(one_at_a_time, partial(solve_nominal, reports=reports), spec).result()
            nominal_time = time.perf_counter() - begun
            if nominal_row.success and positive:
                tasks = [ChainTask(spec, joint, kind, positive, nominal, float(nominal_row.distance_m or 0.0),
                                   reports) for joint, kind in chains]
                results = dict(zip(chains, _solve_chains(executor, tasks)))
        except KeyboardInterrupt:
            stop_now(executor)
            raise
    points = []
    for joint in spec.joints:
        for kind in spec.kinds:
            chain = iter(results.get((joint, kind), []))
            for peak in spec.peak_torques:
                if peak == 0:
                    points.append(replace(nominal_row, joint=joint, kind=kind, solve_time_s=0.0, cpu_time_s=0.0,
                                          started_from="nominal"))
                elif nominal_row.success:
                    points.append(next(chain))
                else:
                    points.append(PointResult(joint, kind, peak, "not solved: the nominal jump failed", False, 0, 0.0,
                                              "none"))
    return SweepResult(spec, nominal_row, points, nominal_time, time.perf_counter() - begun)


def sweep_table(result: SweepResult) -> dict[str, list[Any]]:
    """sweep.csv's columns: the design, the jump's figures (empty on failure), the solve's status and cost."""
    columns: dict[str, list[Any]] = {name: [] for name in (
        "joint", "kind", "peak_torque [N*m]", "distance [m]", "gain [m]", "takeoff_velocity [m/s]",
        "takeoff_angle [deg]", "status", "resolved", "ballistic_error [-]", "iterations", "solve_time [s]",
        "cpu_time [s]", "started_from")}
    for point in result.points:
        for name, value in zip(columns, (point.joint, point.kind, point.peak_torque, point.distance_m, point.gain_m,
                                         point.takeoff_velocity_mps, point.takeoff_angle_deg, point.status,
                                         point.resolved, point.ballistic_error, point.iterations, point.solve_time_s,
                                         point.cpu_time_s, point.started_from)):
            columns[name].append(value)
    return columns


def write_sweep_table(path: Path, result: SweepResult) -> Path:
    """sweep.csv (text and numbers mixed, so written here rather than by study_outputs.write_csv)."""
    columns = sweep_table(result)
    rows = zip(*columns.values())

    def cell(value: Any) -> str:
        if value is None:
            return ""
        return f"{value:.6g}" if isinstance(value, float) else str(value)

    buffer = io.StringIO()
    table = csv.writer(buffer, lineterminator="\n")
    table.writerow(columns)
    table.writerows([cell(value) for value in row] for row in rows)
    return write_atomic(path, lambda f: f.write(buffer.getvalue()))


def plot_sweep(path: Path, result: SweepResult) -> Path:
    """Distance gain against peak torque per joint and kind (failed points left out, points whose flight the mesh does
    not resolve as open circles)."""
    plt = pyplot()
    figure, axis = plt.subplots(figsize=(6, 4))
    for joint in result.spec.joints:
        for kind in result.spec.kinds:
            rows = [p for p in result.points if p.joint == joint and p.kind == kind and p.success]
            line, = axis.plot([p.peak_torque for p in rows], [p.gain_m for p in rows], "-",
                              label=joint if len(result.spec.kinds) == 1 else f"{joint} {kind}")
            for point in rows:
                axis.plot(point.peak_torque, point.gain_m, "o", color=line.get_color(),
                          markerfacecolor=line.get_color() if point.resolved else "none")
    axis.axhline(0.0, color="k", lw=0.5)
    axis.set_xlabel("device peak torque per leg [N m]")
    axis.set_ylabel("distance gain [m]")
    nominal = result.nominal.distance_m
    axis.set_title(f"standing long jump, nominal {nominal:.3f} m ({result.spec.intervals}-interval mesh)"
                   if nominal is not None else "standing long jump", fontsize=9)
    axis.legend(fontsize=8)
    figure.tight_layout()
    written = write_atomic(path, lambda f: figure.savefig(f, format="png", dpi=110), binary=True)
    plt.close(figure)
    return written


def sweep_summary(result: SweepResult) -> dict[str, Any]:
    """summary.json of a sweep: its spec, the nominal jump, the timing and every point."""
    return {
        "study": "design_jump", "spec": {f.name: getattr(result.spec, f.name) for f in fields(result.spec)},
        "success": all(point.success for point in result.points),
        "nominal": {**vars(result.nominal), "resolved": result.nominal.resolved}, "nominal_time_s": result.nominal_time_s, "wall_time_s": result.wall_time_s,
        "solves": 1 + sum(1 for p in result.points if p.peak_torque > 0),
        "cpu_time_s": result.nominal.cpu_time_s + sum(p.cpu_time_s for p in result.points),
        "ballistic_tolerance": BALLISTIC_TOLERANCE,
        "points": [{**vars(point), "resolved": point.resolved} for point in result.points],
    }


def write_sweep_outputs(out_dir: Path, result: SweepResult) -> list[Path]:
    """sweep.csv, sweep.png and, last, summary.json."""
    out_dir = Path(out_dir)
    for name in SWEEP_OUTPUT_NAMES:
        (out_dir / name).unlink(missing_ok=True)
    written = [write_sweep_table(out_dir / "sweep.csv", result)]
    if result.nominal.success:
        written.append(plot_sweep(out_dir / "sweep.png", result))
    written.append(write_json(out_dir / "summary.json", sweep_summary(result)))
    return written
