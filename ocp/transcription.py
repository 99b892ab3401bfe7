"""From declarations to an NLP: decision vector, scaled constraints and objective, built once in SX.

The transcription is the NLP's structure: variables, bounds, scales, constraints and objective. No initial guess
enters it (scales come from bounds or an explicit `scale=`), so a new guess changes only the starting point
(`ocp.starting_point`) and reuses the transcription and its solvers. It reads the declarations through
`Declarations`, what it needs of a problem, and imports nothing that solves or holds solutions.
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import Protocol

import casadi as ca
import numpy as np

from .constraints import Constraint
from .layout import Block, Layout
from .phase import Phase
from .schemes import Scheme
from .variables import Variable


@dataclass(frozen=True)
class MayerTerm:
    """A named end-point term weight * expression, the expression built from phase.start/end values."""

    name: str
    expression: ca.SX
    weight: float


class Declarations(Protocol):
    """What a transcription reads of a problem: its phases in order, static parameters, boundary constraints,
    end-point terms and objective factor (`ocp.Problem` is one)."""

    name: str
    phases: dict[str, Phase]
    parameters: list[Variable]
    boundary: list[Constraint]
    mayer_terms: list[MayerTerm]
    objective_scale: float


@dataclass
class ConstraintGroup:
    """A named slice of g(w): its physical bounds and the factor the NLP divides it by."""

    name: str
    offset: int
    length: int
    lower: np.ndarray
    upper: np.ndarray
    scale: np.ndarray


@dataclass
class PhaseGrid:
    """Where a phase's points are: normalised times of all points and of the collocated ones."""

    fractions: np.ndarray
    points: np.ndarray
    collocated: np.ndarray
    collocated_index: np.ndarray


def phase_grid(fractions: np.ndarray, scheme: Scheme) -> PhaseGrid:
    """Normalised point times (0..1) of a mesh under a scheme, shared mesh points counted once."""
    starts = np.concatenate([[0.0], np.cumsum(fractions)])
    starts[-1] = 1.0
    tau = scheme.tau
    points = [starts[k] + fractions[k] * tau[r] for k in range(fractions.size) for r in range(tau.size - 1)]
    points = np.array([*points, 1.0])
    first = 0 if scheme.first_point_collocated else 1
    index = np.arange(first, points.size)
    return PhaseGrid(fractions, points, points[index], index)


def _autoscale(variable: Variable, enabled: bool) -> np.ndarray:
    """Given scale, else each component's largest finite bound magnitude, else 1: from the declaration's structure
    only, never from a guess, so that a new guess does not change the NLP."""
    if variable.scale is not None:
        return variable.scale
    scale = np.ones(variable.size)
    if not enabled:
        return scale
    for i in range(variable.size):
        bounds = np.array([variable.lower[i], variable.upper[i]])
        finite = bounds[np.isfinite(bounds)]
        magnitude = float(np.max(np.abs(finite))) if finite.size else 0.0
        if magnitude > 1e-8:
            scale[i] = magnitude
    return scale


def typical_duration(phase: Phase) -> float:
    """A phase's fixed duration, or the middle of its duration bounds: what scales its state derivatives."""
    return float(np.mean(phase.duration_bounds))


