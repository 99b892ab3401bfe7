"""Result files of the studies: exact column names, analytic powers and support moments, .sto header, atomic
writes (no temporary files left), standard JSON, real PNG and GIF files."""
from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from gaitjump.problems.shared.study_outputs import (
    StudyTrajectories,
    write_csv,
    write_json,
    write_sto,
    write_study_outputs,
)

MASS = 70.0


def synthetic_result() -> StudyTrajectories:
    time = np.linspace(0.0, 1.0, 201)
    angles, moments = {}, {}
    for side, phase in (("r", 0.0), ("l", 0.5)):
        angles[f"hip_flexion_{side}"] = 0.3 * np.sin(2 * np.pi * (time + phase))
        angles[f"knee_flexion_{side}"] = 0.5 * time
        angles[f"ankle_dorsiflexion_{side}"] = np.zeros_like(time)
        moments[f"hip_extension_{side}"] = np.full_like(time, 70.0)
        moments[f"knee_extension_{side}"] = np.full_like(time, -35.0)
        moments[f"ankle_plantarflexion_{side}"] = 140.0 * time
    grf = {"r_fx": 10 * time, "r_fy": 300 + 0 * time, "r_copx": 0.1 + 0 * time,
           "l_fx": -10 * time, "l_fy": 400 + 0 * time, "l_copx": 0.2 + 0 * time}
    com = np.column_stack([time, 1.0 + 0.1 * np.sin(np.pi * time)])
    leg = np.stack([np.column_stack([time, np.ones_like(time)]), np.column_stack([time, 0 * time])], axis=1)
    return StudyTrajectories(time=time, body_mass=MASS, joint_angles=angles, joint_moments=moments, grf=grf,
                             com=com, stick_points={"leg_r": leg, "leg_l": leg + 0.05}, events={"take-off": 0.5})


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path, newline="") as stream:
        rows = list(csv.reader(stream))
    return rows[0], np.array(rows[1:], dtype=float)


