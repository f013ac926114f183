"""One search run: start population, optimiser loop, checkpoints, outputs (SPEC §5).

`evolve` searches an encoding (`pipeline.encoding`: the paper's genome, a servo recipe,
controller gains) with one loop for either optimiser (ask / tell / stop / state_dict /
from_state; each works in the space of `pipeline.optimise.space`). It builds the starting
population (random, screened or shaped), evaluates it (generation 0), then runs GA or CMA-ES
generations to ``config.generations``. After every generation it writes a checkpoint
(atomically, see `checkpoint`) and refreshes the outputs in ``out_dir``:

- ``history.csv``   one row per generation (see `history`)
- ``best.json``     the best genome, its fitness, the settings it needs
  (``settings.simulation``, so ``python -m pipeline simulate MORPH best.json`` replays it), the
  encoding's values (``recipe`` or ``parameters``), the run's settings, seed and provenance
  (command, evaluations, wall and CPU time)
- ``population.json`` the final population (GA) or last samples (CMA-ES) with fitnesses

Encodings other than ``genome`` are evaluated through ``pipeline.encoding:make_fitness``
(which decodes x in the worker) around the objective factory the spec names; their random
start draws each parameter uniformly from the middle 60 % of its range (as the servo-recipe
search did); a shaped start is `Encoding.start` of the genome file.

A restart with the same settings continues from the checkpoint and ends with the same
files, byte for byte except wall times, as an uninterrupted run; with other settings it is
refused. For a screened start, generation 0's ``evaluations`` include the screen's.
"""
from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, astuple, dataclass, field
from pathlib import Path

import numpy as np

from pipeline.controller import load_genome
from pipeline.encoding import ENCODINGS, Encoding, decoded_settings, make_encoding
from pipeline.optimise.checkpoint import (atomic_write_text, canonical_json, hash_file, load_checkpoint,
                                          save_checkpoint)
from pipeline.optimise.cmaes import CMAES
from pipeline.optimise.evaluate import Evaluator, EvaluatorSpec
from pipeline.optimise.ga import GeneticAlgorithm
from pipeline.optimise.history import GenerationRecord, Progress, genome_json, history_csv, record
from pipeline.optimise.operators import best_unique
from pipeline.optimise.screen import PAPER_SCREEN_SIZE, read_screen, run_screen, write_screen
from pipeline.seeds import GA_STREAM, START_STREAM, check_seed, cma_seed, generator
from pipeline.optimise.settings import CMASettings, GASettings, SettingsError
from pipeline.optimise.space import SearchSpace, search_space
from pipeline.optimise.start import mutants, random_population, shaped_population

OPTIMISERS = ("ga", "cmaes")
STARTS = ("random", "screened", "shaped")
CHECKPOINT_ROOT = Path("results/checkpoints")
ENCODED_FACTORY = "pipeline.encoding:make_fitness"
RANDOM_MIDDLE = (0.2, 0.8)  # random start of an encoding: this part of each parameter's range


