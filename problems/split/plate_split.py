"""Per-foot ground reaction from one force plate under both feet: each double support resolved by optimisation.

While both feet stand on one plate it records the total vertical force F and the total centre of pressure X. At
every plate sample of a double support, from the leading foot's strike to the trailing foot's off, with the share
s of F carried by the trailing foot and the two feet's centres of pressure x_t, x_l:

    s x_t + (1 - s) x_l = X,     0 <= s <= 1,

one equation for three unknowns. What closes it is what the plate saw just before and just after: the trailing
foot alone (s = 1, x_t = X) over `fit_s` before the strike and the leading foot alone (s = 0, x_l = X) over `fit_s`
after the off are part of the problem, and

- each foot's force is smooth across the other foot's event: the second differences of s F over the trailing
  foot's part (single support before, double support) and of (1 - s) F over the leading foot's (double support,
  single support after) are penalised, so each force leaves or enters the double support with the value and
  slope the plate measured it with;
- each foot's COP lies under its own sole as the markers place it through the body's heel and MTP points (the
  loading foot's under its heel and midfoot, the unloading foot's under its forefoot and toes,
  `SOLE_REGIONS`), and moves forward relative to the floor, as a COP does from heel to toe;
- with the criterion "cop-continuity" (the default) each foot's COP is kept near the straight-line continuation
  of its own single-support path, in units of `cop_scale_m`: the assumption of Davis & Cavanagh (1993, J Biomech
  26:593) that a foot's COP goes on as it was going, made a soft prior instead of a rule. "force-smooth" keeps
  only the force smoothness; the spread between the criteria is the non-uniqueness band.

The problem is an estimation on the plate's own samples (constraints at every sample, no collocation), written in
CasADi SX and solved by IPOPT, one small NLP per double support. Horizontal forces follow the vertical split: each
foot's Fx/Fy continues its single-support straight line, and what the total still differs by is shared in
proportion to vertical load. The feet add up to the plate exactly, force and COP.
"""
from __future__ import annotations

import time as clock
from dataclasses import dataclass, field, replace

import casadi as ca
import numpy as np

from gaitjump.measurements.foot_contact import Stance
from gaitjump.measurements.events import FootForce
from gaitjump.measurements.reduction import FootGround, PlateTotal, SagittalTrial, ground_on_times
from gaitjump.measurements.single_plate import coverage, force_complete
from gaitjump.models.sagittal_body import SagittalBody
from gaitjump.ocp.ipopt import interruptible
from gaitjump.problems.gait.gait_contact_plan import point_tracks

SPLIT_CRITERIA = ("cop-continuity", "force-smooth")
SIDES = ("r", "l")
SOLE_REGIONS = {"loading": (-0.2, 0.55), "unloading": (-0.2, 0.6)}
"""Where each foot's COP may lie in a double support, in foot lengths: the loading foot's from its heel point, the
unloading foot's from its MTP point. On the 20 double supports of the shared recordings (five labs) the measured
COPs lie within -0.14..0.44 and -0.07..0.50 of these (docs/plate_split.md); the regions only keep the solution
off absurd places, the criterion decides within them."""
LOADED_N = 20.0


@dataclass(frozen=True)
class SplitOptions:
    """Choices of the split; `regions` as in SOLE_REGIONS."""

    criterion: str = "cop-continuity"
    fit_s: float = 0.03
    cop_scale_m: float = 0.0005
    cop_weight: float = 1.0
    regions: dict[str, tuple[float, float]] = field(default_factory=lambda: dict(SOLE_REGIONS))
    tolerance: float = 1e-8
    max_iter: int = 1000

    def __post_init__(self) -> None:
        if self.criterion not in SPLIT_CRITERIA:
            raise ValueError(f"split criterion: expected one of {', '.join(SPLIT_CRITERIA)}, got {self.criterion!r}")
        if not self.fit_s > 0 or not self.cop_scale_m > 0 or not self.cop_weight >= 0:
            raise ValueError("split: fit span and COP scale must be positive, the COP weight not negative")


@dataclass(frozen=True)
class DoubleSupport:
    """Both feet on the plate from the leading foot's strike `start` to the trailing foot's off `end` (s)."""

    start: float
    end: float
    trailing: str

    @property
    def leading(self) -> str:
        return "l" if self.trailing == "r" else "r"

    @property
    def duration(self) -> float:
        return self.end - self.start


