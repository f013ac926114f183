"""Cost–speed curves (pipeline/cost_speed_curves.py): reading, grouping over seeds, the figure."""
import csv

import pytest

from pipeline import cost_speed_curves as csc


def write_rows(path, rows, header=("species", "speed_m_per_s", "cost_J_per_kg_m", "seed", "leg_length_m",
                                   "target_speed_m_per_s")):
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)
    return path


def test_points_are_means_over_seeds_with_standard_deviations(tmp_path):
    path = write_rows(tmp_path / "r.csv", [("human", 1.00, 2.0, 1, 0.875, 1.0), ("human", 1.02, 2.4, 2, 0.875, 1.0),
                                           ("human", 1.30, 2.2, 1, 0.875, 1.3), ("lucy", 0.8, 5.0, 1, 0.525, 0.8)])
    points = csc.curve_points(csc.load_curve_rows(path))
    human1 = next(p for p in points if p.species == "human" and p.target_speed_m_per_s == 1.0)
    assert (human1.n, human1.speed_m_per_s, human1.cost_J_per_kg_m) == (2, pytest.approx(1.01), pytest.approx(2.2))
    # SD with ddof 1 of (2.0, 2.4): sqrt((0.2² + 0.2²) / 1) = 0.283
    assert human1.cost_sd_J_per_kg_m == pytest.approx(0.2 * 2 ** 0.5)
    assert human1.froude_number == pytest.approx(1.01 ** 2 / (9.81 * 0.875))
    lucy = next(p for p in points if p.species == "lucy")
    assert lucy.n == 1 and lucy.cost_sd_J_per_kg_m == 0.0


def test_bad_rows_are_reported_with_file_row_and_column(tmp_path):
    path = write_rows(tmp_path / "bad.csv", [("human", "fast", 2.0, 1, 0.875, 1.0), ("", 1.0, -2, 1, 0.875, 1.0)])
    with pytest.raises(csc.CurveDataError) as err:
        csc.load_curve_rows(path)
    text = str(err.value)
    assert f"{path}:2:speed_m_per_s" in text and f"{path}:3:species" in text and f"{path}:3:cost_J_per_kg_m" in text
    short = write_rows(tmp_path / "short.csv", [("human", 1.0)], header=("species", "speed_m_per_s"))
    with pytest.raises(csc.CurveDataError, match="missing cost_J_per_kg_m"):
        csc.load_curve_rows(short)


def test_the_grids_csv_reads_back_as_the_reports_curves(tmp_path):
    # a speed_grid.csv: a point that failed (usable false) is left out, a re-costed gait is its own curve
    header = ("species", "target_speed_m_per_s", "speed_m_per_s", "cost_J_per_kg_m", "usable", "seed",
              "leg_length_m", "energetics")
    path = write_rows(tmp_path / "grid.csv", [("human", 1.0, 0.98, 4.0, "true", 1, 0.875, "minetti_alexander"),
                                              ("human", 1.0, 0.98, 5.0, "true", 1, 0.875, "umberger2003"),
                                              ("human", 1.4, 1.10, 9.0, "false", 1, 0.875, "minetti_alexander")],
                      header=header)
    points = csc.curve_points(csc.load_curve_rows(path))
    assert sorted((p.energetics, p.target_speed_m_per_s, p.n, p.cost_J_per_kg_m) for p in points) == [
        ("minetti_alexander", 1.0, 1, 4.0), ("umberger2003", 1.0, 1, 5.0)]
    bad = write_rows(tmp_path / "bad.csv", [("human", 1.0, 0.98, 4.0, "maybe", 1, 0.875, "minetti_alexander"),
                                            ("human", 1.2, 1.18, 4.0, "", 1, 0.875, "minetti_alexander")],
                     header=header)
    with pytest.raises(csc.CurveDataError) as err:
        csc.load_curve_rows(bad)
    assert f"{bad}:2:usable: expected true or false" in str(err.value)
    assert f"{bad}:3:usable: expected true or false, found ''" in str(err.value)


def test_figure_and_summary_are_written(tmp_path):
    path = write_rows(tmp_path / "r.csv", [("human", 0.8, 3.0, 1, 0.875, 0.8), ("human", 1.2, 2.8, 1, 0.875, 1.2),
                                           ("lucy", 0.7, 5.5, 1, 0.525, 0.7)])
    points = csc.curve_points(csc.load_curve_rows(path))
    files = csc.plot_cost_speed_curves(points, tmp_path / "fig" / "cost_speed")
    assert [f.suffix for f in files] == [".png", ".svg"] and all(f.stat().st_size > 1000 for f in files)
    svg = files[1].read_text()
    assert "Sellers et al. 2005" in svg and "Froude" in svg
    # both human net relations behind the model: the measured-compiled one (with its fit) and the derived one
    assert "Gomeñuka et al. 2014" in svg and "quadratic fit (all rows), min 1.67 J/kg/m at 1.26 m/s" in svg
    assert "Ralston 1958 − standing (derived)" in svg
    assert "cheapest 2.80 J/kg/m at 1.20 m/s" in svg  # two human points: no parabola
    summary = csc.write_curve_summary(points, tmp_path / "curves.csv")
    with summary.open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 3 and rows[0]["cost_basis"].startswith("muscle-only gross")


def test_minimum_of_a_parabola_is_its_vertex_and_an_end_minimum_is_flagged():
    # cost = 2 + 3 (v - 1.1)^2 sampled at 0.6 ... 1.6: the cheapest sample 1.0, the vertex 1.1 exactly
    v = [0.6, 0.8, 1.0, 1.2, 1.4, 1.6]
    c = [2 + 3 * (x - 1.1) ** 2 for x in v]
    found = csc.minimum_of("human", "minetti_alexander", v[::-1], c[::-1])  # order does not matter
    assert found.lowest_speed_m_per_s in (1.0, 1.2) and found.lowest_cost_J_per_kg_m == pytest.approx(2.03)
    assert found.fit_speed_m_per_s == pytest.approx(1.1) and found.fit_cost_J_per_kg_m == pytest.approx(2.0)
    assert not found.at_end
    rising = csc.minimum_of("human", "minetti_alexander", v, [1.0 + x for x in v])
    assert rising.at_end and rising.fit_speed_m_per_s is None and rising.lowest_speed_m_per_s == 0.6
    assert csc.minimum_of("human", "minetti_alexander", [], []) is None
    alone = csc.minimum_of("orangutan", "minetti_alexander", [0.39], [2.8])
    assert alone.points == 1 and not alone.at_end and "no minimum-cost speed" in alone.describe()


def test_energetics_make_separate_curves_with_their_own_basis():
    rows = [{"species": "human", "speed_m_per_s": v, "cost_J_per_kg_m": c, "seed": "1", "leg_length_m": 0.875,
             "target_speed_m_per_s": v, "energetics": e}
            for v, c, e in ((0.8, 3.0, "minetti_alexander"), (0.8, 4.5, "umberger2003"),
                            (1.2, 4.0, "minetti_alexander"), (1.2, 5.0, None))]
    points = csc.curve_points(rows)
    assert [(p.energetics, p.speed_m_per_s, p.cost_J_per_kg_m, p.n) for p in points] == [
        ("minetti_alexander", 0.8, 3.0, 1), ("minetti_alexander", 1.2, 4.5, 2), ("umberger2003", 0.8, 4.5, 1)]
    assert "Umberger et al. 2003" in points[2].cost_basis and "muscle-only gross" in points[2].cost_basis
    assert csc.minimum_cost(points, "human", "umberger2003").lowest_cost_J_per_kg_m == 4.5
