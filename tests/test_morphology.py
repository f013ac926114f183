"""Tests for pipeline/morphology.py: the human loads in SI units, and each malformed copy is
rejected with a message naming the file, row and column of the problem."""
from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

from morphology_edits import copy_human, drop_rows, only_problem, problems_of, replace_in, where
from pipeline.morphology import load_morphology

REPO = Path(__file__).resolve().parents[1]
HUMAN = REPO / "morphologies" / "human"


# --- the human baseline ------------------------------------------------------------------

@pytest.fixture(scope="module")
def human():
    return load_morphology(HUMAN)


def test_human_mass_is_sum_of_table2_segments(human):
    assert human.total_mass_kg == pytest.approx(68.04, abs=1e-9)
    assert human.body_mass_kg == 68.04
    assert [s.name for s in human.segments][0] == "hat" and human.root.name == "hat"
    assert len(human.segments) == 7 and len(human.joints) == 6 and len(human.muscles) == 12


def test_human_joint_limits_are_converted_from_degrees_once(human):
    knee = human.joint("right_knee")
    assert knee.flexion_limit_rad == pytest.approx(math.pi / 2, abs=1e-12)
    assert knee.extension_limit_rad == 0.0
    ankle = human.joint("left_ankle")
    assert ankle.extension_limit_rad == pytest.approx(math.radians(30), abs=1e-12)  # 0.524, not 0.0091
    assert ankle.flexion_limit_rad == pytest.approx(math.pi / 3, abs=1e-12)
    assert human.joint("right_hip").angle_range_rad == pytest.approx((-math.radians(10), math.pi / 2))


def test_human_flexion_senses_follow_the_anatomical_convention(human):
    # counterclockwise seen from the right, walker facing +x: hip +1, knee and ankle -1
    assert {j.kind: j.flexion_sign for j in human.joints} == {"hip": 1.0, "knee": -1.0, "ankle": -1.0}


def test_human_hat_inertia_about_cm_by_parallel_axis(human):
    hat = human.segment("hat")
    assert hat.com_m == (-0.328, 0.0)
    assert hat.inertia_about_com_kg_m2 == pytest.approx(5.84 - 39 * 0.328**2, abs=1e-12)
    assert hat.inertia_about_com_kg_m2 == pytest.approx(1.644, abs=5e-4)
    assert hat.derived == ("length_m",)


def test_human_muscles_and_contacts(human):
    knee_extensor = next(m for m in human.muscles if m.name == "right_knee_extensor")
    assert [p.segment for p in knee_extensor.path] == ["right_thigh", "right_shank", "right_shank"]
    assert knee_extensor.path[1].position_m == (-0.03, 0.06)  # patella via point
    assert human.max_tension_N(knee_extensor) == pytest.approx(0.024 * 200_000)
    assert sorted(c.name for c in human.contacts) == ["left_heel", "left_toe", "right_heel", "right_toe"]


# --- malformed copies: each edit is reported at its file, row and column ---------------------

def test_missing_column_is_named_with_the_header_row(tmp_path):
    folder = copy_human(tmp_path)
    replace_in(folder, "segments.csv", "mass_kg", "mass")  # header cell renamed
    problem = only_problem(folder)
    assert problem.startswith(where(folder, "segments.csv", 1, "mass_kg"))
    assert "expected column 'mass_kg'" in problem and "'mass'" in problem


def test_text_in_a_number_cell_is_quoted(tmp_path):
    folder = copy_human(tmp_path)
    replace_in(folder, "segments.csv", "right_thigh,hat,right,0.396,10.36", "right_thigh,hat,right,0.396,ten")
    problem = only_problem(folder)
    assert problem == where(folder, "segments.csv", 3, "mass_kg") + "expected a number, found 'ten'"


