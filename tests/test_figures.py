"""Figures and animation from synthetic trajectories: files written, readable, cited."""
import os
import stat
import sys

import numpy as np
import pandas as pd
import pytest
from PIL import Image

from pipeline import figures
from pipeline.gait import gait_metrics
from trajectory_factory import synthetic_trajectory

MASS, LEG = 68.04, 0.876


@pytest.fixture(scope="module")
def walk():
    traj = synthetic_trajectory(duration_s=5.0)
    return traj, gait_metrics(traj, MASS, LEG)


def histories():
    rng = np.random.default_rng(0)
    return {f"trial {i}": pd.DataFrame({"generation": np.arange(50),
                                        "best": np.maximum.accumulate(rng.uniform(0, 5, 50))}) for i in range(3)}


def assert_png_and_svg(paths, stem):
    assert [p.name for p in paths] == [f"{stem.name}.png", f"{stem.name}.svg"]
    with Image.open(paths[0]) as im:
        assert im.format == "PNG" and min(im.size) > 300
    assert paths[1].read_text().lstrip().startswith("<?xml")


@pytest.mark.parametrize("name", ["fitness", "sticks", "displacement", "energy_time", "energy_distance",
                                  "cost_speed", "joint_angles", "gait_diagram"])
def test_every_figure_is_written_as_png_and_svg(walk, tmp_path, name):
    traj, m = walk
    stem = tmp_path / name
    draw = {"fitness": lambda: figures.plot_fitness_curves(histories(), stem),
            "sticks": lambda: figures.plot_stick_figures(traj, stem, every_s=0.2),
            "displacement": lambda: figures.plot_displacement(traj, stem, m),
            "energy_time": lambda: figures.plot_energy_vs_time(traj, stem, m),
            "energy_distance": lambda: figures.plot_energy_vs_distance(traj, stem, m),
            "cost_speed": lambda: figures.plot_cost_vs_speed([m], stem),
            "joint_angles": lambda: figures.plot_joint_angles(traj, m, stem),
            "gait_diagram": lambda: figures.plot_gait_diagram(traj, m, stem)}[name]
    assert_png_and_svg(draw(), stem)


def test_cost_figure_cites_its_human_sources_and_states_the_cost_basis(walk, tmp_path):
    _, m = walk
    svg = figures.plot_cost_vs_speed([m], tmp_path / "fig14")[1].read_text()
    for text in ("Ralston", "Alexander", "jeb185447", "gross"):
        assert text in svg


def test_figures_without_metrics_still_draw(walk, tmp_path):
    traj, _ = walk
    assert_png_and_svg(figures.plot_displacement(traj, tmp_path / "d"), tmp_path / "d")


@pytest.mark.filterwarnings("error")
def test_a_run_without_a_whole_stride_still_draws_every_figure_cleanly(tmp_path):
    traj = synthetic_trajectory(duration_s=2.0, duty_factor=1.0)
    m = gait_metrics(traj, MASS, LEG)
    assert m.n_strides == 0
    for draw in (figures.plot_joint_angles, figures.plot_gait_diagram):
        assert_png_and_svg(draw(traj, m, tmp_path / draw.__name__), tmp_path / draw.__name__)
    for draw in (figures.plot_displacement, figures.plot_energy_vs_time, figures.plot_energy_vs_distance):
        assert_png_and_svg(draw(traj, tmp_path / draw.__name__, m), tmp_path / draw.__name__)
    assert_png_and_svg(figures.plot_stick_figures(traj, tmp_path / "s"), tmp_path / "s")


def trunk_columns(frame: Image.Image) -> np.ndarray:
    """Columns holding the trunk's near-black pixels (below the time stamp)."""
    a = np.asarray(frame.convert("RGB")).astype(int)[60:]
    return np.flatnonzero(((a.sum(axis=2) < 150)).any(axis=0))


def test_animation_gif_has_one_frame_per_tick_and_the_camera_follows_the_walker(tmp_path, monkeypatch):
    monkeypatch.setattr(figures.shutil, "which", lambda name: None)
    traj = synthetic_trajectory(duration_s=3.0, speed_m_per_s=1.5, stride_frequency_per_s=1.25)
    paths = figures.animate(traj, tmp_path / "walk.gif", fps=10, size_px=(320, 180))
    assert paths == [tmp_path / "walk.gif"]
    with Image.open(paths[0]) as gif:
        assert (gif.n_frames, gif.size, gif.info["duration"], gif.info["loop"]) == (31, (320, 180), 100, 0)
        centres = []
        for k in (0, 30):  # the hip moves 3.6 m; the camera keeps the trunk near the middle
            gif.seek(k)
            centres.append(trunk_columns(gif).mean())
    assert all(abs(c - 160) < 60 for c in centres)


FAKE_FFMPEG = """#!{python}
import sys
data = sys.stdin.buffer.read()
open(sys.argv[-1], "wb").write(data)
"""


def test_animation_pipes_raw_frames_to_ffmpeg_when_it_is_on_the_path(tmp_path, monkeypatch):
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    fake = bin_dir / "ffmpeg"
    fake.write_text(FAKE_FFMPEG.format(python=sys.executable))
    fake.chmod(fake.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    traj = synthetic_trajectory(duration_s=1.0, startup_durations_s=(0.2, 0.2))
    paths = figures.animate(traj, tmp_path / "walk.gif", fps=10, size_px=(321, 181))
    assert [p.suffix for p in paths] == [".gif", ".mp4"]
    assert paths[1].stat().st_size == 11 * 320 * 180 * 3  # 11 frames, even size, rgb24


def test_each_predictions_j_per_m_in_the_legend_is_at_its_own_body_mass(tmp_path):
    """Issue 23 item 5: a 28.9 kg species at 2.75 J/kg/m costs 79 J/m, not 187 (its cost at 68 kg)."""
    from pipeline import human_cost
    small = human_cost.CostPoint("al288-1", 0.48, 2.75, "this model", basis="muscle-only gross", body_mass_kg=28.9)
    unknown = human_cost.CostPoint("no mass given", 1.0, 3.0, "this model")
    svg = figures.plot_cost_vs_speed([small, unknown], tmp_path / "fig")[1].read_text()
    assert "79 J m⁻¹ at 28.9 kg" in svg and "187 J m" not in svg
    assert f"{3.0 * human_cost.REFERENCE_BODY_MASS_KG:.0f} J m⁻¹ at {human_cost.REFERENCE_BODY_MASS_KG:.1f} kg" in svg


def test_the_animation_track_numbers_the_whole_metres_in_view_and_no_others():
    from matplotlib.figure import Figure
    ax = Figure().add_subplot()
    track = figures._Track(ax, -5.0, 40.0, view_width_m=4.4)
    for centre, expected in ((8.3, ["7", "8", "9", "10"]), (0.0, ["-2", "-1", "0", "1", "2"])):
        track.centre_on(centre)
        shown = [label.get_text() for label in track.labels if label.get_visible()]
        assert shown == expected
        assert ax.get_xlim() == pytest.approx((centre - 2.2, centre + 2.2))
        assert all(label.get_position()[0] == int(label.get_text()) for label in track.labels if label.get_visible())
