"""Time to a gait: evaluations, wall and CPU time until a search's best is a gait.

    python bench/time_to_gait.py --species knm-wt-15000 al288-1 --starts transferred scratch \\
        --max-evaluations 600 --out results/bench/time_to_gait
    python bench/time_to_gait.py --species human --config config/search/human_reflex_cost_at_speed.yaml \\
        --genome START.json --max-evaluations 2000 --workers 2 --out results/bench/time_to_gait

Either search runs as `pipeline.optimise.run.evolve`, generation by generation (each call
resumes the run's checkpoint, ``OUT/<name>.ckpt``), and stops at the first generation whose
best is a gait, at ``--max-evaluations`` (checked after each generation, so the last
generation may overrun it) or when CMA-ES stops.

**The recipe searches** (no ``--config``): the ``--encoding`` recipe (default
``servo_heel_toe``), CMA-ES popsize ``--popsize`` (default 12), the ``--fitness`` objective
(default robust). "A gait" = the best so far passes the walking test
(`pipeline.robustness.walking_test`, with the settings its best.json records), run here after
every generation whose best changed. Starts: ``transferred`` = another species' shipped gait
(``--from``, default the human's ``genomes/best.json``: its recipe, sigma0
``--sigma0-transferred``); ``scratch`` = a random recipe (sigma0 ``--sigma0-scratch``). The
energy limit is ``--energy-per-kg`` × body mass (default 44.1 J/kg: the human's 3000 J).

**An evolve config** (``--config FILE.yaml``, e.g. ``config/search/human_reflex_cost_at_speed.yaml``:
the muscle-tendon and reflex human, the least Umberger cost at 1.3 m/s): the search is exactly
``python -m pipeline evolve morphologies/SPECIES --config FILE --genome START --seed S`` (its
encoding, optimiser, population, sigma0, objective and simulation settings; `--popsize`
overrides the population; ``--starts``, ``--encoding``, ``--fitness``, ``--scaling`` and the
energy options do not apply). With the cost-at-speed objective and ``walking_test: true`` (that
config's) "a gait" = a best whose score is above 2: feasible scores are 2 + 1/(1 + C)
(`pipeline.cost_at_speed`), so the run held the target speed within its tolerance, reached the
energy limit and passed the walking test *inside the objective*; no second walking test is
run. With the objective but no walking test inside, a feasible best then gets the walking test
here; with any other objective every new best does, as for the recipe searches.

Wall time covers search and walking tests; CPU time is this process's and its workers' (user +
system). One JSON line per search is appended to ``OUT/time_to_gait.jsonl`` and a Markdown row
printed under a header (date, machine, code revision, command). The numba cache is warmed first
(the rigid model's, and the config's model).
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shlex
import sys
import time
from dataclasses import dataclass, replace
from datetime import datetime, timezone
from pathlib import Path
from typing import Callable

from machine import CpuSteal, describe, revision

ROOT = Path(__file__).resolve().parents[1]
COST_AT_SPEED = "pipeline.cost_at_speed:make_cost_at_speed_fitness"
FEASIBLE_ABOVE = 2.0  # pipeline.cost_at_speed: feasible scores are 2 + 1/(1 + C), infeasible ones in (0, 1]


def cpu_s() -> float:
    """CPU seconds (user + system) of this process and its finished workers."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


@dataclass(frozen=True)
class Search:
    """One search to time: what evolve runs, where, how a best is judged, and what to report."""

    name: str
    run: object                    # pipeline.optimise.run.RunConfig
    spec: object                   # pipeline.optimise.evaluate.EvaluatorSpec (the objective)
    morphology_dir: Path
    judge: Callable                # (RunResult, best.json path) -> walking-test distances (m) or None
    criterion: str                 # what "a gait" means here
    info: dict                     # row fields
    command: str | None = None     # evolve's provenance


def walking_test_judge(morphology_dir: Path, score_first: bool = False) -> Callable:
    """A best is a gait when it passes the walking test (with the settings its best.json records);
    with ``score_first`` only a feasible cost-at-speed score (> 2) gets the test."""
    def judge(result, best: Path):
        from pipeline.controller import load_genome
        from pipeline.robustness import walking_test
        from pipeline.simulate import SimulationSettings, genome_settings

        if score_first and not result.best_fitness_m > FEASIBLE_ABOVE:
            return None
        verdict = walking_test(morphology_dir, load_genome(best), SimulationSettings.from_dict(genome_settings(best)))
        return [c.distance_m for c in verdict.conditions] if verdict.passes else None
    return judge


def objective_judge(result, best: Path):
    """A best is a gait when its cost-at-speed score is feasible (> 2): the objective ran the walking test."""
    return [] if result.best_fitness_m > FEASIBLE_ABOVE else None