def test_negative_mass_is_rejected(tmp_path):
    folder = copy_human(tmp_path)
    replace_in(folder, "segments.csv", "left_shank,left_thigh,left,0.430,3.16", "left_shank,left_thigh,left,0.430,-3.16")
    problem = only_problem(folder)
    assert problem.startswith(where(folder, "segments.csv", 6, "mass_kg"))
    assert "expected a positive number, found -3.16" in problem


def test_negative_joint_limit_asks_for_a_magnitude(tmp_path):
    # a signed range (-10 ... 90) typed as in a simulator file instead of two magnitudes
    folder = copy_human(tmp_path)
    replace_in(folder, "joints.csv", "right,0.0,0.0,counterclockwise,10,90", "right,0.0,0.0,counterclockwise,-10,90")
    problem = only_problem(folder)
    assert problem.startswith(where(folder, "joints.csv", 2, "extension_limit_deg"))
    assert "found -10" in problem and "write 10" in problem


def test_zero_range_of_motion_is_rejected(tmp_path):
    folder = copy_human(tmp_path)
    replace_in(folder, "joints.csv", "right_knee,right_thigh,right_shank,right,0.396,0.0,clockwise,0,90",
               "right_knee,right_thigh,right_shank,right,0.396,0.0,clockwise,0,0")
    problem = only_problem(folder)
    assert problem.startswith(where(folder, "joints.csv", 4, "flexion_limit_deg"))
    assert "could not move" in problem


def test_swapped_knee_limits_are_flagged(tmp_path):
    folder = copy_human(tmp_path)
    replace_in(folder, "joints.csv", "left_knee,left_thigh,left_shank,left,0.396,0.0,clockwise,0,90",
               "left_knee,left_thigh,left_shank,left,0.396,0.0,clockwise,90,0")
    problem = only_problem(folder)
    assert problem.startswith(where(folder, "joints.csv", 5, "flexion_limit_deg")) and "swapped" in problem


def test_limits_in_radians_are_recognised(tmp_path):
    folder = copy_human(tmp_path)
    replace_in(folder, "joints.csv", "right,0.430,0.0,clockwise,30,60", "right,0.430,0.0,clockwise,0.524,1.047")
    problem = only_problem(folder)
    assert problem.startswith(where(folder, "joints.csv", 6, "flexion_limit_deg")) and "radians" in problem


def test_wrong_flexion_sense_names_the_convention(tmp_path):
    folder = copy_human(tmp_path)
    replace_in(folder, "joints.csv", "right,0.396,0.0,clockwise", "right,0.396,0.0,counterclockwise")
    problem = only_problem(folder)
    assert problem.startswith(where(folder, "joints.csv", 4, "flexion_sense"))
    assert "expected 'clockwise'" in problem and "found 'counterclockwise'" in problem


def test_unknown_segment_in_a_muscle_path_is_named(tmp_path):
    folder = copy_human(tmp_path)
    replace_in(folder, "muscle_paths.csv", "right_hip_flexor,insertion,right_thigh",
               "right_hip_flexor,insertion,right_thihg")
    problem = only_problem(folder)
    assert problem.startswith(where(folder, "muscle_paths.csv", 5, "segment"))
    assert "found 'right_thihg'" in problem and "did you mean 'right_thigh'" in problem


def test_missing_left_side_muscle_is_reported_at_its_right_twin(tmp_path):
    folder = copy_human(tmp_path)
    drop_rows(folder, "muscles.csv", "left_knee_flexor")
    drop_rows(folder, "muscle_paths.csv", "left_knee_flexor")
    problems = problems_of(folder)
    assert where(folder, "muscles.csv", 5, "muscle") + (
        "expected the muscle 'left_knee_flexor' on the other side too, found only 'right_knee_flexor'") in problems
    assert any("flexor of 'left_knee'" in p for p in problems)