def double_supports(stances: tuple[Stance, ...] | list[Stance]) -> list[DoubleSupport]:
    """Every overlap of two stances on the plate that begins with an observed strike and ends with an observed off."""
    found = []
    for trail in (s for s in stances if s.on_plate and s.off is not None):
        for lead in (s for s in stances if s.on_plate and s.side != trail.side and s.strike is not None):
            if (trail.strike is None or trail.strike < lead.strike) and lead.strike < trail.off and (
                    lead.off is None or lead.off > trail.off):
                found.append(DoubleSupport(lead.strike, trail.off, trail.side))
    return sorted(found, key=lambda support: support.start)


def sole_regions(body: SagittalBody, trial: SagittalTrial, regions: dict[str, tuple[float, float]]
                 ) -> dict[str, dict[str, tuple[np.ndarray, np.ndarray]]]:
    """Side -> 'loading'/'unloading' -> (back, front) x (m) on the trial's times: the loading region measured from
    the body's heel point, the unloading one from its MTP point, in foot lengths (`SOLE_REGIONS`)."""
    positions, _ = point_tracks(body, trial)
    length = body.subject.lengths.foot_length_m
    result = {}
    for side in SIDES:
        anchor = {"loading": positions[f"heel_{side}"][:, 0], "unloading": positions[f"toe_{side}"][:, 0]}
        result[side] = {kind: (anchor[kind] + back * length, anchor[kind] + front * length)
                        for kind, (back, front) in regions.items()}
    return result


@dataclass(frozen=True)
class SupportProblem:
    """One double support's samples and what its NLP needs: plate samples `time` (s) with the total vertical force,
    horizontal force and COP, the masks of the trailing and leading foot's parts, the region bounds, the priors."""

    support: DoubleSupport
    time: np.ndarray
    fy: np.ndarray
    fx: np.ndarray
    cop: np.ndarray
    trailing_part: np.ndarray
    leading_part: np.ndarray
    trailing_bounds: tuple[np.ndarray, np.ndarray]
    leading_bounds: tuple[np.ndarray, np.ndarray]
    trailing_prior: np.ndarray
    leading_prior: np.ndarray
    trailing_ratio: np.ndarray
    leading_ratio: np.ndarray


@dataclass(frozen=True)
class SupportSolve:
    """How one double support's NLP ended: IPOPT's status, iterations, build and solve time (s) and the share."""

    support: DoubleSupport
    status: str
    success: bool
    iterations: int
    build_time: float
    solve_time: float
    share: np.ndarray
    trailing_cop: np.ndarray
    leading_cop: np.ndarray
    objective: float


@dataclass
class PlateSplit:
    """An unsolved split: one problem per resolvable double support of the window, and the plate and stances."""

    supports: list[SupportProblem]
    plate: PlateTotal
    stances: tuple[Stance, ...]
    window: tuple[float, float]
    weight: float
    floor_velocity: float
    options: SplitOptions
    skipped: list[str]
    built: dict[int, SupportNLP] = field(default_factory=dict, repr=False)
    """The built NLP of each support (by index), filled by `solve_plate_split`."""


def _line(time: np.ndarray, values: np.ndarray, at: np.ndarray, origin: float) -> np.ndarray:
    slope, intercept = np.polyfit(time - origin, values, 1)
    return intercept + slope * (at - origin)


def build_plate_split(trial: SagittalTrial, body: SagittalBody, options: SplitOptions = SplitOptions(),
                      window: tuple[float, float] | None = None) -> PlateSplit:
    """The unsolved split of every double support inside `window` (default: the whole trial)."""
    if trial.plate is None:
        raise ValueError("plate split: the trial carries no plate record")
    plate = trial.plate
    window = window or (float(trial.time[0]), float(trial.time[-1]))
    regions = sole_regions(body, trial, options.regions)
    complete = force_complete(plate.time, trial.stances)
    supports, skipped = [], []
    for support in double_supports(trial.stances):
        if support.start < window[0] or support.end > window[1]:
            continue
        span = (plate.time >= support.start - options.fit_s) & (plate.time < support.end + options.fit_s)
        before = span & (plate.time < support.start)
        after = span & (plate.time >= support.end)
        loaded = plate.force[:, 1] > LOADED_N
        if (plate.time[before].size == 0 or plate.time[after].size == 0
                or plate.time[span][0] > support.start - 0.9 * options.fit_s
                or plate.time[span][-1] < support.end + 0.9 * options.fit_s
                or not (complete[span] & loaded[span]).all()):
            skipped.append(f"double support {support.start:.3f}-{support.end:.3f} s: the plate does not see each "
                           f"foot alone for {1000 * options.fit_s:.0f} ms beside it")
            continue
        supports.append(_support_problem(support, plate, span, before, after, trial, regions))
    return PlateSplit(supports=supports, plate=plate, stances=trial.stances, window=window,
                      weight=trial.mass_kg * body.gravity, floor_velocity=trial.floor_velocity, options=options,
                      skipped=skipped)


