"""The trajectory table's columns: one schema, written by `pipeline.simulate.Simulator.trajectory_table`
and read by `pipeline.gait`, `pipeline.figures` and the reports.

One row per output sample, SI units (angles in rad): ``time_s``, ``state`` (1..5), ``swapped``
(0/1), ``hat_x_m``, ``hat_y_m``, ``hat_angle_rad``; per joint ``<joint>_flexion_rad``
(anatomical flexion; ankle flexion = plantarflexion); per watched point ``<point>_x_m`` and
``<point>_y_m`` (`STICK_POINTS`: head, hip, knees, ankles, heels, toes); ``com_x_m``,
``com_y_m``; per muscle ``<muscle>_<quantity>`` (`MUSCLE_QUANTITIES`); per contact
``<contact>_normal_force_N`` and ``_friction_force_N``; ``metabolic_power_W``,
``metabolic_energy_J``. `TRAJECTORY_COLUMNS` lists them, in order, for the model's seven
segments, twelve muscles and four contacts.
"""
from __future__ import annotations

SIDES = ("right", "left")
JOINTS = tuple(f"{side}_{kind}" for side in SIDES for kind in ("hip", "knee", "ankle"))
CONTACTS = ("right_heel", "right_toe", "left_heel", "left_toe")
STICK_POINTS = ("head", "hip", "right_knee", "right_ankle", "right_heel", "right_toe",
                "left_knee", "left_ankle", "left_heel", "left_toe")
MUSCLES = tuple(f"{side}_{kind}_{action}" for side in SIDES for kind in ("hip", "knee", "ankle")
                for action in ("extensor", "flexor"))
MUSCLE_QUANTITIES = ("activation", "tension_N", "power_W", "length_m")
CONTACT_QUANTITIES = ("normal_force_N", "friction_force_N")
# muscle-tendon units (ModelSettings.muscle_model "muscle_tendon"): per unit ``<unit>_<quantity>``, plus
# the Umberger energy by part so far (``muscle_energy_{maintenance,shortening,work,other_model}_J``, the last
# the energetics model not driving the run) and each leg's reflex phase (``right_phase``, ``left_phase``)
MTU_QUANTITIES = ("excitation", "activation", "force_N", "fibre_length_m", "fibre_shortening_velocity_m_per_s",
                  "mtu_length_m", "power_W")
HEADER_COLUMNS = ("time_s", "state", "swapped", "hat_x_m", "hat_y_m", "hat_angle_rad")
COM_COLUMNS = ("com_x_m", "com_y_m")
ENERGY_COLUMNS = ("metabolic_power_W", "metabolic_energy_J")


def flexion_column(joint: str) -> str:
    return f"{joint}_flexion_rad"


def point_columns(point: str) -> tuple[str, str]:
    return f"{point}_x_m", f"{point}_y_m"


def muscle_column(muscle: str, quantity: str) -> str:
    return f"{muscle}_{quantity}"


def contact_column(contact: str, quantity: str) -> str:
    return f"{contact}_{quantity}"


def trajectory_columns(joints=JOINTS, points=STICK_POINTS, muscles=MUSCLES, contacts=CONTACTS) -> list[str]:
    """The table's columns, in order, for these joint, point, muscle and contact names."""
    return ([*HEADER_COLUMNS] + [flexion_column(j) for j in joints]
            + [c for p in points for c in point_columns(p)] + [*COM_COLUMNS]
            + [muscle_column(m, q) for m in muscles for q in MUSCLE_QUANTITIES]
            + [contact_column(c, q) for c in contacts for q in CONTACT_QUANTITIES] + [*ENERGY_COLUMNS])


TRAJECTORY_COLUMNS = tuple(trajectory_columns())