def test_unknown_joint_named_by_a_muscle(tmp_path):
    folder = copy_human(tmp_path)
    replace_in(folder, "muscles.csv", "left_ankle_flexor,left,left_ankle", "left_ankle_flexor,left,left_ankel")
    problem = only_problem(folder)
    assert problem.startswith(where(folder, "muscles.csv", 13, "joint"))
    assert "expected a joint named in joints.csv, found 'left_ankel'" in problem


def test_muscle_pulling_against_its_action_is_caught(tmp_path):
    # the hamstrings labelled as an extensor: its path flexes the knee (moment arm +26 mm)
    folder = copy_human(tmp_path)
    replace_in(folder, "muscles.csv", "right_knee_flexor,right,right_knee,flexor",
               "right_knee_flexor,right,right_knee,extensor")
    problems = problems_of(folder)
    assert any(p.startswith(where(folder, "muscles.csv", 5, "action")) and "+26.0 mm" in p for p in problems)


def test_limb_length_must_reach_the_distal_joint(tmp_path):
    folder = copy_human(tmp_path)
    replace_in(folder, "segments.csv", "right_shank,right_thigh,right,0.430", "right_shank,right_thigh,right,0.530")
    problem = only_problem(folder)
    assert problem.startswith(where(folder, "segments.csv", 5, "length_m")) and "right_ankle" in problem


def test_every_problem_is_reported_in_one_error(tmp_path):
    folder = copy_human(tmp_path)
    replace_in(folder, "segments.csv", "right_thigh,hat,right,0.396,10.36", "right_thigh,hat,right,0.396,ten")
    replace_in(folder, "joints.csv", "right,0.0,0.0,counterclockwise,10,90", "right,0.0,0.0,counterclockwise,-10,90")
    replace_in(folder, "muscles.csv", "left_ankle_flexor,left,left_ankle", "left_ankle_flexor,left,left_ankel")
    replace_in(folder, "contacts.csv", "left_toe,left_foot,left,0.05,0.15", "left_toe,left_foot,left,0.05,")
    problems = problems_of(folder)
    assert len(problems) == 4, "\n".join(problems)
    assert problems[0].startswith(where(folder, "segments.csv", 3, "mass_kg"))
    assert problems[1].startswith(where(folder, "joints.csv", 2, "extension_limit_deg"))
    assert problems[2].startswith(where(folder, "muscles.csv", 13, "joint"))
    assert problems[3] == where(folder, "contacts.csv", 5, "y_anterior_m") + "expected a number, found an empty cell"


def test_missing_folder_and_file(tmp_path):
    assert problems_of(tmp_path / "nowhere")[0].endswith("found no such directory")
    folder = copy_human(tmp_path)
    (folder / "contacts.csv").unlink()
    assert only_problem(folder).startswith(f"{folder / 'contacts.csv'}: file missing")


# --- the command line --------------------------------------------------------------------

def run_validate(folder: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pipeline", "validate", str(folder)], cwd=REPO,
                          capture_output=True, text=True, timeout=60)


def test_validate_command_accepts_the_human():
    result = run_validate(HUMAN)
    assert result.returncode == 0, result.stderr
    assert "valid" in result.stdout and "68.04 kg" in result.stdout


def test_validate_command_lists_problems_without_traceback(tmp_path):
    folder = copy_human(tmp_path)
    replace_in(folder, "segments.csv", "right_thigh,hat,right,0.396,10.36", "right_thigh,hat,right,0.396,ten")
    replace_in(folder, "muscles.csv", "left_ankle_flexor,left,left_ankle", "left_ankle_flexor,left,left_ankel")
    result = run_validate(folder)
    assert result.returncode == 1
    assert "Traceback" not in result.stderr
    assert "invalid morphology (2 problems)" in result.stderr
    assert f"{folder / 'segments.csv'}:3:mass_kg: expected a number, found 'ten'" in result.stderr
    assert f"{folder / 'muscles.csv'}:13:joint:" in result.stderr


# --- ranges, muscle length conventions, standing posture ---------------------------------

