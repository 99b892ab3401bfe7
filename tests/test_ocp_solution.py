"""The solution object: sealed failures, guesses resampled across meshes and schemes, warm starts, exports, logs."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gaitjump import ocp
from gaitjump.ocp import starting_point
from gaitjump.ocp import toys


def quiet(problem: ocp.Problem, scheme: ocp.Scheme = ocp.HermiteSimpson(), **options) -> ocp.Problem:
    problem.method(scheme)
    problem.solver(**{"progress_every": 0, "tol": 1e-10, **options})
    return problem


def infeasible() -> ocp.Problem:
    """Moving 1 m from rest to rest in 1 s needs |u| >= 4 m/s^2; |u| <= 1 makes it impossible."""
    problem = quiet(toys.double_integrator(intervals=10))
    problem.phases["move"].set_bounds({"u": (-1.0, 1.0)})
    return problem


def test_infeasible_problem_returns_a_sealed_failed_solution() -> None:
    solution = infeasible().solve()
    assert not solution.success
    assert solution.status == "Infeasible_Problem_Detected"
    assert solution.iterations > 0 and solution.wall_time > 0
    assert solution.primal_infeasibility > 1e-2
    assert "Infeasible_Problem_Detected" in solution.message
    assert max(solution.violations, key=solution.violations.get) in solution.message
    assert solution.violations["move.defects"] == pytest.approx(solution.primal_infeasibility)
    assert len(solution.history["inf_pr"]) > solution.iterations  # iteration 0 and IPOPT's restoration steps
    assert solution.history["inf_du"][-1] == solution.dual_infeasibility
    for read in (lambda: solution.value("move", "x"), lambda: solution.interpolate("move", "u", 0.5),
                 lambda: solution.time("move"), lambda: solution.to_csv("never.csv", "move"),
                 lambda: solution.objective, lambda: solution.terms):   # sealed whole, objective and terms too
        with pytest.raises(ocp.FailedSolutionError, match="unseal"):
            read()
    assert not Path("never.csv").exists()
    with pytest.raises(ocp.FailedSolutionError):
        quiet(toys.double_integrator(intervals=10)).solve(guess=solution)
    states = solution.unseal().value("move", "x")
    assert states.shape == (21, 1)
    assert solution.objective == solution.objective_value and solution.terms == solution.term_values


def test_solver_exception_becomes_a_failed_solution() -> None:
    """A mistyped IPOPT option makes CasADi raise inside nlpsol; the user gets a failed solution instead."""
    solution = quiet(toys.double_integrator(), ipopt={"max_iter": "many"}).solve()
    assert not solution.success
    assert solution.status == "Exception"
    assert "RuntimeError" in solution.message and "type mismatch" in solution.message
    with pytest.raises(ocp.FailedSolutionError, match="no point"):
        solution.unseal().value("move", "x")


def test_unavailable_linear_solver_fails_cleanly() -> None:
    solution = quiet(toys.double_integrator(), linear_solver="ma27").solve()
    assert not solution.success and solution.iterations == 0


def test_guess_resampled_onto_another_mesh_and_scheme_keeps_the_cubic() -> None:
    """Hermite-Simpson represents the optimal cubic exactly, so its solution resampled onto a Radau(3) mesh of
    7 uneven intervals gives the exact states and controls there."""
    source = quiet(toys.double_integrator(intervals=10)).solve()
    assert source.success
    target = quiet(toys.double_integrator(intervals=10), ocp.Radau(3))
    target.phases["move"].set_mesh(fractions=[1, 2, 1, 3, 1, 1, 2])
    transcription = target.transcribe()
    w = starting_point.initial(transcription, source) * transcription.scale
    grid = transcription.grids["move"]
    t = grid.points
    np.testing.assert_allclose(transcription.block("move", "x").array(w)[:, 0], 3 * t**2 - 2 * t**3, atol=1e-12)
    np.testing.assert_allclose(transcription.block("move", "v").array(w)[:, 0], 6 * t - 6 * t**2, atol=1e-12)
    np.testing.assert_allclose(transcription.block("move", "u").array(w)[:, 0], 6 - 12 * grid.collocated, atol=1e-12)
    assert transcription.primal_infeasibility(starting_point.initial(transcription, source)) < 1e-12
    resolved = target.solve(guess=source)
    assert resolved.success and resolved.objective == pytest.approx(12.0, abs=1e-8)
    back = quiet(toys.double_integrator(intervals=4), ocp.Trapezoidal()).transcribe()
    w_back = starting_point.initial(back, resolved) * back.scale
    np.testing.assert_allclose(back.block("move", "x").array(w_back)[:, 0], 3 * back.grids["move"].points**2
                               - 2 * back.grids["move"].points**3, atol=1e-9)


def test_free_durations_parameters_and_derivatives_are_resampled_too() -> None:
    """Refining a Hermite-Simpson mesh from 8 to 16 intervals: the old piecewise cubics satisfy the new Simpson
    defects exactly, so the resampled guess has zero defects (push-off and flight; in the landing the cubic dips
    below the 0.3 m height bound between old points and the guess is clipped there); durations and the
    parameter carry over."""
    coarse = quiet(toys.point_mass_jump(intervals=8)).solve()
    assert coarse.success
    finer = quiet(toys.point_mass_jump(intervals=16))
    transcription = finer.transcribe()
    seeded = starting_point.initial(transcription, coarse)
    w = seeded * transcription.scale
    for name in ("push", "flight", "landing"):
        assert transcription.block(name, "duration").array(w)[0, 0] == pytest.approx(coarse.duration(name))
        if name != "landing":
            assert np.max(np.abs(transcription.constraint_values(seeded)[f"{name}.defects"])) < 1e-9
    assert transcription.block("parameters", "landing_foot").array(w)[0, 0] == pytest.approx(coarse.parameter("landing_foot")[0])
    resolved = finer.solve(guess=coarse)
    assert resolved.success and resolved.terms["distance"] > 2.0


def test_a_new_guess_reuses_the_transcription_and_the_solver(monkeypatch: pytest.MonkeyPatch) -> None:
    """Three solves from three guesses of the control (u = 2, 3, 5 m/s^2) construct one NLP solver and one
    transcription, and each starts where its guess says: IPOPT's first objective is that guess's integral of u^2
    (u^2 over 1 s, the quadrature exact for a constant)."""
    from gaitjump.ocp import ipopt, problem as problem_module

    constructions, transcriptions = [], []
    nlpsol, transcribe = ipopt.ca.nlpsol, problem_module.transcribe
    monkeypatch.setattr(ipopt, "_SHARED", {})
    monkeypatch.setattr(ipopt.ca, "nlpsol", lambda *a, **k: constructions.append(a[0]) or nlpsol(*a, **k))
    monkeypatch.setattr(problem_module, "transcribe", lambda *a, **k: transcriptions.append(1) or transcribe(*a, **k))
    problem = quiet(toys.double_integrator(intervals=10))
    for control in (2.0, 3.0, 5.0):
        problem.phases["move"].set_guess({"u": control})
        solution = problem.solve()
        assert solution.success and solution.objective == pytest.approx(12.0, rel=1e-8)
        assert solution.history["obj"][0] == pytest.approx(control ** 2, rel=1e-12)
    assert len(constructions) == 1 and len(transcriptions) == 1
    problem.phases["move"].set_mesh(intervals=12)   # a structural change does rebuild both
    assert problem.solve().success and len(constructions) == 2 and len(transcriptions) == 2


def test_problems_that_differ_only_in_bounds_share_one_solver(monkeypatch: pytest.MonkeyPatch) -> None:
    """The rest-to-rest distance of the double integrator is a bound, so moves of 1, 2 and 3 m are one NLP: one
    nlpsol serves all three, and each reaches its own optimum 12 d^2 (bounds are passed per solve). A different
    duration changes the defects' expressions, so it gets its own solver; so does a different option set."""
    from gaitjump.ocp import ipopt

    constructions = []
    nlpsol = ipopt.ca.nlpsol
    monkeypatch.setattr(ipopt, "_SHARED", {})
    monkeypatch.setattr(ipopt.ca, "nlpsol", lambda *a, **k: constructions.append(a[0]) or nlpsol(*a, **k))
    for distance in (1.0, 2.0, 3.0):
        solution = quiet(toys.double_integrator(intervals=10, distance=distance)).solve()
        assert solution.success and solution.objective == pytest.approx(12.0 * distance ** 2, rel=1e-8)
    assert len(constructions) == 1
    slower = quiet(toys.double_integrator(intervals=10, duration=2.0)).solve()
    assert slower.success and slower.objective == pytest.approx(12.0 / 8.0, rel=1e-8) and len(constructions) == 2
    tighter = quiet(toys.double_integrator(intervals=10))
    tighter.solver(tol=1e-9)
    assert tighter.solve().success and len(constructions) == 3


