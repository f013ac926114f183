"""Body check: a morphology's proportions, strength, muscle speeds and feet beside the human's.

``python -m pipeline body-check morphologies/NAME [...]`` prints the table; `body_check` returns
it as a pandas DataFrame (one row per quantity) and `body_check_html` renders it for the species
and comparison reports. Rules:

- **maximal joint torque** of a muscle group = max over the joint's range of motion (1 deg
  steps, from its extension limit to its flexion limit, the other joints straight) of the
  group's pulling moment arm (−dL/dθ of its path, taken positive in the direction its action
  says) × T0 (PCSA × specific tension of the muscle length convention); one leg;
- it is reported per **body weight × leg length** (m g (thigh + shank)), dimensionless, and as
  a ratio to the human's; a ratio below `WEAK_RATIO` or above 1 / `WEAK_RATIO` is flagged;
- **vmax** per group in m/s = vmax (lengths/s) × resting length of the convention;
- **mass fractions** are per segment (one side) of the body mass; **contact geometry** is the
  heel's distance behind and the toe's ahead of the ankle and the ankle's height above them;
- published values come from REFERENCE-listed sources where one exists (body mass ranges:
  Smith & Jungers 1997), flagged when the table is outside them.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from pipeline.constants import GRAVITY_M_PER_S2
from pipeline.morphology import Morphology, MorphologyError, Muscle, load_morphology, standing_origins_m, _descends_from, _model_xy
from pipeline.morphology import mtu_length_m, mtu_moment_arms_m

WEAK_RATIO = 0.5  # flag a strength or speed below half (or above twice) the human's
HUMAN_DIR = Path(__file__).resolve().parents[1] / "morphologies" / "human"
# published body mass ranges (kg) of adults, by species name in metadata.yaml
PUBLISHED_MASS_KG = {
    "Pan troglodytes": (40.0, 60.0, "Smith & Jungers 1997 J Hum Evol 32:523 (males about 40-60 kg)"),
    "Pongo sp.": (36.0, 78.0, "Smith & Jungers 1997 J Hum Evol 32:523 (females about 36, males about 78 kg)"),
}
# published maximal isometric torques per body mass (N m/kg) of adult humans: (group, flexion angle deg)
# -> (low, high, source); they flag the genus Homo only (no ape joint torques were found)
_KNEE_NORMS = ("Normative torque values of knee extensors and flexors, 35 trained men aged 18-41, maximal "
               "isometric at 80 deg of knee flexion: extensors 2.74 +- 0.58 (range 1.51-4.08), flexors 1.24 +- 0.30 "
               "(0.64-2.05) N m/kg (Arthrosc Sports Med Rehabil 2024, doi 10.1016/j.asmr.2023.100861, PMC10823066)")
PUBLISHED_TORQUE_N_M_PER_KG = {("knee_extensor", 80.0): (1.51, 4.08, _KNEE_NORMS),
                               ("knee_flexor", 80.0): (0.64, 2.05, _KNEE_NORMS)}
ANTI_GRAVITY = {"hip": "extensor", "knee": "extensor", "ankle": "flexor"}  # ankle flexor = plantarflexor


# ---------------------------------------------------------------------------------------
# moment arms over the joint's range


def flexion_moment_arms_m(morphology: Morphology, muscle: Muscle, angles_rad) -> np.ndarray:
    """Flexion moment arm −dL/dθ (m) of ``muscle`` at each flexion angle of its joint, others straight."""
    segments = {s.name: s for s in morphology.segments}
    joints = {j.name: j for j in morphology.joints}
    joint = joints[muscle.joint]
    origins = standing_origins_m(segments, joints)
    moving = {s for s in segments if _descends_from(s, joint.child, segments)}
    pivot = np.array(origins[joint.child])
    pts = np.array([np.add(origins[p.segment], _model_xy(p.position_m)) for p in muscle.path])
    move = np.array([p.segment in moving for p in muscle.path])

    def length(flexion: float) -> float:
        a = joint.flexion_sign * flexion
        c, s = math.cos(a), math.sin(a)
        d = pts - pivot
        turned = np.where(move[:, None], pivot + np.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]], 1), pts)
        return float(np.sum(np.linalg.norm(np.diff(turned, axis=0), axis=1)))

    h = 1e-5
    return np.array([-(length(a + h) - length(a - h)) / (2 * h) for a in angles_rad])


def joint_angles_rad(morphology: Morphology, joint_name: str, step_deg: float = 1.0) -> np.ndarray:
    """Flexion angles from the extension limit (negative) to the flexion limit, rad."""
    j = morphology.joint(joint_name)
    lo, hi = -math.degrees(j.extension_limit_rad), math.degrees(j.flexion_limit_rad)
    return np.radians(np.append(np.arange(lo, hi, step_deg), hi))


def max_torque(morphology: Morphology, muscle: Muscle, convention: str = "whole") -> tuple[float, float, float]:
    """(maximal torque N m, flexion angle of the maximum deg, pulling moment arm standing m) of one group."""
    angles = joint_angles_rad(morphology, muscle.joint)
    arms = flexion_moment_arms_m(morphology, muscle, angles)
    pull = arms if muscle.action == "flexor" else -arms
    i = int(np.argmax(pull))
    standing = float(np.interp(0.0, angles, pull))
    return max(float(pull[i]), 0.0) * morphology.max_tension_N(muscle, convention), math.degrees(angles[i]), standing


# ---------------------------------------------------------------------------------------
# standing: torques the posture needs against those the muscles can give


def _rot(v, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def posture_points(morphology: Morphology, flexion_rad: dict) -> dict:
    """World (x forward, y up; hip at 0, 0) origin, angle and CM of every segment with the HAT upright and
    each side's joints at ``flexion_rad`` {"hip", "knee", "ankle"} (rad)."""
    by_child = {j.child: j for j in morphology.joints}
    out = {}
    for seg in morphology.segments:  # parents come first
        if seg.parent is None:
            origin, angle = np.zeros(2), 0.0
        else:
            j = by_child[seg.name]
            p_origin, p_angle, _ = out[seg.parent]
            origin = p_origin + _rot(_model_xy(j.position_m), p_angle)
            angle = p_angle + j.flexion_sign * flexion_rad[j.kind]
        out[seg.name] = (origin, angle, origin + _rot(_model_xy(seg.com_m), angle))
    return out