def test_all_files_written_with_the_agreed_column_names(tmp_path: Path) -> None:
    written = write_study_outputs(tmp_path, synthetic_result(), {"study": "test", "distance_m": 1.7})
    names = {p.name for p in written}
    assert names == {"summary.json", "grf.csv", "grf.sto", "kinematics.csv", "kinematics.sto", "moments.csv",
                     "moments.sto", "powers.csv", "powers.sto", "grf.png", "com_path.png", "joint_angles.png",
                     "moments.png", "powers.png", "animation.gif"}
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names)  # no temporary files left behind
    assert read_csv(tmp_path / "grf.csv")[0] == ["time [s]", "r_fx [N]", "r_fy [N]", "r_copx [m]",
                                                 "l_fx [N]", "l_fy [N]", "l_copx [m]"]
    assert read_csv(tmp_path / "kinematics.csv")[0] == [   # no measured pelvis: the hip against the HAT alone
        "time [s]", "hip_flexion_hat_r [deg]", "knee_flexion_r [deg]", "ankle_dorsiflexion_r [deg]",
        "hip_flexion_hat_l [deg]", "knee_flexion_l [deg]", "ankle_dorsiflexion_l [deg]"]
    assert read_csv(tmp_path / "moments.csv")[0] == [
        "time [s]", "hip_extension_r [Nm/kg]", "knee_extension_r [Nm/kg]", "ankle_plantarflexion_r [Nm/kg]",
        "hip_extension_l [Nm/kg]", "knee_extension_l [Nm/kg]", "ankle_plantarflexion_l [Nm/kg]",
        "support_r [Nm/kg]", "support_l [Nm/kg]"]
    assert read_csv(tmp_path / "powers.csv")[0] == ["time [s]", "hip_r [W/kg]", "knee_r [W/kg]", "ankle_r [W/kg]",
                                                    "hip_l [W/kg]", "knee_l [W/kg]", "ankle_l [W/kg]"]
    assert (tmp_path / "grf.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "animation.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")


def test_values_units_support_moment_and_analytic_powers(tmp_path: Path) -> None:
    result = synthetic_result()
    write_study_outputs(tmp_path, result, {"study": "test"}, animate=False)
    header, kinematics = read_csv(tmp_path / "kinematics.csv")
    np.testing.assert_allclose(kinematics[:, header.index("knee_flexion_r [deg]")], np.degrees(0.5 * result.time), atol=1e-3)
    header, moments = read_csv(tmp_path / "moments.csv")
    support = moments[:, header.index("support_r [Nm/kg]")]
    np.testing.assert_allclose(support, (70.0 - 35.0 + 140.0 * result.time) / MASS, rtol=1e-5, atol=1e-5)
    header, powers = read_csv(tmp_path / "powers.csv")
    # Knee flexes at 0.5 rad/s against an extension moment of -35 N m (a flexor moment): power +17.5 W.
    np.testing.assert_allclose(powers[:, header.index("knee_r [W/kg]")], 17.5 / MASS, rtol=1e-4)
    # Hip: 70 N m extension times extension velocity -d/dt(0.3 sin 2 pi t), interior points (central differences).
    expected = 70.0 * -(0.3 * 2 * np.pi * np.cos(2 * np.pi * result.time)) / MASS
    np.testing.assert_allclose(powers[1:-1, header.index("hip_r [W/kg]")], expected[1:-1], atol=2e-3)


def test_sto_header_and_first_column(tmp_path: Path) -> None:
    path = write_sto(tmp_path / "k.sto", {"time [s]": np.array([0.0, 0.1]), "knee_flexion_r [deg]": np.array([1.0, 2.0])},
                     "kinematics", in_degrees=True)
    lines = path.read_text().splitlines()
    assert lines[:6] == ["kinematics", "version=1", "nRows=2", "nColumns=2", "inDegrees=yes", "endheader"]
    assert lines[6].split("\t") == ["time", "knee_flexion_r"]
    assert [float(v) for v in lines[8].split("\t")] == [0.1, 2.0]
    with pytest.raises(ValueError, match="time"):
        write_sto(tmp_path / "bad.sto", {"x [m]": np.zeros(2)}, "bad")


def test_sto_leaves_out_what_is_unknown_and_says_how_many_rows(tmp_path: Path) -> None:
    """No NaN reaches an .sto: a column with no known value (an unmarked leg) is dropped, a row with one is left
    out and counted in the header."""
    columns = {"time [s]": np.array([0.0, 0.1, 0.2]), "hip_r [deg]": np.array([1.0, np.nan, 3.0]),
               "hip_l [deg]": np.full(3, np.nan)}
    lines = write_sto(tmp_path / "k.sto", columns, "kinematics", in_degrees=True).read_text().splitlines()
    assert lines[:7] == ["kinematics", "version=1", "nRows=2", "nColumns=2", "inDegrees=yes", "rows_left_out=1",
                         "endheader"]
    assert lines[7].split("\t") == ["time", "hip_r"]
    assert [[float(v) for v in line.split("\t")] for line in lines[8:]] == [[0.0, 1.0], [0.2, 3.0]]


def test_json_is_standard_with_nan_as_null_and_csv_round_trips(tmp_path: Path) -> None:
    path = write_json(tmp_path / "s.json", {"distance_m": float("nan"), "n": np.int64(3), "v": np.array([1.5])})
    assert json.loads(path.read_text()) == {"distance_m": None, "n": 3, "v": [1.5]}
    header, values = read_csv(write_csv(tmp_path / "a.csv", {"a [m]": np.array([1.25, -2.0])}))
    assert header == ["a [m]"] and values.ravel().tolist() == [1.25, -2.0]


def test_a_failing_writer_leaves_the_previous_file_intact(tmp_path: Path) -> None:
    target = write_json(tmp_path / "summary.json", {"ok": True})

    class Unserialisable:
        pass
    with pytest.raises(TypeError):
        write_json(target, {"bad": Unserialisable()})
    assert json.loads(target.read_text()) == {"ok": True}
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]