@dataclass(frozen=True)
class RunConfig:
    """What a search does; with the evaluator, this fixes its result.

    ``genome_path``: the hand-crafted genome (shaped start). ``screen_path``: a screen file
    (screened start); without one a screen of ``screen_n`` genomes of ``seed`` runs first.
    ``encoding``: what is searched (`pipeline.encoding.ENCODINGS`), built with
    ``encoding_kwargs`` (JSON-serialisable, e.g. the gains encoding's genome).
    """

    optimiser: str = "ga"
    start: str = "random"
    seed: int = 0
    generations: int = 1000
    ga: GASettings = field(default_factory=GASettings)
    cmaes: CMASettings = field(default_factory=CMASettings)
    genome_path: str | None = None
    screen_path: str | None = None
    screen_n: int = PAPER_SCREEN_SIZE
    encoding: str = "genome"
    encoding_kwargs: dict = field(default_factory=dict)

    def __post_init__(self):
        p = []
        if self.encoding not in ENCODINGS:
            p.append(f"encoding: expected one of {', '.join(ENCODINGS)}, found {self.encoding!r}")
        elif self.encoding != "genome" and self.start == "screened":
            p.append(f"start: a screened start screens genomes; expected random or shaped for encoding "
                     f"{self.encoding!r}")
        if self.optimiser not in OPTIMISERS:
            p.append(f"optimiser: expected one of {', '.join(OPTIMISERS)}, found {self.optimiser!r}")
        if self.start not in STARTS:
            p.append(f"start: expected one of {', '.join(STARTS)}, found {self.start!r}")
        try:
            check_seed(self.seed)
        except ValueError as exc:
            p.append(str(exc))
        if isinstance(self.generations, bool) or not isinstance(self.generations, int) or self.generations < 0:
            p.append(f"generations: expected an integer >= 0, found {self.generations!r}")
        if self.start == "shaped" and not self.genome_path:
            p.append("genome: a shaped start needs the hand-crafted genome file (--genome FILE)")
        if self.start == "screened" and not self.screen_path and (
                isinstance(self.screen_n, bool) or not isinstance(self.screen_n, int) or self.screen_n < 1):
            p.append(f"screen_n: expected an integer >= 1, found {self.screen_n!r}")
        if p:
            raise SettingsError(p)

    @property
    def population_size(self) -> int:
        return self.ga.population if self.optimiser == "ga" else 1

    def identity(self, spec: EvaluatorSpec, encoding: Encoding | None = None) -> dict:
        """The settings a checkpoint must match (no workers, paths or generation count). An
        encoding other than ``genome`` adds its name, parameters and arguments (the genome
        encoding adds nothing: the paper's search keeps its identity)."""
        out = {"kind": "evolve", "optimiser": self.optimiser, "start": self.start, "seed": self.seed,
               "evaluator": spec.identity()}
        if encoding is not None and encoding.name != "genome":
            out["encoding"] = encoding.identity()
        out[self.optimiser] = asdict(self.ga if self.optimiser == "ga" else self.cmaes)
        if self.start == "shaped":
            out["genome_sha256"] = hash_file(self.genome_path)
        if self.start == "screened":
            out["screen"] = {"sha256": hash_file(self.screen_path)} if self.screen_path else {"n": self.screen_n}
        return json.loads(canonical_json(out))


@dataclass(frozen=True)
class RunResult:
    """The outcome of `evolve` (fitnesses in metres). ``best_genome`` is the decoded genome of
    the best vector ``best_x``; ``best_settings`` the simulation settings it needs."""

    best_genome: np.ndarray
    best_fitness_m: float
    history: tuple[GenerationRecord, ...]
    population: np.ndarray
    fitness_m: np.ndarray
    evaluations: int
    stop_reason: str | None = None
    best_x: np.ndarray | None = None
    best_settings: dict | None = None


def default_checkpoint_path(out_dir: str | Path, root: str | Path = CHECKPOINT_ROOT) -> Path:
    """``results/checkpoints/<out_dir with '/' as '__'>.ckpt``: outside the output folder."""
    parts = [p for p in Path(out_dir).parts if p not in ("/", "..", ".")]
    return Path(root) / ("__".join(parts) + ".ckpt")


def _log(message: str, quiet: bool) -> None:
    if not quiet:
        print(message, file=sys.stderr, flush=True)


def encoded_spec(spec: EvaluatorSpec, encoding: Encoding) -> EvaluatorSpec:
    """The evaluator of an encoding's vectors: ``spec``'s factory becomes the objective of
    ``pipeline.encoding:make_fitness`` (the genome encoding: ``spec`` itself)."""
    if encoding.name == "genome":
        return spec
    kwargs = dict(spec.kwargs)
    outer = {"morphology_dir": kwargs.pop("morphology_dir", None), "settings": kwargs.pop("settings", None),
             "encoding": encoding.name, "encoding_kwargs": encoding.kwargs, "objective": spec.factory,
             "objective_kwargs": kwargs}
    return EvaluatorSpec(ENCODED_FACTORY, outer)


# ---------------------------------------------------------------------------------------
# generation 0

