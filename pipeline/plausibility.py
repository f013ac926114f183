"""Is this body plausible? Warnings (not errors) for a morphology whose proportions lie far
outside those of hominoids, so that a typing slip (a femur of 2.8 m for a 30 kg body) is said
out loud by ``validate`` and ``derive`` instead of being walked.

Every rule is dimensionless and wide: it flags a value well outside the span of the five shipped
hominoid bodies (human, chimpanzee, orang-utan, A.L. 288-1, KNM-WT 15000; measured on their
tables, 2026-12-20), not a value that is merely unusual. The spans and bounds:

- **leg length per cube root of body mass**, L / M^(1/3) (m kg^-1/3; L = hip to knee + knee to
  ankle + ankle height, as the Froude number uses; it and thigh ÷ shank are
  `pipeline.proportions.body_proportions`', the shape the nearest-species rule compares): shipped 0.133 (orang-utan) to 0.229
  (KNM-WT 15000); bounds 0.09–0.33. Geometric similarity makes it constant across sizes.
- **thigh ÷ shank** (hip to knee over knee to ankle): shipped 0.86–1.02 (the crural index of
  living and fossil hominoids, 100 × tibia ÷ femur, is about 80–115); bounds 0.6–1.7.
- **segment mass ÷ body mass**, one side: thigh shipped 0.075–0.152, bounds 0.03–0.25; shank
  0.037–0.046, bounds 0.01–0.10; foot 0.014–0.024, bounds 0.004–0.06; HAT (head, arms, trunk)
  0.57–0.72, bounds 0.40–0.85.
- **radius of gyration about the centre of mass ÷ segment length**: shipped 0.24–0.52,
  bounds 0.10–0.80 (a uniform rod has 0.29).
- **centre of mass distance from the segment's origin ÷ its length**: shipped 0–0.55, bounds
  0–1 (outside the segment).
"""
from __future__ import annotations

import math

from pipeline.morphology import Morphology
from pipeline.proportions import body_proportions

LEG_LENGTH_PER_CUBE_ROOT_MASS = (0.09, 0.33)     # m kg^-1/3
THIGH_OVER_SHANK = (0.6, 1.7)
MASS_FRACTION = {"hat": (0.40, 0.85), "thigh": (0.03, 0.25), "shank": (0.01, 0.10), "foot": (0.004, 0.06)}
GYRATION_OVER_LENGTH = (0.10, 0.80)
COM_OVER_LENGTH = (0.0, 1.0)


def _outside(value: float, bounds: tuple[float, float]) -> bool:
    return not bounds[0] <= value <= bounds[1]


def _kind(name: str) -> str:
    """``right_thigh`` -> ``thigh``."""
    return name.split("_", 1)[1] if name.startswith(("right_", "left_")) else name


def _leg_warnings(morphology: Morphology, where: str) -> list[str]:
    out = []
    shape = body_proportions(morphology)
    mass = morphology.total_mass_kg
    ratio = shape["leg_length_per_cube_root_mass"]
    leg = ratio * mass ** (1 / 3)
    if _outside(ratio, LEG_LENGTH_PER_CUBE_ROOT_MASS):
        low, high = LEG_LENGTH_PER_CUBE_ROOT_MASS
        out.append(f"{where}: leg length {leg:.3f} m for {mass:.1f} kg is {ratio:.3f} m kg^-1/3 (leg length / "
                   f"body mass^(1/3)); hominoids lie near 0.13-0.23, plausible {low}-{high}: check the joints' "
                   f"positions (joints.csv) and the segment masses (segments.csv)")
    if _outside(shape["thigh_over_shank"], THIGH_OVER_SHANK):
        low, high = THIGH_OVER_SHANK
        thigh = morphology.joint("right_knee").position_m[0]
        shank = morphology.joint("right_ankle").position_m[0]
        out.append(f"{where}: thigh {thigh:.3f} m over shank {shank:.3f} m is {thigh / shank:.2f}; hominoids lie "
                   f"near 0.86-1.02, plausible {low}-{high}: check joints.csv's right_knee and right_ankle rows")
    return out


def _segment_warnings(segment, mass: float, where: str) -> list[str]:
    out = []
    kind = _kind(segment.name)
    row = f"{where}/segments.csv, row {segment.name}"
    fraction = segment.mass_kg / mass
    if kind in MASS_FRACTION and _outside(fraction, MASS_FRACTION[kind]):
        low, high = MASS_FRACTION[kind]
        out.append(f"{row}, column mass_kg: {segment.mass_kg:g} kg is {fraction:.3f} of the body's {mass:.1f} kg; "
                   f"plausible for a {kind}: {low}-{high}")
    if segment.length_m > 0 and segment.mass_kg > 0:
        gyration = math.sqrt(max(segment.inertia_about_com_kg_m2, 0.0) / segment.mass_kg) / segment.length_m
        if _outside(gyration, GYRATION_OVER_LENGTH):
            low, high = GYRATION_OVER_LENGTH
            out.append(f"{row}, column inertia_about_origin_kg_m2: radius of gyration about the centre of mass {gyration:.2f} of the "
                       f"segment's length {segment.length_m:g} m; plausible {low}-{high} (a uniform rod: 0.29)")
        along = abs(segment.com_m[0]) / segment.length_m
        if _outside(along, COM_OVER_LENGTH):
            out.append(f"{row}, column com_x_distal_m: the centre of mass {abs(segment.com_m[0]):g} m from the origin lies "
                       f"beyond the segment's length {segment.length_m:g} m")
    return out


def body_warnings(morphology: Morphology, where: str = "morphology") -> list[str]:
    """Every plausibility warning for ``morphology`` (``where`` names its folder in the messages);
    empty for a body within the module's bounds."""
    out = _leg_warnings(morphology, where)
    for segment in morphology.segments:
        if segment.side != "left":  # the left side mirrors the right
            out.extend(_segment_warnings(segment, morphology.total_mass_kg, where))
    return out