def standing_check(morphology: Morphology, flexion_rad: dict | None = None) -> list[dict]:
    """Per joint (right leg; both legs share the load equally): the flexion torque (N m, + flexes) that
    holds the standing posture still against gravity, the group that must give it, what that group can
    give at that angle (T0 x pulling moment arm), and the whole-body CM against the right foot's contacts.

    Rule: with the feet on the ground each joint carries the segments on its parent side (half the
    HAT, the same side's segments above); the needed flexion torque is −flexion_sign × Σ m g (x_CM − x_joint)."""
    flexion = dict(morphology.standing_flexion_rad if flexion_rad is None else flexion_rad)
    pts = posture_points(morphology, flexion)
    g = GRAVITY_M_PER_S2
    rows = []
    for j in (morphology.joint(f"right_{k}") for k in ("hip", "knee", "ankle")):
        pivot = pts[j.child][0]
        above = [s for s in morphology.segments if not _descends_from(s.name, j.child, {x.name: x for x in
                                                                                         morphology.segments})
                 and s.side in ("none", "right")]
        needed = -j.flexion_sign * sum((0.5 if s.side == "none" else 1.0) * s.mass_kg * g * (pts[s.name][2][0] - pivot[0])
                                       for s in above)
        action = "flexor" if needed > 0 else "extensor"
        muscle = next(m for m in morphology.muscles if m.joint == j.name and m.action == action)
        arm = flexion_moment_arms_m(morphology, muscle, [flexion[j.kind]])[0]
        available = max(arm if action == "flexor" else -arm, 0.0) * morphology.max_tension_N(muscle)
        rows.append({"joint": j.kind, "needed_N_m": needed, "group": muscle.name.replace("right_", ""),
                     "available_N_m": available, "fraction_of_available": abs(needed) / available if available else math.inf})
    total = sum(s.mass_kg for s in morphology.segments)
    com_x = sum(s.mass_kg * pts[s.name][2][0] for s in morphology.segments) / total
    feet = [pts[c.segment][0] + _rot(_model_xy(c.position_m), pts[c.segment][1]) for c in morphology.contacts
            if c.side == "right"]
    heel, toe = min(p[0] for p in feet), max(p[0] for p in feet)
    rows.append({"joint": "centre of mass", "needed_N_m": None, "group": f"{com_x - heel:+.3f} m ahead of the heel, "
                 f"{toe - com_x:+.3f} m behind the toe", "available_N_m": None,
                 "fraction_of_available": None, "inside_feet": heel <= com_x <= toe})
    return rows


# ---------------------------------------------------------------------------------------
# muscle-tendon units (Geyer & Herr 2010) in the standing pose