def morphology_folder(species: str) -> Path:
    """``morphologies/SPECIES``, or SPECIES itself when it is a path (has a '/': a variant's folder)."""
    return Path(species) if "/" in species else ROOT / "morphologies" / species


def recipe_search(species: str, start: str, args) -> Search:
    """The recipe search of one species from a transferred or a scratch start."""
    from pipeline.morphology import load_morphology
    from pipeline.optimise.evaluate import EvaluatorSpec
    from pipeline.optimise.run import RunConfig
    from pipeline.optimise.settings import CMASettings

    folder = morphology_folder(species)
    energy_J = round(args.energy_per_kg * load_morphology(folder).total_mass_kg, 1)
    factory = {"robust": "pipeline.robustness:make_robust_fitness", "distance": "pipeline.simulate:make_fitness"}
    kwargs = {"search_step_only": True} if args.fitness == "single" else {}
    spec = EvaluatorSpec(factory.get(args.fitness, factory["robust"]),
                         {"morphology_dir": str(folder), "settings": {"energy_limit_J": energy_J}, **kwargs})
    transferred = start == "transferred"
    sigma0 = args.sigma0_transferred if transferred else args.sigma0_scratch
    popsize = args.popsize or 12
    run = RunConfig(optimiser="cmaes", start="shaped" if transferred else "random", seed=args.seed,
                    generations=0, cmaes=CMASettings(sigma0=sigma0, popsize=popsize),
                    genome_path=str(ROOT / args.transfer_from) if transferred else None, encoding=args.encoding,
                    encoding_kwargs={"scaling": args.scaling} if args.scaling != "none" else {})
    info = {"start": start, "encoding": args.encoding, "fitness": args.fitness, "scaling": args.scaling,
            "energy_limit_J": energy_J, "popsize": popsize, "sigma0": sigma0,
            "search": f"{args.encoding}, {args.fitness}, scaling {args.scaling}"}
    return Search(f"{folder.name}_{start}_{args.scaling}_seed{args.seed}", run, spec, folder,
                  walking_test_judge(folder), "passes the walking test (run here)", info)


def config_search(species: str, args) -> Search:
    """The search ``python -m pipeline evolve morphologies/SPECIES --config ... --genome ...`` runs."""
    import numpy as np

    from pipeline.cli import build_parser
    from pipeline.optimise.cli import evolve_plan
    from pipeline.simulate import SimulationSettings, Simulator

    name = f"{morphology_folder(species).name}_{Path(args.config).stem}_seed{args.seed}"
    argv = ["evolve", os.path.relpath(morphology_folder(species)), "--config", args.config, "--seed", str(args.seed),
            "--workers", str(args.workers), "--out", str(Path(args.out) / name),
            "--checkpoint", str(Path(args.out) / f"{name}.ckpt"), "--quiet"]
    argv += ["--genome", args.genome] if args.genome else []
    argv += ["--population", str(args.popsize)] if args.popsize else []
    parsed = build_parser().parse_args(argv)
    parsed.argv = argv
    plan = evolve_plan(parsed)
    folder = Path(plan.spec.kwargs["morphology_dir"])
    kwargs = plan.spec.kwargs
    sim = Simulator(folder, SimulationSettings.from_dict(kwargs.get("settings")))  # its limits, resolved
    sim.run(np.zeros(35))  # warm this model's numba cache
    if plan.spec.factory == COST_AT_SPEED and kwargs.get("walking_test"):
        judge, criterion = objective_judge, "score > 2: feasible, walking test inside the objective"
    elif plan.spec.factory == COST_AT_SPEED:
        judge, criterion = walking_test_judge(folder, score_first=True), "score > 2, then the walking test (run here)"
    else:
        judge, criterion = walking_test_judge(folder), "passes the walking test (run here)"
    run = plan.run
    info = {"start": Path(args.genome).name if args.genome else run.start, "encoding": run.encoding,
            "fitness": plan.spec.factory, "config": args.config, "energy_limit_J": round(sim.settings.energy_limit_J, 1),
            "target_speed_m_per_s": kwargs.get("target_speed_m_per_s"), "genome": args.genome,
            "popsize": run.cmaes.popsize if run.optimiser == "cmaes" else run.ga.population,
            "sigma0": run.cmaes.sigma0 if run.optimiser == "cmaes" else None, "search": Path(args.config).name}
    return Search(name, replace(run, generations=0), plan.spec, folder, judge, criterion, info, plan.command)