def _support_problem(support: DoubleSupport, plate: PlateTotal, span: np.ndarray, before: np.ndarray,
                     after: np.ndarray, trial: SagittalTrial, regions: dict) -> SupportProblem:
    time = plate.time[span]
    fy, fx, cop = plate.force[span, 1], plate.force[span, 0], plate.cop[span, 0]
    ratio = plate.force[:, 0] / np.maximum(plate.force[:, 1], LOADED_N)
    bounds = {}
    for side, kind in ((support.trailing, "unloading"), (support.leading, "loading")):
        bounds[side] = tuple(np.interp(time, trial.time, values) for values in regions[side][kind])
    return SupportProblem(
        support=support, time=time, fy=fy, fx=fx, cop=cop, trailing_part=time < support.end,
        leading_part=time >= support.start, trailing_bounds=bounds[support.trailing],
        leading_bounds=bounds[support.leading],
        trailing_prior=_line(plate.time[before], plate.cop[before, 0], time, support.start),
        leading_prior=_line(plate.time[after], plate.cop[after, 0], time, support.end),
        trailing_ratio=_line(plate.time[before], ratio[before], time, support.start),
        leading_ratio=_line(plate.time[after], ratio[after], time, support.end))


def _second_difference(values: ca.SX, mask: np.ndarray, step: float) -> ca.SX:
    """Second differences (per s^2) of `values` over every three consecutive samples inside `mask`."""
    index = np.flatnonzero(mask[:-2] & mask[1:-1] & mask[2:])
    return (values[index + 2] - 2 * values[index + 1] + values[index]) / step ** 2


@dataclass(frozen=True)
class SupportNLP:
    """One double support's NLP, built once (the costly part of a split), with the COP prior's weight as its
    parameter, so that every criterion re-solves the same solver."""

    solver: ca.Function
    lower: np.ndarray
    upper: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    guess: np.ndarray
    build_time: float


def build_support(problem: SupportProblem, weight: float, floor: float, options: SplitOptions) -> SupportNLP:
    """The NLP of one double support (see the module docstring)."""
    started = clock.perf_counter()
    n = problem.time.size
    step = float(np.median(np.diff(problem.time)))
    duration = problem.support.duration
    share, x_t, x_l = ca.SX.sym("share", n), ca.SX.sym("trailing_cop", n), ca.SX.sym("leading_cop", n)
    cop_weight = ca.SX.sym("cop_weight")
    during = problem.trailing_part & problem.leading_part
    lower_share = np.where(problem.leading_part, 0.0, 1.0)
    upper_share = np.where(problem.trailing_part, 1.0, 0.0)
    far = 10.0
    lower = np.concatenate([lower_share, np.where(during, problem.trailing_bounds[0], -far),
                            np.where(during, problem.leading_bounds[0], -far)])
    upper = np.concatenate([upper_share, np.where(during, problem.trailing_bounds[1], far),
                            np.where(during, problem.leading_bounds[1], far)])
    balance = share * x_t + (1 - share) * x_l - problem.cop
    index = np.flatnonzero(during[:-1] & during[1:])
    progress = [(x[index + 1] - x[index]) / step - floor for x in (x_t, x_l)]
    constraints = ca.vertcat(balance, *progress)
    lbg = np.concatenate([np.zeros(n), np.zeros(constraints.numel() - n)])
    ubg = np.concatenate([np.zeros(n), np.full(constraints.numel() - n, np.inf)])
    scale = duration ** 2 / weight
    smooth = (ca.sumsqr(_second_difference(share * problem.fy, problem.trailing_part, step) * scale)
              + ca.sumsqr(_second_difference((1 - share) * problem.fy, problem.leading_part, step) * scale)) / n
    index = np.flatnonzero(during)
    prior = (ca.sumsqr((x_t[index] - problem.trailing_prior[index]) / options.cop_scale_m)
             + ca.sumsqr((x_l[index] - problem.leading_prior[index]) / options.cop_scale_m)) / max(index.size, 1)
    nlp = {"x": ca.vertcat(share, x_t, x_l), "p": cop_weight, "f": smooth + cop_weight * prior, "g": constraints}
    with interruptible():
        solver = ca.nlpsol("plate_split", "ipopt", nlp, {"print_time": False, "ipopt": {
            "print_level": 0, "sb": "yes", "tol": options.tolerance, "max_iter": options.max_iter}})
    tau = np.clip((problem.time - problem.support.start) / duration, 0.0, 1.0)
    guess = np.concatenate([np.clip(1.0 - tau, lower_share, upper_share),
                            np.clip(problem.trailing_prior, lower[n:2 * n], upper[n:2 * n]),
                            np.clip(problem.leading_prior, lower[2 * n:], upper[2 * n:])])
    return SupportNLP(solver=solver, lower=lower, upper=upper, lbg=lbg, ubg=ubg, guess=guess,
                      build_time=clock.perf_counter() - started)


