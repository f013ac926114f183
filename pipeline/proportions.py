"""A body's proportions as dimensionless numbers, and the species nearest to it.

A species added without a gait starts its search from the shipped gait of the species whose body
is most like its own (`nearest_species`; the workflow's ``genomes: transfer_from: nearest``):
an ape-sized body from the chimpanzee's gait rather than the human's. "Like" is the root mean
square of the log ratios of the `body_proportions` (so a body twice as long-legged counts the
same as one half as long-legged), each proportion weighted alike.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Iterable

from pipeline.gait import leg_length_from_morphology
from pipeline.morphology import Morphology, load_morphology


def body_proportions(morphology: Morphology) -> dict[str, float]:
    """The body's shape, every entry dimensionless except the first (m kg^-1/3):

    - ``leg_length_per_cube_root_mass``: L / M^(1/3), L hip to knee + knee to ankle + ankle height
    - ``thigh_over_shank``: hip to knee over knee to ankle
    - ``foot_over_leg``: each foot segment's length over L
    - ``<segment>_mass_fraction``: the HAT's, one thigh's, one shank's and one foot's share of M
    """
    mass = morphology.total_mass_kg
    leg = leg_length_from_morphology(morphology)
    segments = {s.name: s for s in morphology.segments}
    # each segment found by the joint it hangs from (the tables require the joints, not the segments' names)
    parts = {"hat": morphology.root, **{kind: segments[morphology.joint(f"right_{joint}").child]
                                        for kind, joint in (("thigh", "hip"), ("shank", "knee"), ("foot", "ankle"))}}
    out = {"leg_length_per_cube_root_mass": leg / mass ** (1 / 3),
           "thigh_over_shank": morphology.joint("right_knee").position_m[0] / morphology.joint("right_ankle").position_m[0],
           "foot_over_leg": parts["foot"].length_m / leg}
    for kind, segment in parts.items():
        out[f"{kind}_mass_fraction"] = segment.mass_kg / mass
    return out


def proportion_distance(a: dict[str, float], b: dict[str, float]) -> float:
    """Root mean square of the log ratios of two bodies' proportions (0: the same shape)."""
    logs = [math.log(a[k] / b[k]) for k in a]
    return math.sqrt(sum(x * x for x in logs) / len(logs))


def nearest_species(target: str | Path, candidates: Iterable[str | Path]) -> tuple[Path, float]:
    """(candidate folder, distance) of the candidate morphology nearest ``target`` in body
    proportions, the target itself left out; ties go to the first listed."""
    target = Path(target)
    mine = body_proportions(load_morphology(target))
    scored = [(proportion_distance(mine, body_proportions(load_morphology(c))), Path(c))
              for c in candidates if Path(c).resolve() != target.resolve()]
    if not scored:
        raise ValueError(f"{target}: no other morphology to compare its body with")
    distance, folder = min(scored, key=lambda pair: pair[0])
    return folder, distance