def time_to_gait(search: Search, args) -> dict:
    """Run ``search`` generation by generation until its best is a gait (or the budget ends); its row."""
    from pipeline.optimise.run import evolve

    out, ckpt = Path(args.out) / search.name, Path(args.out) / f"{search.name}.ckpt"
    wall0, cpu0 = time.monotonic(), cpu_s()
    tested, distances, result, generation = None, None, None, 0
    with CpuSteal() as steal:
        while True:
            result = evolve(replace(search.run, generations=generation), search.spec, out, workers=args.workers,
                            checkpoint=ckpt, resume=generation > 0, quiet=True, command=search.command)
            best = (result.best_x if result.best_x is not None else result.best_genome).tolist()
            if best != tested:  # a new best (the encoding's vector: a reflex search's genome may not change)
                tested = best
                distances = search.judge(result, out / "best.json")
                if distances is not None:
                    break
            if result.evaluations >= args.max_evaluations or result.stop_reason:  # budget spent, or CMA-ES stopped
                break
            generation += 1
    return {"species": search.morphology_dir.name, "seed": args.seed, **search.info, "criterion": search.criterion,
            "passed": distances is not None, "evaluations": result.evaluations, "generations": generation,
            "best_fitness_m": result.best_fitness_m, "stop_reason": result.stop_reason,
            "walking_test_distances_m": distances or None,
            "wall_s": round(time.monotonic() - wall0, 1), "cpu_s": round(cpu_s() - cpu0, 1),
            "cpu_steal_fraction": steal.fraction, "workers": args.workers, "cpus": os.cpu_count(),
            "date": datetime.now(timezone.utc).isoformat(timespec="minutes"), "best_json": str(out / "best.json")}


def markdown_row(row: dict) -> str:
    steal = "?" if row["cpu_steal_fraction"] is None else f"{100 * row['cpu_steal_fraction']:.0f} %"
    best = f"{row['best_fitness_m']:.4g}" + (" (score)" if row["fitness"] == COST_AT_SPEED else " m")
    return (f"| {row['species']} | {row['start']} | {row['search']} | {'yes' if row['passed'] else 'no'} | "
            f"{row['evaluations']} | {row['generations']} | {row['wall_s']} | {row['cpu_s']} | "
            f"{row['energy_limit_J']} | {best} | {steal} |")


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--species", nargs="+", default=None,
                        help="morphologies/SPECIES, or a folder (a path with '/'); default: human, chimpanzee, "
                             "orangutan, al288-1, knm-wt-15000 (with --config: human)")
    parser.add_argument("--config", help="an evolve config (YAML); the search is evolve's with it")
    parser.add_argument("--genome", help="with --config: the start genome (evolve --genome)")
    parser.add_argument("--starts", nargs="+", choices=("transferred", "scratch"), default=["transferred", "scratch"])
    parser.add_argument("--from", dest="transfer_from", default="morphologies/human/genomes/best.json",
                        help="the shipped gait a transferred start begins from")
    parser.add_argument("--encoding", default="servo_heel_toe")
    parser.add_argument("--fitness", choices=("robust", "single", "distance"), default="robust")
    parser.add_argument("--scaling", choices=("none", "body"), default="none",
                        help="servo recipe gains in SI units, or in body units through the human (evolve --scaling)")
    parser.add_argument("--max-evaluations", type=int, default=600)
    parser.add_argument("--popsize", type=int, help="CMA-ES popsize (default 12; with --config the config's)")
    parser.add_argument("--sigma0-transferred", type=float, default=0.1)
    parser.add_argument("--sigma0-scratch", type=float, default=0.2)
    parser.add_argument("--energy-per-kg", type=float, default=44.1, help="energy limit per kg of body mass (J/kg)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--out", default="results/bench/time_to_gait")
    args = parser.parse_args(argv)
    if args.genome and not args.config:
        parser.error("--genome goes with --config (a recipe search's start is --from)")
    args.species = args.species or (["human"] if args.config else
                                    ["human", "chimpanzee", "orangutan", "al288-1", "knm-wt-15000"])
    args.command = "python bench/time_to_gait.py " + shlex.join(sys.argv[1:] if argv is None else argv)
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    import numpy as np

    from pipeline.simulate import Simulator

    Simulator(ROOT / "morphologies" / "human").run(np.zeros(35))  # warm the numba cache
    print(f"{datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC, `{args.command}`, code at {revision(ROOT)}; "
          f"machine: {describe()}; {args.workers} worker(s)")
    print("| species | start | search | gait | evaluations | generations | wall s | CPU s | energy J | best | steal |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for species in args.species:
        searches = [config_search(species, args)] if args.config else [
            recipe_search(species, start, args) for start in args.starts]
        for search in searches:
            row = time_to_gait(search, args)
            with open(Path(args.out) / "time_to_gait.jsonl", "a", encoding="utf-8") as fh:
                fh.write(json.dumps(row) + "\n")
            print(markdown_row(row), flush=True)
    if args.config:
        print(f"a gait: {searches[-1].criterion}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