def mtu_standing_table(morphology: Morphology, side: str = "right") -> pd.DataFrame:
    """One row per span of one leg's muscle-tendon units in the standing pose (every flexion 0): the unit's
    length (m), its fibre length with the tendon at slack, (l_MTU − l_slack) / cos(pennation), in optimal
    fibre lengths, the span's dl/dθ (m/rad; a flexor's is negative) and the flexion torque at F_max,
    −F_max dl/dθ (N m). Empty for a morphology without muscle_tendon_units (the loader rejects units whose
    standing fibre is outside 0.4-1.6 l_opt or whose span pulls against its action)."""
    rows = []
    for unit in (u for u in morphology.muscle_tendon_units if u.side == side):
        straight = {s.joint: 0.0 for s in unit.spans}
        length = mtu_length_m(unit, straight)
        fibre = (length - unit.tendon_slack_length_m) / unit.cos_pennation / unit.optimal_fibre_length_m
        for span in unit.spans:
            rate = mtu_moment_arms_m(unit, straight)[span.joint]
            rows.append({"muscle": unit.name, "joint": span.joint, "action": span.action, "mtu_length_m": length,
                         "fibre_per_optimal_slack_tendon": fibre, "dl_dtheta_m": rate,
                         "flexion_torque_at_fmax_N_m": -unit.max_isometric_force_N * rate})
    return pd.DataFrame(rows, columns=["muscle", "joint", "action", "mtu_length_m", "fibre_per_optimal_slack_tendon",
                                       "dl_dtheta_m", "flexion_torque_at_fmax_N_m"])


# ---------------------------------------------------------------------------------------
# the table


def leg_length_m(morphology: Morphology) -> float:
    """Thigh + shank (hip to ankle), one side, m."""
    return morphology.segment("right_thigh").length_m + morphology.segment("right_shank").length_m


def body_values(morphology: Morphology, convention: str = "whole") -> dict:
    """{quantity: (value, unit)} of one body (right leg)."""
    m, leg = morphology.total_mass_kg, leg_length_m(morphology)
    weight_leg = m * GRAVITY_M_PER_S2 * leg
    out = {"body mass": (m, "kg"), "leg length (thigh + shank)": (leg, "m")}
    for seg in ("hat", "right_thigh", "right_shank", "right_foot"):
        out[f"mass fraction {seg.replace('right_', '')}"] = (morphology.segment(seg).mass_kg / m, "-")
    for seg in ("right_thigh", "right_shank", "right_foot"):
        out[f"length {seg.replace('right_', '')} / leg"] = (morphology.segment(seg).length_m / leg, "-")
    for muscle in morphology.muscles:
        if muscle.side != "right":
            continue
        group = muscle.name.replace("right_", "")
        torque, at_deg, standing = max_torque(morphology, muscle, convention)
        out[f"max torque {group} / (m g L)"] = (torque / weight_leg, "-")
        out[f"max torque {group} at flexion"] = (at_deg, "deg")
        out[f"moment arm {group} standing"] = (standing, "m")
        out[f"vmax {group}"] = (morphology.vmax_m_per_s(muscle, convention), "m/s")
        for (g, angle_deg), _ in PUBLISHED_TORQUE_N_M_PER_KG.items():
            if g == group:
                arm = flexion_moment_arms_m(morphology, muscle, [math.radians(angle_deg)])[0]
                pull = max(arm if muscle.action == "flexor" else -arm, 0.0)
                out[f"torque {group} at {angle_deg:g} deg / m"] = (pull * morphology.max_tension_N(muscle, convention)
                                                                   / m, "N m/kg")
    contacts = {c.kind: c for c in morphology.contacts if c.side == "right"}
    if "heel" in contacts:
        out["heel behind ankle / leg"] = (-contacts["heel"].position_m[1] / leg, "-")
        out["ankle height / leg"] = (contacts["heel"].position_m[0] / leg, "-")
    if "toe" in contacts:
        out["toe ahead of ankle / leg"] = (contacts["toe"].position_m[1] / leg, "-")
    flexion = morphology.standing_flexion_rad
    out["standing posture hip/knee/ankle flexion"] = (
        "/".join(f"{math.degrees(flexion[k]):.1f}" for k in ("hip", "knee", "ankle")), "deg")
    for row in standing_check(morphology):
        if row["needed_N_m"] is None:
            out["standing: centre of mass inside the feet"] = ("yes" if row["inside_feet"] else "NO", "-")
            out["standing: centre of mass position"] = (row["group"], "m")
        else:
            out[f"standing: {row['joint']} torque needed / available"] = (row["fraction_of_available"],
                                                                           f"- ({row['group']})")
    return out


def _flag(quantity: str, value: float, human: float | None, published) -> str:
    if published is not None and not published[0] <= value <= published[1]:
        return f"outside published {published[0]:g}-{published[1]:g}"
    if quantity.startswith("standing: ") and isinstance(value, float) and value > 1:
        return "cannot hold the standing posture"
    if quantity == "standing: centre of mass inside the feet" and value != "yes":
        return "falls: centre of mass outside the feet"
    if not isinstance(value, (int, float)):
        return ""
    compared = quantity.startswith(("max torque", "vmax")) and not quantity.endswith("at flexion")
    if compared and human and human > 0 and not WEAK_RATIO <= value / human <= 1 / WEAK_RATIO:
        return f"{value / human:.2f} x human"
    return ""