def _start_population(config: RunConfig, spec: EvaluatorSpec, evaluator: Evaluator, checkpoint: Path | None,
                      out_dir: Path, quiet: bool) -> tuple[np.ndarray, np.ndarray, int]:
    """The genome encoding's starting point: (genomes, fitnesses, evaluations spent). For
    CMA-ES: one genome."""
    n = config.population_size
    rng = generator(config.seed, START_STREAM)
    if config.start == "random":
        genomes = random_population(n, rng)
        return genomes, evaluator(genomes), n
    if config.start == "shaped":
        genome = load_genome(config.genome_path)
        genomes = shaped_population(genome, n, rng, config.ga) if config.optimiser == "ga" else genome[None, :]
        return genomes, evaluator(genomes), len(genomes)
    # screened
    if config.screen_path:
        screen = read_screen(config.screen_path)
    else:
        _log(f"screening {config.screen_n} random genomes (seed {config.seed})", quiet)
        screen_ckpt = Path(str(checkpoint) + ".screen") if checkpoint else None
        screen = run_screen(evaluator, config.seed, 0, config.screen_n, keep=max(n, 1),
                            evaluator_identity=spec.identity(), checkpoint=screen_ckpt, progress=not quiet)
        write_screen(out_dir / "screen.json", screen)
    chosen = best_unique(screen.genomes, screen.fitness_m, n)
    if len(chosen) < n:
        raise SettingsError([f"screen: expected at least {n} distinct genomes, found {len(chosen)}"
                             + (f" in {config.screen_path}" if config.screen_path else "")])
    genomes = screen.genomes[chosen]
    if canonical_json(screen.evaluator) == canonical_json(spec.identity()):
        return genomes, screen.fitness_m[chosen].copy(), screen.n_evaluated
    _log(f"{config.screen_path}: screened with other evaluator settings or morphology; re-evaluating "
         f"its best {n}", quiet)
    return genomes, evaluator(genomes), screen.n_evaluated + n


def _start_points(config: RunConfig, encoding: Encoding, space: SearchSpace,
                  evaluator: Evaluator) -> tuple[np.ndarray, np.ndarray, int]:
    """Another encoding's starting point, in the optimiser's space: (points, fitnesses,
    evaluations spent). Random: uniform in the middle of each range; shaped: the genome file's
    vector (GA: and its mutants)."""
    n = config.population_size
    rng = generator(config.seed, START_STREAM)
    p = encoding.parameters
    if config.start == "random":
        points = space.from_parameters(p.low + rng.uniform(*RANDOM_MIDDLE, (n, len(p))) * (p.high - p.low))
    else:
        u0 = space.from_parameters(encoding.start(config.genome_path))
        points = mutants(u0, n, rng, config.ga) if config.optimiser == "ga" else u0[None, :]
    return points, evaluator(space.to_parameters(points)), len(points)


def _new_optimiser(config: RunConfig, points: np.ndarray, fitness: np.ndarray, space: SearchSpace):
    if config.optimiser == "ga":
        return GeneticAlgorithm.start(config.ga, generator(config.seed, GA_STREAM), points, fitness)
    i = int(np.argmax(fitness))
    bounds = None if space.identity else (float(space.low[0]), float(space.high[0]))
    return CMAES.start(config.cmaes, cma_seed(config.seed), points[i], float(fitness[i]), bounds)


def _restore_optimiser(config: RunConfig, state: dict):
    if config.optimiser == "ga":
        return GeneticAlgorithm.from_state(config.ga, state)
    return CMAES.from_state(config.cmaes, state)


# ---------------------------------------------------------------------------------------
# outputs

def _describe_optimiser(config: RunConfig, space: SearchSpace) -> str:
    where = "the genome's genes" if space.identity else \
        f"the {len(space)} parameters scaled to [{space.low[0]:g}, {space.high[0]:g}]"
    if config.optimiser == "ga":
        g = config.ga
        return (f"steady-state GA, population {g.population}, {g.n_offspring} offspring, {g.n_kept} parents kept, "
                f"mutation p {g.mutation_probability} SD {g.mutation_sd}, over {where}")
    c = config.cmaes
    return f"CMA-ES (pycma), popsize {c.popsize or 'default'}, sigma0 {c.sigma0}, over {where}"