@dataclass
class Transcription:
    """The NLP of a problem under one scheme; build it with `transcribe(problem, scheme)`."""

    problem: Declarations
    scheme: Scheme
    layout: Layout
    grids: dict[str, PhaseGrid]
    w: ca.SX
    objective: ca.SX
    g: ca.SX
    groups: list[ConstraintGroup]
    terms: ca.Function
    trajectories: ca.Function
    term_names: list[str]
    term_weights: list[float]
    lbg: np.ndarray
    ubg: np.ndarray
    g_scale: np.ndarray
    constraint_function: ca.Function
    solvers: dict = field(default_factory=dict)
    _digest: str | None = None

    @property
    def scale(self) -> np.ndarray:
        """Per-entry factor from scaled decision vector to physical values."""
        return self.layout.vector("scale")

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Scaled variable bounds."""
        return self.layout.vector("lower") / self.scale, self.layout.vector("upper") / self.scale

    def signature(self) -> tuple:
        """Identifies the NLP structure, so a warm start is only taken from an identical one."""
        return (self.scheme.name, self.layout.signature(), tuple(g.name for g in self.groups), self.g.numel())

    def digest(self) -> str:
        """SHA-256 of the serialised objective and scaled constraints in the scaled decision vector: equal digests
        mean the same NLP (one nlpsol serves both), whatever the bounds and guesses."""
        if self._digest is None:
            nlp = ca.Function("nlp", [self.w], [self.objective, self.g])
            self._digest = hashlib.sha256(nlp.serialize().encode()).hexdigest()
        return self._digest

    def pack(self, values: dict[tuple[str, str], np.ndarray], base: np.ndarray | None = None) -> np.ndarray:
        """A scaled decision vector from physical values per block key; the other blocks take `base` (physical,
        default zero)."""
        vector = np.zeros(self.layout.size) if base is None else np.array(base, dtype=float)
        for key, value in values.items():
            block = self.layout.blocks[key]
            vector[block.offset : block.offset + block.length] = np.broadcast_to(value, (block.rows, block.size)).reshape(-1)
        return vector / self.scale

    def block(self, phase: str, name: str) -> Block:
        """The block of a phase variable (or "duration", "der") by name."""
        return self.layout.blocks[(phase, name)]

    def constraint_values(self, w_scaled: np.ndarray) -> dict[str, np.ndarray]:
        """Physical (unscaled) constraint values by group name at a scaled decision vector."""
        g = np.asarray(self.constraint_function(w_scaled)).reshape(-1) * self.g_scale
        return {group.name: g[group.offset : group.offset + group.length] for group in self.groups}

    def violations(self, w_scaled: np.ndarray) -> dict[str, float]:
        """Largest violation of each constraint group, and of the variable bounds, in physical units."""
        g = np.asarray(self.constraint_function(w_scaled)).reshape(-1) * self.g_scale
        report = {}
        for group in self.groups:
            value = g[group.offset : group.offset + group.length]
            excess = np.maximum(0.0, np.maximum(group.lower - value, value - group.upper))
            report[group.name] = float(np.max(excess)) if excess.size else 0.0
        x = np.asarray(w_scaled) * self.scale
        lower, upper = self.layout.vector("lower"), self.layout.vector("upper")
        report["variable bounds"] = float(np.max(np.maximum(0.0, np.maximum(lower - x, x - upper)))) if x.size else 0.0
        return report

    def primal_infeasibility(self, w_scaled: np.ndarray) -> float:
        """Largest violation of a constraint or variable bound, in physical units."""
        return max(self.violations(w_scaled).values(), default=0.0)


def _phase_blocks(phase: Phase, grid: PhaseGrid, layout: Layout, autoscale: bool) -> None:
    """Allocate the duration and every variable of a phase, with bounds and scales per point."""
    if phase.free_duration:
        low, high = phase.duration_bounds
        layout.add((phase.name, "duration"), np.array([[low]]), np.array([[high]]), np.array([high]))
    for variable in phase.variables():
        where = grid.points if variable.kind == "state" else grid.collocated
        lower = np.tile(variable.lower, (where.size, 1))
        upper = np.tile(variable.upper, (where.size, 1))
        if variable.kind == "state" or grid.collocated_index[0] == 0:
            lower[0], upper[0] = variable.start_lower, variable.start_upper
        lower[-1], upper[-1] = variable.end_lower, variable.end_upper
        layout.add((phase.name, variable.name), lower, upper, _autoscale(variable, autoscale))
    if phase.implicit is not None:
        size = sum(v.size for v in phase.states)
        scale = np.concatenate([_autoscale(v, autoscale) for v in phase.states]) / typical_duration(phase)
        layout.add((phase.name, "der"), np.full((grid.collocated.size, size), -np.inf),
                   np.full((grid.collocated.size, size), np.inf), scale if autoscale else np.ones(size))


def _stacked(phase: Phase, group: list[Variable], layout: Layout, w: ca.SX, columns: int) -> ca.SX:
    """The values of a group of variables as one (total size, points) matrix; (0, columns) when empty."""
    if not group:
        return ca.SX(0, columns)
    return ca.vertcat(*[layout.blocks[(phase.name, v.name)].matrix(w) for v in group])


def _symbols(group: list[Variable]) -> ca.SX:
    return ca.vertcat(*[v.symbol for v in group]) if group else ca.SX(0, 1)


def quadrature_weights(grid: PhaseGrid, scheme: Scheme) -> np.ndarray:
    """Weights (summing to 1) of the composite quadrature on the collocated points of a phase."""
    m = scheme.tau.size - 1
    weights = np.zeros(grid.points.size)
    for k, fraction in enumerate(grid.fractions):
        weights[k * m : k * m + m + 1] += fraction * scheme.quadrature
    return weights[grid.collocated_index]


def interval_defects(scheme: Scheme, grid: PhaseGrid, states: ca.SX, derivatives: ca.SX, duration: ca.SX) -> list[ca.SX]:
    """The scheme's defects interval by interval; derivatives are indexed by collocated point."""
    m = scheme.tau.size - 1
    shift = 0 if scheme.first_point_collocated else 1
    defects = []
    for k, fraction in enumerate(grid.fractions):
        local = [states[:, k * m + r] for r in range(m + 1)]
        slopes = [derivatives[:, k * m + r - shift] if r >= shift else None for r in range(m + 1)]
        defects.extend(scheme.defects(local, slopes, duration * fraction))
    return defects