def cop_weight_of(options: SplitOptions, criterion: str | None = None) -> float:
    """The COP prior's weight under `criterion` (default the options' own): zero for "force-smooth"."""
    return options.cop_weight if (criterion or options.criterion) == "cop-continuity" else 0.0


def solve_built(problem: SupportProblem, nlp: SupportNLP, cop_weight: float, start: np.ndarray | None = None,
                build_time: float | None = None) -> SupportSolve:
    """Solve a built double support with this COP weight, from `start` (a previous solution's share and COPs, as
    one vector) or the built guess; never raises on a failed solve."""
    n = problem.time.size
    started = clock.perf_counter()
    with interruptible():   # Ctrl-C inside the solve is raised after it, not swallowed by CasADi
        result = nlp.solver(x0=nlp.guess if start is None else np.clip(start, nlp.lower, nlp.upper), p=cop_weight,
                            lbx=nlp.lower, ubx=nlp.upper, lbg=nlp.lbg, ubg=nlp.ubg)
        stats = nlp.solver.stats()
    values = np.asarray(result["x"]).ravel()
    return SupportSolve(support=problem.support, status=str(stats["return_status"]), success=bool(stats["success"]),
                        iterations=int(stats["iter_count"]),
                        build_time=nlp.build_time if build_time is None else build_time,
                        solve_time=clock.perf_counter() - started, share=values[:n], trailing_cop=values[n:2 * n],
                        leading_cop=values[2 * n:], objective=float(result["f"]))


def solve_support(problem: SupportProblem, weight: float, floor: float, options: SplitOptions) -> SupportSolve:
    """Build and solve one double support's NLP (see the module docstring); never raises on a failed solve."""
    return solve_built(problem, build_support(problem, weight, floor, options), cop_weight_of(options))


def solve_plate_split(split: PlateSplit) -> list[SupportSolve]:
    """Solve every double support of the split, one NLP each (kept in `split.built` for other criteria)."""
    solves = []
    for index, problem in enumerate(split.supports):
        split.built[index] = build_support(problem, split.weight, split.floor_velocity, split.options)
        solves.append(solve_built(problem, split.built[index], cop_weight_of(split.options)))
    return solves


def solve_other_criterion(split: PlateSplit, solves: list[SupportSolve], criterion: str) -> list[SupportSolve]:
    """The split's double supports again under another criterion: the NLPs `solve_plate_split` built, each
    warm-started from the split's own solution (`solves`); build time zero, as nothing is built."""
    again = []
    for index, (problem, solve) in enumerate(zip(split.supports, solves)):
        nlp = split.built.get(index) or build_support(problem, split.weight, split.floor_velocity, split.options)
        start = np.concatenate([solve.share, solve.trailing_cop, solve.leading_cop]) if solve.success else None
        again.append(solve_built(problem, nlp, cop_weight_of(split.options, criterion), start,
                                 build_time=0.0 if index in split.built else None))
    return again


@dataclass(frozen=True)
class SplitResult:
    """Per-foot ground reaction on the plate's samples inside the window (N, m; NaN where unknown): `feet[side]`
    holds fx, fy, cop_x; `resolved` marks the double-support samples the split resolved."""

    time: np.ndarray
    feet: dict[str, dict[str, np.ndarray]]
    resolved: np.ndarray
    solves: list[SupportSolve]

    @property
    def success(self) -> bool:
        return all(solve.success for solve in self.solves)


