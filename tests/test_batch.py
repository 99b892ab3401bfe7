"""`gaitjump batch`: the spec's studies and their errors (no solve), the executor's contract, and one real grid run
in this process, on local processes and on a Dask LocalCluster with identical results, a failed study recorded
while the others go on, and a rerun that skips what is finished."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

from gaitjump.problems.batch.batch_report import summary_numbers
from gaitjump.problems.batch.batch_spec import read_spec
from gaitjump.problems.command_line.cli import main
from gaitjump.problems.batch.blas_threads import SINGLE_THREAD_ENV
from gaitjump.problems.batch.executor import SerialExecutor, local_processes, run_tasks


@pytest.fixture(autouse=True)
def blas_environment_restored():
    """A SerialExecutor sets one BLAS thread in its own process, as a worker's; here that process is the test
    session, so the variables are put back after each test (left set, they changed the optima of later tests'
    coarse jumps: 1.7395 m instead of 1.7504 m on the 4-interval mesh)."""
    import os

    before = {name: os.environ.get(name) for name in SINGLE_THREAD_ENV}
    yield
    for name, value in before.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value


def write_spec(folder: Path, text: str, name: str = "spec.toml") -> Path:
    path = folder / name
    path.write_text(text)
    return path


def test_a_grid_crossed_with_a_list_gives_every_combination_named_by_what_varies(tmp_path) -> None:
    spec = read_spec(write_spec(tmp_path, """
study = "jump"
[options]
nodes = 12
no-animation = true
[grid]
mass = [60.0, 85.5]
sex = ["male", "female"]
[[studies]]
height = 1.7
[[studies]]
height = 1.9
"""))
    assert len(spec.studies) == 8
    assert spec.varied == ("height", "mass", "sex")
    first = spec.studies[0]
    assert first.name == "height-1.7_mass-60_sex-male"
    assert first.argv == ("--nodes", "12", "--no-animation", "--height", "1.7", "--mass", "60.0", "--sex", "male")
    assert spec.out == tmp_path / "spec"
    assert len({study.name for study in spec.studies}) == 8


def test_a_named_entry_crossed_with_a_grid_keeps_its_name_and_adds_the_grid_s_point(tmp_path) -> None:
    spec = read_spec(write_spec(tmp_path, """
study = "jump"
[grid]
sex = ["male", "female"]
[[studies]]
name = "tall"
height = 1.95
[[studies]]
name = "short"
height = 1.60
"""))
    assert [study.name for study in spec.studies] == ["tall_sex-male", "tall_sex-female", "short_sex-male",
                                                      "short_sex-female"]


def test_trials_in_a_folder_fill_their_file_templates_and_per_trial_options(tmp_path) -> None:
    data = tmp_path / "data"
    data.mkdir()
    for stem in ("s1_walk1", "s2_walk1"):
        (data / f"{stem}.trc").write_text("")
        (data / f"{stem}_grf.mot").write_text("")
        (data / f"{stem.split('_')[0]}_static.trc").write_text("")
    spec = read_spec(write_spec(tmp_path, """