def add_columns(folder: Path, filename: str, columns: list[str], values: dict[int, list[str]]) -> None:
    """Append ``columns`` to a table; ``values`` maps a data row number (header = 1) to its cells."""
    path = folder / filename
    lines = path.read_text(encoding="utf-8").splitlines()
    out = [lines[0] + "," + ",".join(columns)]
    for number, line in enumerate(lines[1:], start=2):
        out.append(line + "," + ",".join(values.get(number, [""] * len(columns))))
    path.write_text("\n".join(out) + "\n", encoding="utf-8")


def test_range_columns_are_loaded_with_their_source(tmp_path):
    folder = copy_human(tmp_path)
    add_columns(folder, "segments.csv", ["mass_kg_low", "mass_kg_high", "range_source"],
                {2: ["35", "42", "a cited estimate"]})
    m = load_morphology(folder)
    assert m.ranges[("segments.csv", "hat", "mass_kg")] == (35.0, 42.0, "a cited estimate")


def test_range_low_above_high_is_rejected_with_file_row_column(tmp_path):
    folder = copy_human(tmp_path)
    add_columns(folder, "segments.csv", ["mass_kg_low", "mass_kg_high", "range_source"],
                {3: ["12", "9", "a cited estimate"]})
    message = only_problem(folder)
    assert message.startswith(where(folder, "segments.csv", 3, "mass_kg_low"))
    assert "12 > 9" in message


def test_value_outside_its_range_is_rejected(tmp_path):
    folder = copy_human(tmp_path)
    add_columns(folder, "muscles.csv", ["pcsa_m2_low", "pcsa_m2_high", "range_source"],
                {2: ["0.02", "0.03", "a cited estimate"]})
    message = only_problem(folder)
    assert message.startswith(where(folder, "muscles.csv", 2, "pcsa_m2"))
    assert "[0.02, 0.03]" in message


def test_metadata_range_of_body_mass(tmp_path):
    folder = copy_human(tmp_path)
    meta = folder / "metadata.yaml"
    meta.write_text(meta.read_text() + "ranges:\n  body_mass_kg: {low: 70, high: 60, source: x}\n")
    assert "ranges.body_mass_kg.low: expected low <= high, found 70 > 60" in only_problem(folder)


def test_fibre_convention_uses_fibre_lengths_and_its_constants(human):
    hip = next(m for m in human.muscles if m.name == "right_hip_extensor")
    assert human.vmax_m_per_s(hip) == pytest.approx(6.0 * 0.26)
    assert human.vmax_m_per_s(hip, "fibre") == pytest.approx(12.0 * 0.130)
    assert human.max_tension_N(hip, "fibre") == pytest.approx(0.014 * 250000)
    with pytest.raises(ValueError, match="'whole' or 'fibre'"):
        human.max_tension_N(hip, "tendon")


def test_standing_posture_loads_in_radians_and_defaults_to_zero(tmp_path, human):
    assert human.standing_flexion_rad == {"hip": 0.0, "knee": 0.0, "ankle": 0.0}
    folder = copy_human(tmp_path)
    meta = folder / "metadata.yaml"
    meta.write_text(meta.read_text() + "standing_posture: {hip_flexion_deg: 20, knee_flexion_deg: 30, "
                    "ankle_flexion_deg: -10, source: a cited posture}\n")
    m = load_morphology(folder)
    assert m.standing_flexion_rad == pytest.approx({"hip": math.radians(20), "knee": math.radians(30),
                                                    "ankle": math.radians(-10)})


def test_standing_posture_outside_the_joint_range_is_rejected(tmp_path):
    folder = copy_human(tmp_path)
    meta = folder / "metadata.yaml"
    meta.write_text(meta.read_text() + "standing_posture: {knee_flexion_deg: -5, source: x}\n")
    assert "standing_posture.knee_flexion_deg: expected a flexion within the joint's range [0, 90]" \
        in only_problem(folder)