def _write_outputs(out_dir: Path, config: RunConfig, identity: dict, optimiser, history, evaluations: int,
                   stop_reason, morphology_dir, run: "_Run") -> None:
    point, fitness = optimiser.best
    x = run.space.to_parameters(point)
    genome, overrides = run.encoding.decode(x)
    found = next((r.generation for r in history if r.best_m == fitness), history[-1].generation)
    info = {"seed": config.seed, "optimiser": config.optimiser, "start": config.start,
            "generation": optimiser.generation, "generation_found": found, "evaluations": evaluations,
            "morphology_dir": None if morphology_dir is None else str(morphology_dir),
            "stop_reason": stop_reason,
            "settings": {**identity, "simulation": decoded_settings(run.base_settings, overrides)}}
    if run.encoding.name != "genome":
        info = {"encoding": run.encoding.name, run.encoding.values_key: run.encoding.values(x), **info}
    info["provenance"] = {"command": run.command, "encoding": run.encoding.name, "seed": config.seed,
                          "optimiser": _describe_optimiser(config, run.space), "start": config.start,
                          "start_genome": config.genome_path if config.start == "shaped" else None,
                          "fitness": run.objective, "evaluations": evaluations,
                          "wall_time_s": round(history[-1].wall_s, 1), "cpu_time_s": round(run.saved_cpu_s, 1)}
    out_dir.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out_dir / "history.csv", history_csv(history))
    atomic_write_text(out_dir / "best.json", genome_json(genome, fitness, **info))
    if config.optimiser == "ga":
        key = "genomes" if run.space.identity else "x"
        population = {key: run.space.to_parameters(optimiser.population).tolist(),
                      "fitness_m": optimiser.fitness_m.tolist()}
    else:
        population = {"mean": run.space.to_parameters(np.asarray(optimiser.es.mean)).tolist(),
                      "sigma": float(optimiser.es.sigma), "fitness_m": optimiser.last_fitness_m.tolist()}
    if not run.space.identity:
        population["parameters"] = list(run.encoding.parameters.names)
    population.update(generation=optimiser.generation, seed=config.seed)
    atomic_write_text(out_dir / "population.json", json.dumps(population, indent=1) + "\n")


class _Run:
    """What one `evolve` call carries besides the optimiser: encoding, space, the base
    simulation settings, the command, and CPU time (saved before this session + this one's)."""

    def __init__(self, config: RunConfig, spec: EvaluatorSpec, command: str | None):
        morphology_dir = spec.kwargs.get("morphology_dir")
        self.encoding = make_encoding(config.encoding, morphology_dir, **config.encoding_kwargs)
        self.space = search_space(self.encoding, config.optimiser)
        self.base_settings = spec.kwargs.get("settings")
        extra = {k: v for k, v in spec.kwargs.items() if k not in ("morphology_dir", "settings")}
        self.objective = spec.factory + (f" {json.dumps(extra, sort_keys=True)}" if extra else "")
        self.command = command
        self.cpu_before_s = 0.0
        self.saved_cpu_s = 0.0   # the CPU time the checkpoint holds; best.json records the same
        self.evaluator: Evaluator | None = None
        self._session_cpu0 = time.process_time()

    def cpu_s(self) -> float:
        now = self.evaluator.cpu_s() if self.evaluator is not None else time.process_time()
        return self.cpu_before_s + now - self._session_cpu0


# ---------------------------------------------------------------------------------------

def _generations(config: RunConfig, optimiser, evaluator: Evaluator, space: SearchSpace, history: list,
                 evaluations: int, began: float, save, outputs, quiet: bool) -> tuple[int, str | None]:
    """The loop every optimiser shares: ask, evaluate, tell, record, checkpoint, write the
    outputs; until ``config.generations`` or the optimiser's stop. Returns (evaluations, stop reason)."""
    stop_reason = None
    bar = Progress(config.generations, initial=optimiser.generation, unit="gen",
                   desc=f"{config.optimiser} {config.start} seed {config.seed}", enabled=not quiet)
    try:
        while optimiser.generation < config.generations:
            points = optimiser.ask()
            fitness = evaluator(space.to_parameters(points)) if len(points) else np.empty(0)
            optimiser.tell(points, fitness)
            evaluations += len(points)
            history.append(record(optimiser.generation, evaluations, optimiser.best[1],
                                  optimiser.current_fitness_m, time.monotonic() - began))
            met = optimiser.stop()
            if met:
                stop_reason = f"{optimiser.stop_label}: " + ", ".join(f"{k}={v}" for k, v in met.items())
            save(optimiser, history, evaluations, stop_reason)
            outputs(optimiser, history, evaluations, stop_reason)
            bar.update(1, best_m=optimiser.best[1], evals=evaluations)
            if stop_reason:
                _log(f"stopped at generation {optimiser.generation}: {stop_reason}", quiet)
                break
    finally:
        bar.close()
    return evaluations, stop_reason