study = "inverse"
[trials]
glob = "data/*_walk1.trc"
markers = "{path}"
grf = "{folder}/{stem}_grf.mot"
static = "{folder}/{parts[0]}_static.trc"
[trials.options.s2_walk1]
mass = 80.0
"""))
    assert [study.name for study in spec.studies] == ["s1_walk1", "s2_walk1"]
    second = spec.studies[1].options
    assert second["grf"] == str(data / "s2_walk1_grf.mot")
    assert second["static"] == str(data / "s2_static.trc")
    assert second["mass"] == 80.0 and "mass" not in spec.studies[0].options


def test_a_table_of_subjects_gives_one_study_per_row(tmp_path) -> None:
    (tmp_path / "subjects.csv").write_text("name,mass,height,sex\nanna,58.5,1.64,female\nben,81,1.83,male\n")
    spec = read_spec(write_spec(tmp_path, 'study = "jump"\ntable = "subjects.csv"\n'))
    assert [study.name for study in spec.studies] == ["anna", "ben"]
    assert spec.studies[1].argv == ("--mass", "81", "--height", "1.83", "--sex", "male")


@pytest.mark.parametrize("text, message", [
    ('study = "jump"\n[grid]\nnodez = [3, 4]\n', "study 'nodez-3': gaitjump jump: unrecognized arguments: --nodez 3"),
    ('study = "jump"\n[grid]\nnodes = ["many", 4]\n', "study 'nodes-many': gaitjump jump: argument --nodes: invalid int value: 'many'"),
    ('study = "walk"\n', "study 'study': `study` must name one of jump, track, inverse, split, emg (got 'walk')"),
    ('study = "jump"\n[grid]\nmass = [60.0]\n[[studies]]\nmass = 70.0\n', "'mass' is given by both [[studies]]/table and [grid]"),
    ('study = "jump"\n[[studies]]\nname = "a"\n[[studies]]\nname = "a"\n', "two studies are both named 'a'"),
    ('study = "jump"\nout_folder = "x"\n', "unknown key 'out_folder'"),
    ('study = "jump"\n[trials]\nglob = "none/*.trc"\n', "[trials] glob 'none/*.trc' matches no file"),
])
def test_a_bad_spec_is_refused_with_one_line_naming_the_key_or_study(tmp_path, capsys, text, message) -> None:
    path = write_spec(tmp_path, text)
    assert main(["batch", str(path)]) == 2
    error = capsys.readouterr().err.strip()
    assert error == f"gaitjump batch: error: {path}: {message}" or (message in error and error.count("\n") == 0)
    assert not (tmp_path / "spec").exists()


@pytest.mark.parametrize("make", [SerialExecutor, lambda: local_processes(2)], ids=["serial", "processes"])
def test_run_tasks_gives_every_result_and_a_failing_task_does_not_stop_the_others(make) -> None:
    executor = make()
    try:
        done = {d.index: d for d in run_tasks(executor, math.sqrt, [4.0, -9.0, 16.0])}
    finally:
        executor.shutdown()
    assert sorted(done) == [0, 1, 2]
    assert done[0].result == 2.0 and done[2].result == 4.0
    assert isinstance(done[1].error, ValueError) and done[1].result is None


def test_a_serial_executor_reports_each_task_before_the_next_starts() -> None:
    started: list[float] = []
    for done in run_tasks(SerialExecutor(), started.append, [1.0, 2.0, 3.0]):
        assert len(started) == done.index + 1


def test_summary_numbers_carry_the_unit_their_name_gives_and_skip_the_rest() -> None:
    numbers = summary_numbers({"distance_m": 1.7, "iterations": 20, "tracking_rms": {"hip": {"rms": 1.0}},
                               "hip_residual": {"fy_rms_bw_pct": 4.8, "mz_rms_Nm": 27.0},
                               "estimate_rmse_bw_pct": {"median": 4.1}, "status": "Solve_Succeeded",
                               "hip": {"positive_work_J_per_kg": 2.7, "peak_moment_Nm_per_kg": 2.1, "odd_per_kg": 1.0}})
    assert numbers == {"distance [m]": 1.7, "iterations [-]": 20.0, "hip_residual.fy_rms [% BW]": 4.8,
                       "hip_residual.mz_rms [N·m]": 27.0, "estimate_rmse.median [% BW]": 4.1,
                       "hip.positive_work [J/kg]": 2.7, "hip.peak_moment [N·m/kg]": 2.1}


SPLIT_STUDIES = """
study = "split"
[options]
markers = "{folder}/subject01_walk1.trc"
grf = "{folder}/subject01_walk1_grf.mot"
static = "{folder}/subject01_static.trc"
mass = 72.6
no-band = true
[[studies]]
split-criterion = "cop-continuity"
[[studies]]
split-criterion = "force-smooth"
[[studies]]
name = "negative-mass"
mass = -5.0
"""


def _results(folder: Path) -> dict[str, dict[str, str]]:
    with open(folder / "results.csv", newline="", encoding="utf-8") as stream:
        return {row["study"]: row for row in csv.DictReader(stream)}


def _numbers(path: Path) -> object:
    """A summary.json without its timings (the only part that may differ between two runs)."""
    def strip(value: object) -> object:
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if not k.endswith("time_s")}
        if isinstance(value, list):
            return [strip(v) for v in value]
        return value
    return strip(json.loads(path.read_text()))


def test_a_grid_runs_alike_here_on_local_processes_and_on_a_dask_cluster(tmp_path, shared_data, capsys) -> None:
    distributed = pytest.importorskip("distributed")
    folder = shared_data / "gait" / "opensim_subject01"
    spec = write_spec(tmp_path, SPLIT_STUDIES.replace("{folder}", str(folder)))
    names = ["mass-72.6_split-criterion-cop-continuity", "mass-72.6_split-criterion-force-smooth", "negative-mass"]
    assert main(["batch", str(spec), "--workers", "1", "--folder", str(tmp_path / "serial")]) == 1
    assert main(["batch", str(spec), "--workers", "2", "--folder", str(tmp_path / "processes")]) == 1
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        assert main(["batch", str(spec), "--scheduler", cluster.scheduler_address,
                     "--folder", str(tmp_path / "dask")]) == 1
    capsys.readouterr()
    for run in ("serial", "processes", "dask"):
        rows = _results(tmp_path / run)
        assert list(rows) == names
        assert [rows[name]["outcome"] for name in names] == ["done", "done", "bad input"]
        assert "--mass: expected a positive body mass in kg, got -5.0" in rows["negative-mass"]["message"]
        assert (tmp_path / run / "summary.png").stat().st_size > 0
        for name in names[:2]:
            assert _numbers(tmp_path / run / name / "summary.json") == _numbers(tmp_path / "serial" / name / "summary.json")
            assert (tmp_path / run / name / "grf_split.csv").read_bytes() == \
                   (tmp_path / "serial" / name / "grf_split.csv").read_bytes()
    smooth, continuity = (float(_results(tmp_path / "serial")[name]["against_per_foot_plates.estimate_rmse.median [% BW]"])
                          for name in names[1::-1])
    assert continuity < smooth   # the COP-continuation prior helps on subject01 (docs/plate_split.md)
    record = json.loads((tmp_path / "serial" / "tasks" / f"{names[0]}.json").read_text())
    assert main(["batch", str(spec), "--workers", "1", "--folder", str(tmp_path / "serial")]) == 1
    assert "2 finished earlier (skipped), 1 to run" in capsys.readouterr().err
    assert json.loads((tmp_path / "serial" / "tasks" / f"{names[0]}.json").read_text()) == record
