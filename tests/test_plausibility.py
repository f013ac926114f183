"""Plausibility warnings (issue 23 item 1): a body far outside hominoid proportions is said out
loud by `validate` and `derive`, naming the file, row and column; the shipped bodies are quiet."""
from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from pipeline.derive import derive_morphology
from pipeline.morphology import load_morphology
from pipeline.plausibility import body_warnings

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = sorted(p.parent.name for p in (ROOT / "morphologies").glob("*/metadata.yaml"))


@pytest.mark.parametrize("name", SHIPPED)
def test_every_shipped_body_is_plausible(name):
    assert body_warnings(load_morphology(ROOT / "morphologies" / name)) == []


def test_a_femur_typed_as_2_8_m_for_30_kg_is_flagged_by_derive(tmp_path):
    """The issue's example: derive writes it (it is a valid table), and says twice why it is odd."""
    out = tmp_path / "odd"
    result = subprocess.run([sys.executable, "-m", "pipeline", "derive", "--body-mass", "30", "--thigh", "2.8",
                             "--shank", "0.3", "--foot", "0.15", "--species", "Pan sp.", "--specimen", "typo",
                             "--out", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "2 plausibility warnings above" in result.stdout
    warnings = [line for line in result.stderr.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 2
    assert "leg length 3.150 m for 30.0 kg" in warnings[0] and "joints.csv" in warnings[0]
    assert "thigh 2.800 m over shank 0.300 m is 9.33" in warnings[1]


def test_a_plausible_derived_body_is_quiet(tmp_path):
    """A 30 kg body with A.L. 288-1's leg proportions derived from the human passes unflagged."""
    morphology = derive_morphology(ROOT / "morphologies" / "human", tmp_path / "small", body_mass_kg=30.0,
                                   thigh_m=0.28, shank_m=0.26, foot_m=0.15, species="Australopithecus sp.",
                                   specimen="test")
    assert body_warnings(morphology) == []


def test_a_heavy_shank_and_an_odd_inertia_name_their_row_and_column(tmp_path):
    folder = tmp_path / "human"
    shutil.copytree(ROOT / "morphologies" / "human", folder)
    table = pd.read_csv(folder / "segments.csv", dtype=str, keep_default_na=False)
    shank = table["segment"].isin(["right_shank", "left_shank"])
    table.loc[shank, "mass_kg"] = "12.0"          # 0.18 of the body instead of 0.046, inertia alike
    inertia = table.loc[shank, "inertia_about_origin_kg_m2"].astype(float)
    table.loc[shank, "inertia_about_origin_kg_m2"] = [f"{i * 12.0 / 3.16:.6f}" for i in inertia]
    table.loc[table["segment"] == "hat", "mass_kg"] = f"{39.0 - 2 * (12.0 - 3.16):.2f}"  # the body mass kept
    thigh = table["segment"].isin(["right_thigh", "left_thigh"])
    # about the origin only the parallel-axis share: the radius of gyration about the centre of mass is ~0
    com = table.loc[thigh, "com_x_distal_m"].astype(float)
    table.loc[thigh, "inertia_about_origin_kg_m2"] = [f"{10.36 * c * c + 1e-5:.6f}" for c in com]
    table.to_csv(folder / "segments.csv", index=False)
    warnings = body_warnings(load_morphology(folder), str(folder))
    assert any(w.startswith(f"{folder}/segments.csv, row right_shank, column mass_kg:") and "plausible for a shank"
               in w for w in warnings)
    assert any(w.startswith(f"{folder}/segments.csv, row right_thigh, column inertia_about_origin_kg_m2:")
               for w in warnings)
    assert any(w.startswith(f"{folder}/segments.csv, row hat, column mass_kg:") for w in warnings)
    assert not any("left_" in w for w in warnings)   # the mirrored side is not said twice
    result = subprocess.run([sys.executable, "-m", "pipeline", "validate", str(folder)], cwd=ROOT,
                            capture_output=True, text=True)
    assert result.returncode == 0 and "plausibility warnings above" in result.stdout
    assert "row right_shank, column mass_kg" in result.stderr


# --- the nearest body (issue 23 item 2) -------------------------------------------------------

def test_each_body_is_nearest_itself_and_the_fossil_human_nearest_the_human():
    from pipeline.proportions import body_proportions, nearest_species, proportion_distance

    folders = [ROOT / "morphologies" / name for name in SHIPPED]
    human = body_proportions(load_morphology(ROOT / "morphologies" / "human"))
    assert proportion_distance(human, human) == 0.0
    doubled = {**human, "thigh_over_shank": 2 * human["thigh_over_shank"]}
    halved = {**human, "thigh_over_shank": human["thigh_over_shank"] / 2}
    assert proportion_distance(human, doubled) == pytest.approx(proportion_distance(human, halved))
    assert nearest_species(ROOT / "morphologies" / "knm-wt-15000", folders)[0].name == "human"
    assert nearest_species(ROOT / "morphologies" / "orangutan", folders)[0].name == "chimpanzee"


def test_a_new_ape_starts_from_the_nearest_bodys_gait_in_the_default_workflow(tmp_path):
    """Derived from the chimpanzee's tables at 45 kg, a body without a gait starts its search from
    the chimpanzee's shipped gait under the default config, from the human's with transfer_from: human."""
    from tests.test_workflow import snakemake
    folder = tmp_path / "morphologies"
    folder.mkdir()
    for name in ("human", "chimpanzee"):
        shutil.copytree(ROOT / "morphologies" / name, folder / name)
    derive_morphology(folder / "chimpanzee", folder / "ape", body_mass_kg=45.0, thigh_m=0.24, shank_m=0.235,
                      foot_m=0.17, species="Pan sp.", specimen="test")
    for transfer, donor in (("nearest", "chimpanzee"), ("human", "human")):
        result = snakemake("-n", "-p", "--configfile", "config/default.yaml", "--config", f"morphologies={folder}",
                           f"results={tmp_path}/results", f"genomes={{'transfer_from': '{transfer}'}}",
                           "species=[human,chimpanzee,ape]")
        assert result.returncode == 0, result.stderr[-3000:] + result.stdout[-3000:]
        searches = [line for line in result.stdout.splitlines() if "-m pipeline evolve" in line and "/ape/" in line]
        assert searches and all(f"--genome {folder}/{donor}/genomes/best.json" in s for s in searches), searches