def evolve(config: RunConfig, spec: EvaluatorSpec, out_dir: str | Path, workers: int = 1,
           checkpoint: str | Path | None = None, resume: bool = True, quiet: bool = False,
           command: str | None = None) -> RunResult:
    """Run (or continue) a search; write its outputs to ``out_dir``; return the result.

    ``spec`` is the objective (a factory of genome -> fitness); for an encoding other than
    ``genome`` it is wrapped by `encoded_spec`. ``checkpoint`` None means
    `default_checkpoint_path(out_dir)`; ``resume`` False starts afresh and overwrites the
    checkpoint. ``workers`` never changes the result. ``command`` is recorded as provenance.
    """
    out_dir = Path(out_dir)
    checkpoint = Path(checkpoint) if checkpoint is not None else default_checkpoint_path(out_dir)
    run = _Run(config, spec, command)
    spec = encoded_spec(spec, run.encoding)
    identity = config.identity(spec, run.encoding)
    morphology_dir = spec.kwargs.get("morphology_dir")
    state = load_checkpoint(checkpoint, identity) if resume else None
    if not resume:
        Path(str(checkpoint) + ".screen").unlink(missing_ok=True)  # an inline screen's own checkpoint
    evaluator = None

    def save(optimiser, history, evaluations, stop_reason):
        run.saved_cpu_s = run.cpu_s()
        save_checkpoint(checkpoint, identity, {"optimiser": optimiser.state_dict(),
                                               "history": [astuple(r) for r in history],
                                               "evaluations": evaluations, "wall_s": history[-1].wall_s,
                                               "cpu_s": run.saved_cpu_s, "stop_reason": stop_reason})

    def outputs(optimiser, history, evaluations, stop_reason):
        _write_outputs(out_dir, config, identity, optimiser, history, evaluations, stop_reason, morphology_dir, run)

    try:
        if state is None:
            began = time.monotonic()
            evaluator = run.evaluator = Evaluator(spec, workers)
            if run.space.identity:
                points, fitness, evaluations = _start_population(config, spec, evaluator, checkpoint, out_dir, quiet)
            else:
                points, fitness, evaluations = _start_points(config, run.encoding, run.space, evaluator)
            optimiser = _new_optimiser(config, points, fitness, run.space)
            history = [record(0, evaluations, optimiser.best[1], fitness, time.monotonic() - began)]
            stop_reason = None
            save(optimiser, history, evaluations, stop_reason)
            Path(str(checkpoint) + ".screen").unlink(missing_ok=True)
        else:
            optimiser = _restore_optimiser(config, state["optimiser"])
            history = [GenerationRecord(*row) for row in state["history"]]
            evaluations, stop_reason = state["evaluations"], state["stop_reason"]
            run.cpu_before_s = run.saved_cpu_s = state.get("cpu_s", 0.0)
            began = time.monotonic() - state["wall_s"]
            _log(f"resuming from {checkpoint} at generation {optimiser.generation}", quiet)
        outputs(optimiser, history, evaluations, stop_reason)
        remaining = config.generations - optimiser.generation
        if remaining > 0 and stop_reason is None:
            if evaluator is None:
                evaluator = run.evaluator = Evaluator(spec, workers)
            evaluations, stop_reason = _generations(config, optimiser, evaluator, run.space, history, evaluations,
                                                    began, save, outputs, quiet)
        elif optimiser.generation > config.generations:
            _log(f"{checkpoint} is already at generation {optimiser.generation} > {config.generations}", quiet)
    except BaseException:
        if evaluator is not None:
            evaluator.terminate()
        raise
    if evaluator is not None:
        evaluator.close()
        run.evaluator = None
    population = optimiser.population if config.optimiser == "ga" else np.asarray(optimiser.es.mean)[None, :]
    fitness_now = optimiser.current_fitness_m
    point, best = optimiser.best
    x = run.space.to_parameters(point)
    genome, overrides = run.encoding.decode(x)
    return RunResult(genome, best, tuple(history), run.space.to_parameters(population).copy(), fitness_now,
                     evaluations, stop_reason, x, decoded_settings(run.base_settings, overrides))