def test_stick_gif_plays_in_real_time_and_draws_both_legs_and_their_ground_reactions(tmp_path: Path) -> None:
    """1 s of motion at 25 frames per second: 26 frames of 40 ms (Pillow merges identical neighbours and adds up
    their durations), equal axes within the size limit, the right leg in C0 and the left in C3, and each loaded
    foot's arrow as long as its force (1 BW = 0.5 m: 300 N of a 70 kg subject is 0.218 m, 400 N 0.291 m)."""
    from PIL import Image

    from gaitjump.problems.shared.stick_animation import ARROW_M_PER_BW, GRAVITY, MAX_SIZE_PX, PALETTE, write_stick_gif

    result = synthetic_result()
    path = write_stick_gif(result, tmp_path / "motion.gif")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["motion.gif"]
    image = Image.open(path)
    durations = []
    for k in range(image.n_frames):
        image.seek(k)
        durations.append(image.info["duration"])
    assert sum(durations) == 26 * 40 and image.size[0] <= MAX_SIZE_PX[0] and image.size[1] <= MAX_SIZE_PX[1]
    image.seek(0)
    frame = np.asarray(image.convert("RGB"))
    colours = {tuple(pixel) for pixel in frame.reshape(-1, 3)}
    assert PALETTE["r"] in colours and PALETTE["l"] in colours
    def extents(colour: tuple[int, int, int]) -> tuple[int, int]:
        """Vertical extent [px] of the leg and of the arrow drawn in a colour: the leg's column is left of its
        foot's centre of pressure (x = 0 and 0.05 m against COPs at 0.1 and 0.2 m); the legend, at the right
        edge, is left out."""
        rows, columns = np.nonzero(np.all(frame[:, : frame.shape[1] // 2] == colour, axis=2))
        split = (columns.min() + columns.max()) / 2
        leg, arrow = columns < split, columns > split
        return int(np.ptp(rows[leg])), int(np.ptp(rows[arrow]))

    rows, _ = np.nonzero(np.all(frame[:, : frame.shape[1] // 2] == PALETTE["l"], axis=2))
    ground = np.nonzero(np.all(frame == PALETTE["ground"], axis=2))[0]
    assert np.bincount(ground).argmax() >= rows.max() - 3   # up is up: the left leg stands on the ground line
    leg, left_arrow = extents(PALETTE["l"])
    _, right_arrow = extents(PALETTE["r"])
    metre = leg / 1.0   # the leg is 1 m tall
    assert left_arrow / metre == pytest.approx(400 / (MASS * GRAVITY) * ARROW_M_PER_BW, abs=0.02)
    assert right_arrow / metre == pytest.approx(300 / (MASS * GRAVITY) * ARROW_M_PER_BW, abs=0.02)


def test_stick_gif_leaves_out_unmeasured_points_and_forces(tmp_path: Path) -> None:
    """A leg whose top point is NaN on some frames (an unmarked segment) and a NaN horizontal force draw nothing
    there: no line to a corner, no arrow; the frames without them are the same pictures as before."""
    from PIL import Image

    from gaitjump.problems.shared.stick_animation import PALETTE, write_stick_gif

    clean = synthetic_result()
    legs = {name: points.copy() for name, points in clean.stick_points.items()}
    legs["leg_r"][:100, 0, :] = np.nan
    grf = dict(clean.grf, r_fx=np.where(clean.time < 0.5, np.nan, clean.grf["r_fx"]))
    holed = StudyTrajectories(time=clean.time, body_mass=clean.body_mass, joint_angles=clean.joint_angles,
                              joint_moments=clean.joint_moments, grf=grf, com=clean.com, stick_points=legs,
                              events=clean.events)
    frames = {}
    for name, result in (("clean", clean), ("holed", holed)):
        image = Image.open(write_stick_gif(result, tmp_path / f"{name}.gif"))
        image.seek(0)
        frames[name] = np.asarray(image.convert("RGB"))
    blue = np.all(frames["holed"] == PALETTE["r"], axis=2)
    assert 0 < blue.sum() < np.all(frames["clean"] == PALETTE["r"], axis=2).sum()
    rows, columns = np.nonzero(blue[:, : blue.shape[1] // 2])
    assert rows.min() > 40 and columns.min() > 40   # nothing drawn toward the top-left corner
    with pytest.raises(ValueError, match="no finite point"):
        write_stick_gif(StudyTrajectories(time=clean.time, body_mass=MASS, joint_angles={}, joint_moments={},
                                          grf=clean.grf, com=clean.com,
                                          stick_points={"leg_r": np.full_like(legs["leg_r"], np.nan)}),
                        tmp_path / "empty.gif")