def _vector(value: object, n: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()


@dataclass
class _Builder:
    """Collects constraint rows with their groups, and the symbol substitutions for boundary expressions."""

    rows: list[ca.SX]
    groups: list[ConstraintGroup]
    replace: list[ca.SX]
    by: list[ca.SX]

    def add(self, name: str, expression: ca.SX, lower: object, upper: object, scale: object) -> None:
        expression = ca.vec(expression)
        n = expression.numel()
        offset = sum(group.length for group in self.groups)
        self.groups.append(ConstraintGroup(name, offset, n, _vector(lower, n), _vector(upper, n), _vector(scale, n)))
        self.rows.append(expression)

    def substitute(self, symbol: ca.SX, value: ca.SX) -> None:
        self.replace.append(symbol)
        self.by.append(value)


def _transcribe_phase(builder: _Builder, phase: Phase, grid: PhaseGrid, scheme: Scheme, layout: Layout, w: ca.SX,
                      parameters: tuple[ca.SX, ca.SX]) -> tuple[list[tuple[str, ca.SX, float]], ca.SX]:
    """Defects, dynamics residuals, path constraints and boundary values of one phase; returns its integral
    terms and the state derivatives at its collocated points."""
    n_colloc = grid.collocated.size
    if not phase.states:
        raise ValueError(f"phase {phase.name!r}: declare at least one state")
    duration = layout.blocks[(phase.name, "duration")].matrix(w) if phase.free_duration else ca.SX(phase.duration_bounds[0])
    states = _stacked(phase, phase.states, layout, w, grid.points.size)
    controls = _stacked(phase, phase.controls, layout, w, n_colloc)
    algebraics = _stacked(phase, phase.algebraics, layout, w, n_colloc)
    slopes = (layout.blocks[(phase.name, "der")].matrix(w) if phase.implicit is not None
              else ca.SX(states.size1(), n_colloc))

    xdot_sym = ca.vertcat(*phase.derivative_symbols)
    if phase.implicit is not None:
        dynamics = phase.implicit
    elif phase.explicit:
        dynamics = ca.vertcat(*[phase.explicit[v.name] for v in phase.states])
    else:
        raise ValueError(f"phase {phase.name!r}: no dynamics; call set_dynamics or set_implicit_dynamics")
    path = ca.vertcat(*[c.expression for c in phase.path]) if phase.path else ca.SX(0, 1)
    integrands = ca.vertcat(*[i.integrand for i in phase.integrals]) if phase.integrals else ca.SX(0, 1)
    if phase.implicit is None:  # der(x) in constraints or costs of an explicit phase means f(x, u, ...)
        path, integrands = ca.substitute([path, integrands], [xdot_sym], [dynamics])
    p_sym, p_val = parameters
    inputs = [_symbols(phase.states), _symbols(phase.controls), _symbols(phase.algebraics), xdot_sym, p_sym,
              phase.time, phase.duration]
    try:
        pointwise = ca.Function(f"{phase.name}_points", inputs, [dynamics, path, integrands])
    except RuntimeError as error:
        raise ValueError(f"phase {phase.name!r}: dynamics, path constraints or integrands use symbols that are "
                         f"neither its variables, its time/duration nor problem parameters ({error})") from None
    dyn_values, path_values, integrand_values = pointwise.map(n_colloc)(
        states[:, grid.collocated_index.tolist()], controls, algebraics, slopes,
        ca.repmat(p_val, 1, n_colloc), ca.DM(grid.collocated).T * duration, ca.repmat(duration, 1, n_colloc),
    )
    derivatives = slopes if phase.implicit is not None else dyn_values

    state_scale = np.concatenate([layout.blocks[(phase.name, v.name)].scale for v in phase.states])
    defects = interval_defects(scheme, grid, states, derivatives, duration)
    builder.add(f"{phase.name}.defects", ca.horzcat(*defects), 0.0, 0.0, np.tile(state_scale, len(defects)))
    if phase.implicit is not None:
        builder.add(f"{phase.name}.dynamics", dyn_values, 0.0, 0.0, 1.0)
    row = 0
    for constraint in phase.path:
        size = constraint.expression.numel()
        builder.add(constraint.name, path_values[row : row + size, :], np.tile(constraint.lower, n_colloc),
                    np.tile(constraint.upper, n_colloc), constraint.scale)
        row += size

    weights = ca.DM(quadrature_weights(grid, scheme))
    integrals = [(term.name, duration * ca.mtimes(integrand_values[i, :], weights), term.weight)
                 for i, term in enumerate(phase.integrals)]

    start_weights = ca.DM(scheme.start_weights())
    for group, matrix in ((phase.controls, controls), (phase.algebraics, algebraics)):
        row = 0
        for variable in group:
            values = matrix[row : row + variable.size, :]
            row += variable.size
            if scheme.first_point_collocated:
                start_value = values[:, 0]
            else:  # no decision variable at tau = 0: extrapolate the first interval's polynomial
                start_value = ca.mtimes(values[:, : start_weights.numel()], start_weights)
                if np.any(np.isfinite(variable.start_lower)) or np.any(np.isfinite(variable.start_upper)):
                    builder.add(f"{phase.name}.{variable.name}.start_bounds", start_value,
                                variable.start_lower, variable.start_upper, 1.0)
            builder.substitute(variable.extra["start"], start_value)
            builder.substitute(variable.extra["end"], values[:, -1])
    for variable in phase.states:
        block = layout.blocks[(phase.name, variable.name)].matrix(w)
        builder.substitute(variable.extra["start"], block[:, 0])
        builder.substitute(variable.extra["end"], block[:, -1])
    builder.substitute(phase.duration, duration)
    return integrals, derivatives


def transcribe(problem: Declarations, scheme: Scheme, autoscale: bool = True) -> Transcription:
    """Build the scaled NLP  min f(w)  s.t.  lbg <= g(w) <= ubg  for `problem` under `scheme`."""
    layout = Layout()
    grids = {name: phase_grid(phase.fractions, scheme) for name, phase in problem.phases.items()}
    for name, phase in problem.phases.items():
        _phase_blocks(phase, grids[name], layout, autoscale)
    for parameter in problem.parameters:
        layout.add(("parameters", parameter.name), parameter.lower[None, :], parameter.upper[None, :],
                   _autoscale(parameter, autoscale))

    w_scaled = ca.SX.sym("w", layout.size)
    w = w_scaled * ca.DM(layout.vector("scale"))
    p_sym = _symbols(problem.parameters)
    p_val = (ca.vertcat(*[layout.blocks[("parameters", v.name)].matrix(w) for v in problem.parameters])
             if problem.parameters else ca.SX(0, 1))

    builder = _Builder([], [], [], [])
    integrals: list[tuple[str, ca.SX, float]] = []
    derivatives: list[ca.SX] = []
    for phase in problem.phases.values():
        phase_integrals, phase_derivatives = _transcribe_phase(builder, phase, grids[phase.name], scheme, layout, w,
                                                               (p_sym, p_val))
        integrals += phase_integrals
        derivatives.append(phase_derivatives)
    if problem.parameters:
        builder.substitute(p_sym, p_val)

    boundary_expressions = [c.expression for c in problem.boundary] + [term.expression for term in problem.mayer_terms]
    replaced = ca.substitute(boundary_expressions, builder.replace, builder.by) if boundary_expressions else []
    for expression in replaced:
        stray = [str(s) for s in ca.symvar(expression) if not str(s).startswith("w_")]
        if stray:
            raise ValueError(f"boundary constraint or Mayer term uses {', '.join(stray)}: wrap phase variables in "
                             "phase.start(...) or phase.end(...)")
    for constraint, expression in zip(problem.boundary, replaced[: len(problem.boundary)]):
        builder.add(constraint.name, expression, constraint.lower, constraint.upper, constraint.scale)
    mayer_values = replaced[len(problem.boundary) :]

    term_names = [name for name, _, _ in integrals] + [t.name for t in problem.mayer_terms]
    term_values = [value for _, value, _ in integrals] + list(mayer_values)
    term_weights = [weight for _, _, weight in integrals] + [t.weight for t in problem.mayer_terms]
    objective = sum((wt * v for wt, v in zip(term_weights, term_values)), ca.SX(0)) * problem.objective_scale
    groups = builder.groups
    g = ca.vertcat(*builder.rows) if builder.rows else ca.SX(0, 1)
    g_scale = np.concatenate([group.scale for group in groups]) if groups else np.zeros(0)
    scaled_g = g / ca.DM(g_scale) if groups else g
    lower = np.concatenate([group.lower for group in groups]) if groups else np.zeros(0)
    upper = np.concatenate([group.upper for group in groups]) if groups else np.zeros(0)
    return Transcription(
        problem, scheme, layout, grids, w_scaled, objective, scaled_g, groups,
        ca.Function("terms", [w_scaled], [ca.vertcat(*term_values) if term_values else ca.SX(0, 1)]),
        ca.Function("derivatives", [w_scaled], derivatives),
        term_names, term_weights, lower / g_scale, upper / g_scale, g_scale,
        ca.Function("g", [w_scaled], [scaled_g]),
    )
