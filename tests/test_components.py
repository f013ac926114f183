"""Controller components (pipeline/components.py) and the kernel's controller layout
(pipeline/controller_layout.py): declared parameters, packing, and the body scaling that
makes one gait mean the same thing in every body."""
from __future__ import annotations

import re
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from pipeline import controller_layout as layout
from pipeline.components import (REFERENCE_LIMITS_DEG, HeelStrike, JointServos, Schedule, SwingHips, TrunkReflex,
                                 components_for, declared_parameters, pack_controller, servo_gene, servo_targets,
                                 to_body_scaling, to_si_scaling)
from pipeline.controller import ControllerSettings, load_genome
from pipeline.model import BodyModel
from pipeline.morphology import load_morphology
from pipeline.simulate import genome_settings

ROOT = Path(__file__).resolve().parents[1]
HUMAN = ROOT / "morphologies" / "human"
BEST = HUMAN / "genomes" / "best.json"


@pytest.fixture(scope="module")
def human_model():
    return BodyModel(load_morphology(HUMAN))


def shipped_controller() -> ControllerSettings:
    return ControllerSettings(**genome_settings(BEST)["controller"])


def test_every_component_declares_named_bounded_parameters_with_units():
    expected = {Schedule: {"schedule.duration_min", "schedule.duration_max", "schedule.activation_scale"},
                JointServos: {"servo.stiffness", "servo.damping"}, SwingHips: {"swing_hips.foot_placement"},
                TrunkReflex: {"trunk_reflex.stiffness", "trunk_reflex.damping", "trunk_reflex.target_rad"},
                HeelStrike: set()}
    for cls, names in expected.items():
        for scaling in ("none", "body"):
            params = cls().parameters(scaling)
            assert set(params.names) == names
            for p in params:
                assert p.name.startswith(cls.name + ".") and p.low < p.high and p.doc is not None
                assert p.unit or p.name == "schedule.activation_scale"
    # units follow the scaling
    assert JointServos().parameters("none")["servo.stiffness"].unit == "level/rad"
    assert "joint strength" in JointServos().parameters("body")["servo.stiffness"].unit
    assert Schedule().parameters("body")["schedule.duration_min"].unit == "sqrt(L/g)"


def test_the_shipped_gait_asks_for_every_feedback_component():
    parts = components_for(shipped_controller())
    assert [p.name for p in parts] == ["schedule", "servo", "swing_hips", "trunk_reflex", "heel_strike"]
    assert len(declared_parameters(shipped_controller())) == 9
    assert [p.name for p in components_for(ControllerSettings())] == ["schedule", "trunk_reflex"]


def test_packing_writes_each_component_where_the_layout_says(human_model):
    settings = shipped_controller()
    genome = load_genome(BEST)
    c = human_model.controller
    pack_controller(c, genome, settings, human_model.body_scale())
    genes = genome.reshape(5, 7)
    durations = settings.duration_min_s + (settings.duration_max_s - settings.duration_min_s) * np.abs(genes[:, 0])
    np.testing.assert_array_equal(layout.view(c, "durations_s"), durations)
    np.testing.assert_array_equal(layout.view(c, "servo_gain"), np.full(6, settings.servo_gain_per_rad))
    np.testing.assert_array_equal(layout.view(c, "servo_rate_gain"), np.full(6, settings.servo_gain_per_rad_s))
    np.testing.assert_array_equal(layout.view(c, "trunk_gain"), np.full(2, settings.trunk_reflex_gain_per_rad))
    assert c[layout.FOOT_PLACEMENT] == settings.foot_placement_gain_rad_per_m_s
    assert c[layout.SWING_WORLD] == 1.0 and c[layout.FEEDBACK_ON] == 1.0
    targets = layout.view(c, "levels").reshape(5, 6)
    np.testing.assert_array_equal(targets, servo_targets(genes[:, 1:], human_model.body_scale()))
    # the paper's controller: open-loop levels, no feedback packed
    pack_controller(c, genome, ControllerSettings(), human_model.body_scale())
    np.testing.assert_array_equal(layout.view(c, "levels"), genes[:, 1:].ravel())
    assert c[layout.FEEDBACK_ON] == 0.0 and not layout.view(c, "servo_mask").any()
    np.testing.assert_array_equal(layout.view(c, "durations_s"), np.maximum(np.abs(genes[:, 0]), 1e-3))


def test_servo_genes_mean_the_reference_anatomical_angle():
    for kind, (ext, flex) in REFERENCE_LIMITS_DEG.items():
        for flexion_deg in (-ext, 0.0, 0.5 * (flex - ext), flex):
            gene = servo_gene(kind, np.radians(flexion_deg))
            sign = 1.0 if kind == "hip" else -1.0
            channel = {"hip": 0, "knee": 1, "ankle": 2}[kind]
            wide = np.radians(200.0)
            from pipeline.components import BodyScale
            body = BodyScale(1.0, 1.0, 9.81, np.ones(6), np.full(6, -wide), np.full(6, wide),
                             np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0]))
            genes = np.zeros(6)
            genes[channel] = gene
            assert servo_targets(genes, body)[channel] == pytest.approx(sign * np.radians(flexion_deg), abs=1e-12)