def test_a_solver_whose_running_log_was_deleted_is_built_again(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A reporting context deletes its solvers' running logs when it ends; the same problem solved in a second
    context must not append to the deleted file (its solve's log would be empty), so it gets a new solver."""
    from gaitjump.ocp import ipopt

    monkeypatch.setattr(ipopt, "_SHARED", {})
    problem = quiet(toys.double_integrator(intervals=10))
    for _ in range(2):
        with ipopt.reporting(log_dir=tmp_path):
            solution = problem.solve()
        assert solution.success and "EXIT: Optimal Solution Found" in solution.log_path.read_text()


def test_warm_start_reuses_primal_and_dual_values() -> None:
    problem = quiet(toys.pendulum_swing_up(links=2, intervals=20))
    first = problem.solve()
    assert first.success and first.iterations > 10
    again = problem.solve(warm_start=first)
    assert again.success and again.iterations <= 3
    assert again.objective == pytest.approx(first.objective, rel=1e-8)
    problem.phases["swing"].set_mesh(intervals=25)
    with pytest.raises(ValueError, match="different mesh"):
        problem.solve(warm_start=first)


def test_a_warm_start_keeps_its_barrier_against_the_study_mu_init() -> None:
    """A study's cold-start `mu_init` (here 0.1) does not reach a warm start, which starts from warm_start_mu."""
    first = quiet(toys.double_integrator(), ipopt={"mu_init": 0.1}).solve()
    assert first.success and first.history["mu"][0] == pytest.approx(0.1)
    again = quiet(toys.double_integrator(), ipopt={"mu_init": 0.1}).solve(warm_start=first)
    assert again.success and again.history["mu"][0] <= 1e-6 and again.iterations <= 3


def test_mumps_small_working_space_changes_no_iterate() -> None:
    """The engine's MUMPS working space (10 % over the estimate instead of IPOPT's 1000 %, ocp.ipopt) changes only
    memory: the swing-up, whose Hessian needs regularising, takes the same iterations to the same optimum at 10,
    1000 and 0 %. The engine also asks for METIS, and a study's own options win over both."""
    defaults = ocp.SolverOptions().ipopt_options(Path("log"), warm=False)
    assert defaults["mumps_mem_percent"] == 10 and defaults["mumps_pivot_order"] == 5
    own = ocp.SolverOptions(ipopt={"mumps_pivot_order": 0, "mumps_mem_percent": 500}).ipopt_options(Path("log"), False)
    assert own["mumps_pivot_order"] == 0 and own["mumps_mem_percent"] == 500
    default = quiet(toys.pendulum_swing_up(links=2, intervals=20)).solve()
    assert default.success
    for percent in (1000, 0):
        other = quiet(toys.pendulum_swing_up(links=2, intervals=20), ipopt={"mumps_mem_percent": percent}).solve()
        assert other.success and other.iterations == default.iterations
        assert other.objective == pytest.approx(default.objective, rel=1e-12)
        np.testing.assert_allclose(other.history["inf_pr"], default.history["inf_pr"], rtol=1e-9, atol=1e-14)


def test_csv_and_sto_round_trip(tmp_path: Path) -> None:
    solution = quiet(toys.point_mass_jump(intervals=6)).solve()
    assert solution.success
    labels, data = solution.table("push")
    assert labels == ["time [s]", "x [m]", "y [m]", "vx [m/s]", "vy [m/s]", "fx [N]", "fy [N]"]
    csv = ocp.read_csv(solution.to_csv(tmp_path / "push.csv", "push"))
    assert [f"{name} [{csv.units[name]}]" for name in csv.columns] == labels[1:]
    np.testing.assert_array_equal(np.column_stack([csv.time, *csv.columns.values()]), data)
    sto = ocp.read_sto(solution.to_sto(tmp_path / "push.sto", "push"))
    assert list(sto.columns) == ["x", "y", "vx", "vy", "fx", "fy"]
    np.testing.assert_array_equal(np.column_stack([sto.time, *sto.columns.values()]), data)
    assert sto.metadata["success"] == "true"
    assert sto.metadata["status"] == solution.status
    assert float(sto.metadata["objective"]) == solution.objective
    assert int(sto.metadata["num_iterations"]) == solution.iterations
    assert float(sto.metadata["solver_duration"]) == pytest.approx(solution.wall_time, rel=1e-5)
    assert float(sto.metadata["term.distance"]) == solution.terms["distance"]
    assert sto.metadata["units"].split(",") == ["s", "m", "m", "m/s", "m/s", "N", "N"]
    landing = ocp.read_csv(solution.to_csv(tmp_path / "landing.csv", "landing", absolute_time=True))
    assert landing.time[0] == pytest.approx(solution.duration("push") + solution.duration("flight"))
    failed = infeasible().solve().unseal()
    assert ocp.read_sto(failed.to_sto(tmp_path / "failed.sto", "move")).metadata["success"] == "false"


def test_a_front_end_gets_timed_progress_lines_and_the_logs_in_its_folder(tmp_path: Path, monkeypatch) -> None:
    """With reporting(progress=stream, log_dir=folder) a solve announces its build and prints iteration, objective,
    infeasibility and elapsed seconds once it has run FIRST_LINE_AFTER_S (set to 0 here, so a toy qualifies);
    its log lands in the folder and the solver's running log is gone when the block ends."""
    import io

    from gaitjump.ocp import ipopt

    monkeypatch.setattr(ipopt, "FIRST_LINE_AFTER_S", 0.0)
    monkeypatch.setitem(ipopt.LINE_EVERY_S, False, 0.0)
    stream = io.StringIO()
    with ipopt.reporting(progress=stream, log_dir=tmp_path / "logs"):
        solution = quiet(toys.pendulum_swing_up(links=1, intervals=15)).solve()
    lines = stream.getvalue().splitlines()
    assert solution.success
    assert lines[0].startswith("[pendulum") and "building the NLP:" in lines[0] and "variables" in lines[0]
    iterations = [line.split() for line in lines[1:]]
    assert len(iterations) >= solution.iterations
    assert all(words[1] == "iter" and words[3] == "objective" and words[5] == "infeasibility" and words[-1] == "s"
               for words in iterations)
    assert [p.name for p in (tmp_path / "logs").iterdir()] == [solution.log_path.name]


def test_progress_lines_and_one_log_file_per_solve(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    problem = quiet(toys.pendulum_swing_up(links=1, intervals=15), progress_every=2, log_dir=tmp_path)
    first = problem.solve()
    lines = [line for line in capsys.readouterr().err.splitlines() if "iter" in line]
    assert first.success and lines[0].split()[1:3] == ["iter", "0"]
    assert 1 <= len(lines) <= first.iterations // 2 + 2
    assert all("objective" in line and "infeasibility" in line for line in lines)
    problem.solver(progress_every=0)
    second = problem.solve()
    assert "iter" not in capsys.readouterr().err
    assert first.log_path != second.log_path and first.log_path.parent == tmp_path
    assert "EXIT: Optimal Solution Found." in second.log_path.read_text()
    third = problem.solve()
    assert third.build_time < 0.1 * second.build_time  # the same options reuse the nlpsol
    for solution in (first, second, third):
        assert solution.log_path.read_text().count("EXIT:") == 1


def test_interpolation_follows_the_scheme() -> None:
    """Trapezoidal controls are piecewise linear; Radau(1) controls piecewise constant and left-continuous;
    Hermite-Simpson and Radau(3) reproduce the optimal cubic state and linear control anywhere."""
    trapezoidal = quiet(toys.double_integrator(intervals=5), ocp.Trapezoidal()).solve()
    t = trapezoidal.time("move")
    u = trapezoidal.value("move", "u")[:, 0]
    middle = (t[1:] + t[:-1]) / 2
    np.testing.assert_allclose(trapezoidal.interpolate("move", "u", middle)[:, 0], (u[1:] + u[:-1]) / 2, atol=1e-14)
    euler = quiet(toys.double_integrator(intervals=4), ocp.Radau(1)).solve()
    decisions = euler.phases["move"].values["u"][:, 0]  # one control per interval, at its end
    np.testing.assert_allclose(euler.value("move", "u")[:, 0], np.r_[decisions[0], decisions])
    np.testing.assert_allclose(euler.interpolate("move", "u", [0.1, 0.25, 0.3, 0.5, 0.6])[:, 0], decisions[[0, 0, 1, 1, 2]])
    anywhere = np.linspace(0.0, 1.0, 37)
    for scheme in (ocp.HermiteSimpson(), ocp.Radau(3)):
        exact = quiet(toys.double_integrator(intervals=5), scheme).solve()
        t = exact.time("move")
        np.testing.assert_allclose(exact.interpolate("move", "x", t), exact.value("move", "x"), atol=1e-12)
        np.testing.assert_allclose(exact.interpolate("move", "x", anywhere)[:, 0], 3 * anywhere**2 - 2 * anywhere**3,
                                   atol=1e-9)
        np.testing.assert_allclose(exact.interpolate("move", "u", anywhere)[:, 0], 6 - 12 * anywhere, atol=1e-8)
        np.testing.assert_allclose(exact.slope("move", "x", anywhere)[:, 0], 6 * anywhere - 6 * anywhere**2, atol=1e-8)


def test_implicit_and_explicit_dynamics_reach_the_same_optimum() -> None:
    implicit = quiet(toys.pendulum_swing_up(links=2, intervals=20, implicit=True)).solve()
    explicit = quiet(toys.pendulum_swing_up(links=2, intervals=20, implicit=False)).solve(guess=implicit)
    assert implicit.success and explicit.success
    assert explicit.objective == pytest.approx(implicit.objective, rel=1e-6)
    np.testing.assert_allclose(explicit.value("swing", "q"), implicit.value("swing", "q"), atol=1e-5)


def test_declaration_mistakes_name_the_field() -> None:
    problem = ocp.Problem("mistakes")
    phase = problem.phase("a", duration=1.0)
    x = phase.state("x", 2)
    with pytest.raises(ValueError, match="expected a scalar or 2 values"):
        phase.set_bounds({"x": ([0, 0, 0], 1)})
    with pytest.raises(ValueError, match="expected derivatives of"):
        phase.set_dynamics(y=x)
    with pytest.raises(KeyError, match="no variable 'z'"):
        phase.set_guess({"z": 0})
    with pytest.raises(ValueError, match="comparison"):
        phase.path_constraint(x[0] + 1)
    phase.set_bounds({"x": (-1, 1)}, start={"x": (0.5, None)})
    phase.set_bounds({"x": (-5, 5)})
    np.testing.assert_array_equal(phase.variable("x").start_upper, [5, 5])
    np.testing.assert_array_equal(phase.variable("x").start_lower, [0.5, 0.5])
    with pytest.raises(ValueError, match="end bounds of 'x' lie outside"):
        phase.set_bounds({"x": (0, 1)}, end={"x": 2.0})
    with pytest.raises(ValueError, match="solver option 'tolerance'"):
        problem.solver(tolerance=1e-3)
    phase.set_dynamics(x=-x)
    problem.mayer("bad", x[0])
    with pytest.raises(ValueError, match="phase.start"):
        problem.transcribe()


def test_iteration_limit_is_a_sealed_failure() -> None:
    solution = quiet(toys.pendulum_swing_up(links=2, intervals=10), max_iter=3).solve()
    assert solution.status == "Maximum_Iterations_Exceeded" and not solution.success
    assert solution.iterations == 3 and solution.sealed
    timed_out = quiet(toys.pendulum_swing_up(links=2, intervals=10), max_wall_time=1e-4).solve()
    assert timed_out.status == "Maximum_WallTime_Exceeded" and timed_out.sealed


def test_derivative_in_an_explicit_phase_constraint_means_the_dynamics() -> None:
    """Limiting the acceleration der(v) = u to 5 m/s^2 acts as a bound on u: the unconstrained optimum (peak
    |u| = 6) becomes infeasible, the control saturates at 5 and the effort rises above 12."""
    limited = quiet(toys.double_integrator(intervals=20))
    move = limited.phases["move"]
    move.path_constraint(move.der(move.variable("v").symbol), lower=-5.0, upper=5.0)
    solution = limited.solve()
    assert solution.success
    assert np.max(np.abs(solution.value("move", "u"))) == pytest.approx(5.0, abs=1e-6)
    assert solution.objective > 12.0


def test_package_docstring_example_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    lines = ocp.__doc__.splitlines()
    first = lines.index("    from gaitjump import ocp")
    last = next(i for i in range(first, len(lines)) if "to_sto" in lines[i])
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec("\n".join(line[4:] for line in lines[first : last + 1]), namespace)
    assert namespace["solution"].success
    assert namespace["solution"].terms["effort"] == pytest.approx(12.0, abs=1e-6)
    assert ocp.read_csv(tmp_path / "move.csv").units == {"x": "m", "v": "m/s", "u": "m/s^2"}


def test_guess_forms_constant_linear_samples_and_default() -> None:
    problem = ocp.Problem("guesses")
    phase = problem.phase("a", duration=2.0, intervals=4)
    phase.state("x", 2, start=(0.0, 0.0), end=[1.0, 3.0], bounds=(-1, 4))
    phase.state("y", guess=ocp.Samples([0.0, 2.0], [[0.0], [4.0]]), bounds=(None, 3.0))
    phase.control("u", guess=ocp.Linear(1.0, -1.0))
    phase.control("c", guess=0.5)
    phase.set_dynamics(x=0, y=0)
    problem.parameter("k", bounds=(0, 10))
    problem.set_parameter_guess({"k": 7.0})
    problem.method(ocp.Trapezoidal(), autoscale=False)
    transcription = problem.transcribe()
    w = starting_point.initial(transcription)
    assert transcription.block("parameters", "k").array(w)[0, 0] == 7.0
    s = np.linspace(0, 1, 5)
    # default: the line between the middles of start and end bounds; samples are clipped to the bounds
    np.testing.assert_allclose(transcription.block("a", "x").array(w), np.column_stack([s, 3 * s]))
    np.testing.assert_allclose(transcription.block("a", "y").array(w)[:, 0], np.minimum(4 * s, 3.0))
    np.testing.assert_allclose(transcription.block("a", "u").array(w)[:, 0], 1 - 2 * s)
    np.testing.assert_allclose(transcription.block("a", "c").array(w)[:, 0], 0.5)


def test_solution_pickles_with_its_seal() -> None:
    import pickle

    failed = pickle.loads(pickle.dumps(infeasible().solve()))
    with pytest.raises(ocp.FailedSolutionError):
        failed.value("move", "x")
    solved = quiet(toys.double_integrator(intervals=5)).solve()
    copy = pickle.loads(pickle.dumps(solved))
    np.testing.assert_array_equal(copy.interpolate("move", "x", [0.3]), solved.interpolate("move", "x", [0.3]))