def body_check(morphology: Morphology, human: Morphology | None = None, convention: str = "whole") -> pd.DataFrame:
    """Rows: quantity, unit, value, human, ratio_to_human, published, flag (see the module doc)."""
    if human is None:
        human = load_morphology(HUMAN_DIR)
    mine, ref = body_values(morphology, convention), body_values(human, convention)
    published_mass = PUBLISHED_MASS_KG.get(morphology.species)
    homo = morphology.species.startswith("Homo")
    torques = {f"torque {g} at {a:g} deg / m": r for (g, a), r in PUBLISHED_TORQUE_N_M_PER_KG.items()}
    rows = []
    for quantity, (value, unit) in mine.items():
        h = ref.get(quantity, (None, unit))[0]
        pub = published_mass if quantity == "body mass" else (torques.get(quantity) if homo else None)
        numeric = isinstance(value, (int, float)) and isinstance(h, (int, float))
        rows.append({"quantity": quantity, "unit": unit, "value": value, "human": h,
                     "ratio_to_human": value / h if numeric and h != 0 else None,
                     "published": None if pub is None else f"{pub[0]:g}-{pub[1]:g} ({pub[2]})",
                     "flag": _flag(quantity, value, h, pub)})
    return pd.DataFrame(rows)


def anti_gravity_torques(morphology: Morphology, convention: str = "whole") -> dict:
    """{joint kind: maximal torque per (m g L)} of the hip extensor, knee extensor and plantarflexor."""
    values = body_values(morphology, convention)
    return {j: values[f"max torque {j}_{a} / (m g L)"][0] for j, a in ANTI_GRAVITY.items()}


def comparison_table(folders, convention: str = "whole") -> pd.DataFrame:
    """Quantities (rows) by species (columns), values only."""
    human = load_morphology(HUMAN_DIR)
    columns = {}
    for folder in folders:
        m = load_morphology(folder)
        columns[m.name] = body_check(m, human, convention).set_index("quantity")["value"]
    return pd.DataFrame(columns)


def body_check_html(folder, escape=lambda s: str(s)) -> str:
    """One species' body check as an HTML section (empty if the folder is missing)."""
    if folder is None or not Path(folder).is_dir():
        return ""
    try:
        table = body_check(load_morphology(folder))
    except MorphologyError as exc:  # a report still renders for a folder that is not a complete morphology
        return (f"<h2>Body check</h2><p class=\"warn\">Not available: {escape(str(folder))} does not load "
                f"({escape(exc.problems[0])}{' ...' if len(exc.problems) > 1 else ''}).</p>")
    head = "".join(f"<th>{escape(c)}</th>" for c in ("quantity", "unit", "value", "human", "÷ human", "published", "flag"))
    body = "".join("<tr>" + "".join(f"<td>{escape(_cell(r[c]))}</td>" for c in ("quantity", "unit", "value", "human",
                                                                              "ratio_to_human", "published", "flag"))
                   + "</tr>" for _, r in table.iterrows())
    return (f"<h2>Body check</h2><p class=\"note\">{escape(BODY_CHECK_NOTE)}</p>"
            f"<table><tr>{head}</tr>{body}</table>")


def comparison_html(folders, escape=lambda s: str(s)) -> str:
    """The body check across species as an HTML section."""
    folders = [f for f in folders if f is not None and _loads(f)]
    if not folders:
        return ""
    table = comparison_table(folders)
    head = "<th>quantity</th>" + "".join(f"<th>{escape(c)}</th>" for c in table.columns)
    body = "".join(f"<tr><td>{escape(q)}</td>" + "".join(f"<td>{escape(_cell(v))}</td>" for v in row) + "</tr>"
                   for q, row in table.iterrows())
    return (f"<h2>Body check across species</h2><p class=\"note\">{escape(BODY_CHECK_NOTE)}</p>"
            f"<table><tr>{head}</tr>{body}</table>")


BODY_CHECK_NOTE = ("One leg. Maximal torque = max over the joint's range (1 deg steps, other joints straight) of the "
                   "group's moment arm x T0, per body weight x leg length (thigh + shank); vmax in m/s; muscle "
                   "convention 'whole' (whole-muscle lengths, the metadata's specific tension and vmax). Flags: "
                   "outside a published range, or strength/speed below half or above twice the human's.")


def _loads(folder) -> bool:
    try:
        load_morphology(folder)
    except MorphologyError:
        return False
    return True


def _cell(value) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)