def test_no_numeric_controller_index_outside_the_layout():
    """Indices into the controller array live in pipeline/controller_layout.py only."""
    pattern = re.compile(r"controller\[\s*-?\d")
    offenders = []
    for folder in ("pipeline", "tests", "bench"):
        for path in (ROOT / folder).rglob("*.py"):
            if path.name == "controller_layout.py":
                continue
            for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                if pattern.search(line):
                    offenders.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()}")
    assert not offenders, "\n".join(offenders)


def test_body_scaling_of_the_human_gait_packs_the_same_controller(human_model):
    """The shipped gait re-expressed in body units packs the same controller array."""
    body = human_model.body_scale()
    si = shipped_controller()
    dimensionless = to_body_scaling(si, body)
    assert dimensionless.scaling == "body" and dimensionless.servo_gain_per_rad != si.servo_gain_per_rad
    genome = load_genome(BEST)
    a = human_model.controller.copy()
    pack_controller(a, genome, si, body)
    b = human_model.controller.copy()
    pack_controller(b, genome, dimensionless, body)
    np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-15)
    back = to_si_scaling(dimensionless, body)
    for field in ("servo_gain_per_rad", "duration_max_s", "foot_placement_gain_rad_per_m_s"):
        assert getattr(back, field) == pytest.approx(getattr(si, field), rel=1e-12)


def _scaled_human(folder: Path, s: float) -> Path:
    """The human scaled geometrically by ``s`` (lengths × s, masses × s³, inertias × s⁵,
    PCSA × s²): a body dynamically similar to the human."""
    shutil.copytree(HUMAN, folder, ignore=shutil.ignore_patterns("genomes"))
    for csv in folder.glob("*.csv"):
        table = pd.read_csv(csv)
        for column in table.columns:
            base = column.removesuffix("_low").removesuffix("_high")  # a range scales with its column
            for suffix, power in (("_kg_m2", 5), ("_m2", 2), ("_kg", 3), ("_m", 1)):
                if base.endswith(suffix):
                    table[column] = table[column] * s ** power
                    break
        table.to_csv(csv, index=False)
    meta = yaml.safe_load((folder / "metadata.yaml").read_text())
    meta["body_mass_kg"] = meta["body_mass_kg"] * s ** 3
    (folder / "metadata.yaml").write_text(yaml.safe_dump(meta))
    return folder


def test_a_gait_in_body_units_means_the_same_in_a_scaled_human(tmp_path, human_model):
    """Durations scale with √(L/g), stiffness (level per rad) with m g L / τ — for a human
    scaled by s: τ ∝ s³ (PCSA s², moment arm s), m g L ∝ s⁴, so level per rad ∝ s — and the
    foot-placement gain with 1/√(g L)."""
    s = 1.25
    big = BodyModel(load_morphology(_scaled_human(tmp_path / "big", s)))
    small_body, big_body = human_model.body_scale(), big.body_scale()
    np.testing.assert_allclose(big_body.max_torque_N_m / small_body.max_torque_N_m, s ** 3, rtol=1e-9)
    gait = to_body_scaling(shipped_controller(), small_body)
    genome = load_genome(BEST)
    a, b = human_model.controller.copy(), big.controller.copy()
    pack_controller(a, genome, gait, small_body)
    pack_controller(b, genome, gait, big_body)
    length_ratio = big_body.leg_length_m / small_body.leg_length_m
    assert length_ratio == pytest.approx(s, rel=2e-3)  # not exact: contact sink is not scaled
    np.testing.assert_allclose(layout.view(b, "durations_s") / layout.view(a, "durations_s"), np.sqrt(length_ratio),
                               rtol=1e-12)
    np.testing.assert_allclose(layout.view(b, "servo_gain") / layout.view(a, "servo_gain"),
                               s ** 4 / s ** 3 * length_ratio / s, rtol=1e-9)
    np.testing.assert_allclose(layout.view(b, "servo_rate_gain") / layout.view(a, "servo_rate_gain"),
                               length_ratio * np.sqrt(length_ratio), rtol=1e-9)
    assert b[layout.FOOT_PLACEMENT] / a[layout.FOOT_PLACEMENT] == pytest.approx(1 / np.sqrt(length_ratio), rel=1e-12)
    # servo targets are anatomical angles: the same in both bodies
    np.testing.assert_array_equal(layout.view(b, "levels"), layout.view(a, "levels"))


def test_literal_durations_do_not_convert():
    with pytest.raises(ValueError, match="only bounded durations convert"):
        to_body_scaling(ControllerSettings(), None)
    with pytest.raises(ValueError, match="scaling"):
        ControllerSettings(scaling="metric")
