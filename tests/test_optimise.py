"""Tests for pipeline/optimise: the paper's GA operators at their rates, reproducibility
(same seed, any number of workers), resuming after SIGKILL, checkpoint refusal, CLI.

Fitness comes from synthetic objectives (pipeline/optimise/objectives.py), not the walker.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import astuple, replace
from pathlib import Path

import numpy as np
import pytest
import yaml

from pipeline.controller import GENOME_LENGTH, load_genome
from pipeline.optimise.checkpoint import CheckpointError, read_checkpoint, save_checkpoint, load_checkpoint
from pipeline.optimise.evaluate import EvaluationError, Evaluator, EvaluatorSpec
from pipeline.optimise.ga import GeneticAlgorithm, next_population
from pipeline.optimise.history import read_history
from pipeline.optimise.operators import best_unique, breed, gaussian_mutation, roulette_select, roulette_weights
from pipeline.optimise import run as run_module
from pipeline.optimise.run import RunConfig, evolve
from pipeline.optimise.settings import CMASettings, GASettings, SettingsError
from pipeline.optimise.start import shaped_population

REPO = Path(__file__).resolve().parents[1]
HUMAN = REPO / "morphologies" / "human"
SPHERE = "pipeline.optimise.objectives:make_sphere"
SLOW = "pipeline.optimise.objectives:make_slow"


def sphere_spec(morphology=HUMAN, **kwargs) -> EvaluatorSpec:
    return EvaluatorSpec(SPHERE, {"morphology_dir": str(morphology), "settings": {"energy_limit_J": 5000.0}, **kwargs})


def within(count: int, n: int, p: float, sigmas: float = 5.0) -> bool:
    """Is ``count`` of ``n`` Bernoulli(p) draws within ``sigmas`` standard deviations of n p?"""
    return abs(count - n * p) <= sigmas * np.sqrt(n * p * (1 - p)) + 1


def outputs(folder: Path) -> tuple:
    """(best genome, best fitness, history without wall times) of a run folder."""
    best = json.loads((folder / "best.json").read_text())
    rows = [(r.generation, r.evaluations, r.best_m, r.mean_m, r.median_m) for r in read_history(folder / "history.csv")]
    return best["genome"], best["fitness_m"], rows


# --- operators at their rates -----------------------------------------------------------

def test_roulette_selection_is_proportional_to_fitness():
    fitness = np.array([1.0, 2.0, 3.0, 4.0])
    n = 200_000
    counts = np.bincount(roulette_select(fitness, n, np.random.default_rng(1)), minlength=4)
    for i, p in enumerate(fitness / fitness.sum()):
        assert within(counts[i], n, p), (i, counts[i], n * p)


def test_roulette_never_picks_nonpositive_fitness_and_is_uniform_when_all_are():
    rng = np.random.default_rng(2)
    picks = roulette_select(np.array([-3.0, 0.0, 2.0, np.nan, 6.0]), 50_000, rng)
    assert set(np.unique(picks)) == {2, 4}
    assert within(int((picks == 4).sum()), 50_000, 0.75)
    counts = np.bincount(roulette_select(np.array([-1.0, 0.0, -5.0]), 60_000, rng), minlength=3)
    assert all(within(c, 60_000, 1 / 3) for c in counts)
    assert np.allclose(roulette_weights([0.0, 0.0, 1.0], floor_m=1.0), [1 / 3, 1 / 3, 1 / 3])


@pytest.mark.parametrize("p_crossover", [0.01, 0.3])
def test_single_point_crossover_happens_at_its_rate_and_cuts_between_genes(p_crossover):
    population = np.stack([np.full(GENOME_LENGTH, -0.5), np.full(GENOME_LENGTH, 0.5)])
    n = 100_000
    brood = breed(population, np.array([1.0, 1.0]), n, np.random.default_rng(3), crossover_probability=p_crossover,
                  mutation_probability=0.0, mutation_sd=0.1)
    crossed = brood.parent2 >= 0
    assert within(int(crossed.sum()), n, p_crossover)
    points = brood.crossover_point[crossed]
    assert points.min() >= 1 and points.max() <= GENOME_LENGTH - 1
    assert (brood.crossover_point[~crossed] == 0).all()
    for i in np.flatnonzero(crossed)[:200]:
        k = brood.crossover_point[i]
        assert (brood.genomes[i, :k] == population[brood.parent1[i], :k]).all()
        assert (brood.genomes[i, k:] == population[brood.parent2[i], k:]).all()
    assert (brood.genomes[~crossed] == population[brood.parent1[~crossed]]).all()
    if p_crossover == 0.3:  # cut points uniform over 1..34
        counts = np.bincount(points, minlength=GENOME_LENGTH)[1:]
        assert all(within(c, len(points), 1 / (GENOME_LENGTH - 1)) for c in counts)


def test_gaussian_mutation_changes_each_allele_at_its_rate_with_its_sd():
    genomes = np.zeros((4000, GENOME_LENGTH))
    mutated, mask = gaussian_mutation(genomes, np.random.default_rng(4), probability=0.05, sd=0.1)
    n = genomes.size
    assert within(int(mask.sum()), n, 0.05)
    assert (mutated[~mask] == 0).all()
    changes = mutated[mask]
    assert abs(changes.std() - 0.1) < 0.1 * 0.03  # ~7000 draws: SD within 3 %
    assert abs(changes.mean()) < 4 * 0.1 / np.sqrt(changes.size)
    per_allele = mask.mean(axis=0)  # every position mutates at the same rate
    assert all(within(int(c), genomes.shape[0], 0.05) for c in mask.sum(axis=0))
    assert per_allele.min() > 0


def test_mutation_keeps_genes_in_range():
    genomes = np.tile(np.where(np.arange(GENOME_LENGTH) % 2, 1.0, -1.0), (500, 1))
    mutated, mask = gaussian_mutation(genomes, np.random.default_rng(5), probability=0.5, sd=1.0)
    assert mutated.min() >= -1.0 and mutated.max() <= 1.0
    assert (mutated != genomes).any()


def test_best_unique_half_counts_identical_genomes_once():
    rng = np.random.default_rng(6)
    genomes = rng.uniform(-1, 1, (6, GENOME_LENGTH))
    genomes[1] = genomes[0]  # the two best are one genome
    genomes[3] = genomes[2]
    fitness = np.array([9.0, 9.0, 8.0, 8.0, 7.0, 1.0])
    assert best_unique(genomes, fitness, 3).tolist() == [0, 2, 4]
    offspring = np.stack([genomes[0], rng.uniform(-1, 1, GENOME_LENGTH), genomes[5]])
    pop, fit = next_population(genomes, fitness, offspring, np.array([9.0, 3.0, 1.0]), size=6, kept=3)
    assert len({g.tobytes() for g in pop}) == 5  # only 5 unique genomes exist among 9
    # kept parents 9, 8, 7; new offspring 3 and (a copy of parent 5) 1; the best duplicate fills
    assert fit.tolist() == [9.0, 9.0, 8.0, 7.0, 3.0, 1.0]


def test_ga_settings_default_to_the_papers_values():
    s = GASettings()
    assert (s.population, s.n_kept, s.n_offspring) == (100, 50, 100)
    assert (s.crossover_probability, s.mutation_probability, s.mutation_sd) == (0.01, 0.05, 0.1)
    assert (s.gene_min, s.gene_max) == (-1.0, 1.0)


def test_settings_errors_name_every_bad_value():
    with pytest.raises(SettingsError) as err:
        GASettings(population=1, crossover_probability=1.5, mutation_sd=-0.1)
    text = str(err.value)
    assert "population" in text and "1.5" in text and "-0.1" in text and len(err.value.problems) == 3
    with pytest.raises(SettingsError, match="seed"):
        CMASettings(options={"seed": 3})
    with pytest.raises(SettingsError, match="start"):
        RunConfig(start="lucky")


def test_ga_generation_breeds_offspring_keeps_half_and_improves_a_sphere():
    spec = sphere_spec()
    settings = GASettings(population=20)
    rng = np.random.default_rng(7)
    with Evaluator(spec) as evaluate:
        genomes = rng.uniform(-1, 1, (20, GENOME_LENGTH))
        ga = GeneticAlgorithm.start(settings, np.random.default_rng(8), genomes, evaluate(genomes))
        first = ga.best[1]
        for _ in range(30):
            asked = ga.ask()
            assert 0 < len(asked) <= settings.n_offspring
            ga.tell(asked, evaluate(asked))
    assert ga.generation == 30 and len(ga.population) == 20
    assert ga.best[1] > first
    assert (np.abs(ga.population) <= 1).all()


def test_shaped_population_starts_at_the_handcrafted_genome_and_spreads_incrementally():
    genome = np.linspace(-0.5, 0.5, GENOME_LENGTH)
    pop = shaped_population(genome, 50, np.random.default_rng(9))
    assert (pop[0] == genome).all()
    distance = np.abs(pop - genome).sum(axis=1)
    assert distance[25:].mean() > 2 * distance[1:25].mean()
    independent = shaped_population(genome, 50, np.random.default_rng(9), GASettings(shaped_mutation="independent"))
    assert np.abs(independent - genome).sum(axis=1)[25:].mean() < distance[25:].mean()


# --- reproducibility ---------------------------------------------------------------------

@pytest.mark.parametrize("optimiser", ["ga", "cmaes"])
def test_same_seed_gives_the_same_run_twice_and_with_1_and_2_workers(tmp_path, optimiser):
    config = RunConfig(optimiser=optimiser, seed=11, generations=12, ga=GASettings(population=20),
                       cmaes=CMASettings(sigma0=0.3))
    runs = {}
    for name, workers in (("a", 1), ("b", 1), ("c", 2)):
        evolve(config, sphere_spec(), tmp_path / name, workers=workers, checkpoint=tmp_path / f"{name}.ckpt", quiet=True)
        runs[name] = outputs(tmp_path / name)
    assert runs["a"] == runs["b"] == runs["c"]
    assert len(runs["a"][2]) == 13 and runs["a"][2][-1][2] > runs["a"][2][0][2]
    assert load_genome(tmp_path / "a" / "best.json").tolist() == runs["a"][0]
    other = evolve(replace(config, seed=12), sphere_spec(), tmp_path / "d", checkpoint=tmp_path / "d.ckpt", quiet=True)
    assert other.best_genome.tolist() != runs["a"][0]


@pytest.mark.parametrize("optimiser", ["ga", "cmaes"])
def test_resuming_a_checkpoint_gives_the_uninterrupted_run(tmp_path, optimiser, monkeypatch):
    config = RunConfig(optimiser=optimiser, seed=5, generations=10, ga=GASettings(population=16))
    evolve(config, sphere_spec(), tmp_path / "whole", checkpoint=tmp_path / "whole.ckpt", quiet=True)
    evolve(replace(config, generations=4), sphere_spec(), tmp_path / "parts", checkpoint=tmp_path / "p.ckpt", quiet=True)
    assert read_checkpoint(tmp_path / "p.ckpt")["state"]["optimiser"]["generation"] == 4
    evolve(config, sphere_spec(), tmp_path / "parts", checkpoint=tmp_path / "p.ckpt", quiet=True)
    assert outputs(tmp_path / "whole") == outputs(tmp_path / "parts")
    # a finished run restarted does nothing more, and leaves its files byte for byte (a search
    # started from its best.json keys its checkpoint on that file's hash)
    files = {name: (tmp_path / "parts" / name).read_bytes() for name in ("best.json", "history.csv")}

    class SlowClock:  # a restart whose own start-up (hashing, loading) takes a CPU second per reading
        monotonic = staticmethod(time.monotonic)
        seconds = time.process_time()

        def process_time(self):
            self.seconds += 1.0
            return self.seconds
    monkeypatch.setattr(run_module, "time", SlowClock())
    evolve(config, sphere_spec(), tmp_path / "parts", checkpoint=tmp_path / "p.ckpt", quiet=True)
    assert outputs(tmp_path / "whole") == outputs(tmp_path / "parts")
    assert {name: (tmp_path / "parts" / name).read_bytes() for name in files} == files


def test_sigkill_mid_generation_then_resume_gives_the_uninterrupted_result(tmp_path):
    """A real ``python -m pipeline evolve`` on 2 workers, killed with SIGKILL between two
    checkpoints, then resumed, ends exactly as the same run left alone; its workers exit."""
    kwargs = {"delay_s": 0.03, "pid_dir": str(tmp_path / "pids")}
    config_file = tmp_path / "run.yaml"
    config_file.write_text(yaml.safe_dump({"factory": SLOW, "factory_kwargs": kwargs, "seed": 21, "generations": 7,
                                           "population": 8, "ga": {"mutation_probability": 0.2}}))
    ckpt = tmp_path / "killed.ckpt"
    cmd = [sys.executable, "-m", "pipeline", "evolve", str(HUMAN), "--config", str(config_file),
           "--out", str(tmp_path / "killed"), "--checkpoint", str(ckpt), "--workers", "2", "--quiet"]
    proc = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        generation = -1
        while generation < 2 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.01)
            if ckpt.exists():
                generation = read_checkpoint(ckpt)["state"]["optimiser"]["generation"]
        assert generation >= 2, proc.stderr.read().decode() if proc.poll() is not None else "no checkpoint"
        time.sleep(0.05)  # into the next generation (one takes ~4 evaluation rounds of 0.03 s)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
    saved = read_checkpoint(ckpt)["state"]["optimiser"]["generation"]
    assert 2 <= saved < 7  # killed before the end

    pids = [int(p.name) for p in (tmp_path / "pids").iterdir()]
    assert len(pids) == 2

    def alive(pid):
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        return True

    deadline = time.monotonic() + 5
    while any(alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.05)
    survivors = [p for p in pids if alive(p)]
    for p in survivors:  # do not leave them running if the test fails
        os.kill(p, signal.SIGKILL)
    assert not survivors, "worker processes outlived their killed parent"

    config = RunConfig(seed=21, generations=7, ga=GASettings(population=8, mutation_probability=0.2))
    spec = EvaluatorSpec(SLOW, {"morphology_dir": str(HUMAN.resolve()), "settings": {"energy_limit_J": 5000.0},
                                **kwargs})
    before = read_checkpoint(ckpt)["state"]["history"]
    resumed = evolve(config, spec, tmp_path / "killed", checkpoint=ckpt, quiet=True)
    assert [astuple(r) for r in resumed.history[:len(before)]] == before  # continued, wall times and all
    evolve(config, spec, tmp_path / "whole", checkpoint=tmp_path / "whole.ckpt", quiet=True)
    assert outputs(tmp_path / "killed") == outputs(tmp_path / "whole")


# --- checkpoints -------------------------------------------------------------------------

def test_resume_refuses_a_checkpoint_of_other_settings_or_another_morphology(tmp_path):
    morphology = tmp_path / "human"
    shutil.copytree(HUMAN, morphology)
    config = RunConfig(seed=1, generations=2, ga=GASettings(population=10))
    ckpt = tmp_path / "run.ckpt"
    evolve(config, sphere_spec(morphology), tmp_path / "out", checkpoint=ckpt, quiet=True)
    with pytest.raises(CheckpointError, match=r"ga\.mutation_sd: checkpoint 0\.1, now 0\.2"):
        evolve(replace(config, ga=replace(config.ga, mutation_sd=0.2)), sphere_spec(morphology), tmp_path / "out",
               checkpoint=ckpt, quiet=True)
    with pytest.raises(CheckpointError, match="energy_limit_J"):
        spec = EvaluatorSpec(SPHERE, {"morphology_dir": str(morphology), "settings": {"energy_limit_J": 3000.0}})
        evolve(config, spec, tmp_path / "out", checkpoint=ckpt, quiet=True)
    moved = tmp_path / "moved"
    shutil.copytree(morphology, moved)  # same files elsewhere: same morphology
    evolve(replace(config, generations=3), sphere_spec(moved), tmp_path / "out", checkpoint=ckpt, quiet=True)
    with open(morphology / "segments.csv", "a") as fh:
        fh.write("\n")
    with pytest.raises(CheckpointError, match="morphology_sha256: the files differ"):
        evolve(config, sphere_spec(morphology), tmp_path / "out", checkpoint=ckpt, quiet=True)
    evolve(config, sphere_spec(morphology), tmp_path / "out", checkpoint=ckpt, resume=False, quiet=True)


def test_a_failed_checkpoint_write_leaves_the_previous_checkpoint(tmp_path, monkeypatch):
    path = tmp_path / "c.ckpt"
    save_checkpoint(path, {"a": 1}, {"generation": 1})

    def broken_replace(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OSError):
        save_checkpoint(path, {"a": 1}, {"generation": 2})
    monkeypatch.undo()
    assert load_checkpoint(path, {"a": 1}) == {"generation": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["c.ckpt"]


# --- evaluation --------------------------------------------------------------------------

def test_evaluator_reads_distance_m_and_reports_a_failing_factory():
    genomes = np.zeros((3, GENOME_LENGTH))
    with Evaluator(EvaluatorSpec("pipeline.optimise.objectives:make_result_object")) as evaluate:
        assert np.allclose(evaluate(genomes), 10 / (1 + GENOME_LENGTH * 0.09))
    with pytest.raises(EvaluationError, match="deliberately failing"):
        Evaluator(EvaluatorSpec("pipeline.optimise.objectives:make_failing"))
    with pytest.raises(EvaluationError, match="deliberately failing"):  # from a worker: raised, no hang
        with Evaluator(EvaluatorSpec("pipeline.optimise.objectives:make_failing"), workers=2) as evaluate:
            evaluate(genomes)
    with pytest.raises(EvaluationError, match="module:function"):
        EvaluatorSpec("no_colon")
    with pytest.raises(EvaluationError, match="cannot import"):
        Evaluator(EvaluatorSpec("pipeline.nothing_here:make"))


# --- command line ------------------------------------------------------------------------

def test_cli_evolve_takes_options_from_a_config_file_and_writes_a_loadable_best_genome(tmp_path, capsys):
    from pipeline.cli import main

    genome = tmp_path / "handcrafted.json"
    genome.write_text(json.dumps({"genome": np.linspace(-0.3, 0.3, GENOME_LENGTH).tolist()}))
    config = tmp_path / "shaped.yaml"
    config.write_text(yaml.safe_dump({"start": "shaped", "genome": str(genome), "generations": 3, "seed": 2,
                                      "factory": SPHERE, "ga": {"mutation_sd": 0.2}}))
    out = tmp_path / "out"
    assert main(["evolve", str(HUMAN), "--config", str(config), "--out", str(out), "--generations", "4",
                 "--checkpoint", str(tmp_path / "c.ckpt"), "--quiet"]) == 0
    best = json.loads((out / "best.json").read_text())
    assert best["seed"] == 2 and best["start"] == "shaped" and best["generation"] == 4
    assert best["settings"]["ga"]["population"] == 50 and best["settings"]["ga"]["mutation_sd"] == 0.2
    assert best["settings"]["evaluator"]["kwargs"]["settings"]["energy_limit_J"] == 3000.0
    assert len(load_genome(out / "best.json")) == GENOME_LENGTH
    assert "best" in capsys.readouterr().out
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"generatons": 3, "ga": {"popultion": 4}}))
    assert main(["evolve", str(HUMAN), "--config", str(bad), "--out", str(out), "--factory", SPHERE]) == 1
    assert "generatons" in capsys.readouterr().err


def test_cli_checks_a_brood_size_against_the_population_it_is_given(tmp_path, capsys):
    """``ga.offspring`` is checked against the run's population (top-level ``population`` or
    the shaped start's 50), not against the dataclass default of 100."""
    from pipeline.cli import main

    genome = tmp_path / "handcrafted.json"
    genome.write_text(json.dumps({"genome": np.zeros(GENOME_LENGTH).tolist()}))
    config = tmp_path / "half_brood.yaml"
    config.write_text(yaml.safe_dump({"start": "shaped", "genome": str(genome), "population": 10, "generations": 2,
                                      "factory": SPHERE, "ga": {"offspring": 5}}))
    out = tmp_path / "out"
    assert main(["evolve", str(HUMAN), "--config", str(config), "--out", str(out), "--quiet",
                 "--checkpoint", str(tmp_path / "c.ckpt")]) == 0
    best = json.loads((out / "best.json").read_text())
    assert best["settings"]["ga"]["population"] == 10 and best["settings"]["ga"]["offspring"] == 5
    rows = (out / "history.csv").read_text().splitlines()
    assert int(rows[-1].split(",")[1]) <= 10 + 2 * 5  # at most 5 new evaluations a generation
    config.write_text(yaml.safe_dump({"start": "shaped", "genome": str(genome), "population": 10,
                                      "factory": SPHERE, "ga": {"offspring": 4}}))
    assert main(["evolve", str(HUMAN), "--config", str(config), "--out", str(out), "--quiet",
                 "--checkpoint", str(tmp_path / "d.ckpt")]) == 1
    assert "at least population - parents_kept = 5, found 4" in capsys.readouterr().err