def read_plate_split(split: PlateSplit, solves: list[SupportSolve]) -> SplitResult:
    """Per-foot forces on the plate's samples: the plate's total where a foot is alone on it, the solved shares in
    double supports (failed solves stay unknown), NaN where the plate cannot tell, zero in the air."""
    plate = split.plate
    inside = (plate.time >= split.window[0]) & (plate.time <= split.window[1])
    time = plate.time[inside]
    fx, fy, cop = plate.force[inside, 0], plate.force[inside, 1], plate.cop[inside, 0]
    masks = coverage(time, split.stances)
    feet = {side: {"fx": np.where(masks.alone[side], fx, 0.0), "fy": np.where(masks.alone[side], fy, 0.0),
                   "cop_x": np.where(masks.alone[side], cop, np.nan)} for side in SIDES}
    for side in SIDES:
        for name in ("fx", "fy"):
            feet[side][name][masks.unknown[side]] = np.nan
    resolved = np.zeros(time.size, dtype=bool)
    for problem, solve in zip(split.supports, solves):
        if not solve.success:
            continue
        support = problem.support
        here_problem = problem.trailing_part & problem.leading_part
        here = np.isin(time, problem.time[here_problem])
        share = np.clip(solve.share[here_problem], 0.0, 1.0)
        total_fy, total_fx = problem.fy[here_problem], problem.fx[here_problem]
        trailing_fy, leading_fy = share * total_fy, (1.0 - share) * total_fy
        trailing_fx = problem.trailing_ratio[here_problem] * trailing_fy
        leading_fx = problem.leading_ratio[here_problem] * leading_fy
        rest = total_fx - trailing_fx - leading_fx
        for side, vertical, horizontal, where, portion in (
                (support.trailing, trailing_fy, trailing_fx, solve.trailing_cop[here_problem], share),
                (support.leading, leading_fy, leading_fx, solve.leading_cop[here_problem], 1.0 - share)):
            feet[side]["fy"][here] = vertical
            feet[side]["fx"][here] = horizontal + portion * rest
            feet[side]["cop_x"][here] = where
        resolved |= here
    return SplitResult(time=time, feet=feet, resolved=resolved, solves=list(solves))


def _finite_runs(mask: np.ndarray) -> list[slice]:
    edges = np.diff(np.concatenate([[0], mask.astype(int), [0]]))
    return [slice(start, end) for start, end in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1))]


def trial_with_split(trial: SagittalTrial, result: SplitResult) -> SagittalTrial:
    """The trial with each foot's ground reaction from the split on its own (marker) times, filtered as the trial's
    forces are: known where the plate or the split tells it, NaN where neither does (each known run filtered on
    its own, so that no unknown sample leaks into a known one), exactly zero in the air."""
    cutoff = trial.processing.force_cutoff(trial.cutoff_hz)
    masks = coverage(trial.time, trial.stances)
    updated = {}
    for side in SIDES:
        foot = result.feet[side]
        values = [np.full(trial.time.size, np.nan) for _ in range(4)]
        for run in _finite_runs(np.isfinite(foot["fy"]) & np.isfinite(foot["fx"])):
            time = result.time[run]
            at = (trial.time >= time[0]) & (trial.time <= time[-1])
            if time.size < 32 or not at.any():
                continue
            force = FootForce(force=np.column_stack([foot["fx"][run], foot["fy"][run], np.zeros(time.size)]),
                              cop=np.column_stack([np.nan_to_num(foot["cop_x"][run]), np.zeros((time.size, 2))]),
                              free_moment=np.zeros((time.size, 3)))
            ground = ground_on_times(time, {side: force}, trial.time[at], cutoff)[side]
            for array, name in zip(values, ("fx", "fy", "cop_x", "free_moment")):
                array[at] = getattr(ground, name)
        air = ~masks.contact[side] & (trial.time >= result.time[0]) & (trial.time <= result.time[-1])
        for array in (values[0], values[1], values[3]):
            array[air] = 0.0
        values[2][air] = np.nan
        updated[side] = FootGround(fx=values[0], fy=values[1], cop_x=values[2], free_moment=values[3])
    return replace(trial, feet=updated)