def test_morphology_hash_ignores_shipped_genomes_but_not_the_tables(tmp_path):
    from pipeline.optimise.checkpoint import hash_folder

    folder = tmp_path / "human"
    shutil.copytree(Path(__file__).resolve().parents[1] / "morphologies" / "human", folder)
    before = hash_folder(folder)
    (folder / "genomes" / "new.json").write_text("[0]")
    assert hash_folder(folder) == before
    table = folder / "segments.csv"
    table.write_text(table.read_text().replace("39.00", "39.01"))
    assert hash_folder(folder) != before


def test_simulator_identity_writes_out_default_settings():
    """A checkpoint's identity holds every simulation setting, defaults included: a run saved
    before a default changed is refused on resume instead of continuing with other physics."""
    from pipeline.optimise.evaluate import EvaluatorSpec
    from pipeline.simulate import SimulationSettings

    default = SimulationSettings().newton_relative_tolerance
    human = str(Path(__file__).resolve().parents[1] / "morphologies" / "human")

    def identity(settings):
        return EvaluatorSpec("pipeline.simulate:make_fitness", {"morphology_dir": human, "settings": settings}).identity()

    assert identity({}) == identity({"newton_relative_tolerance": default})
    assert identity({}) != identity({"newton_relative_tolerance": default * 10})
    assert identity({})["kwargs"]["settings"]["model"]["contact_stiffness_N_per_m"] > 0
