"""Simulation throughput and step-size accuracy of the human model (prints figures).

    python bench/sim_throughput.py [--random 200] [--step 0.002] [--reference-step 0.001]
        [--formulation both|kinematic_tree|generic_ode2] [--newton modified|per-step|full]
        [--rel-tol 1e-3] [--sweep] [--sweep-random 24]
    python bench/sim_throughput.py --muscle-models rigid_2003 muscle_tendon [--duration 120 | --rounds N]
        [--gait MTU.json] [--rigid-gait RIGID.json]

(a) standing: a low co-activation genome that holds the standing pose (or falls slowly);
(b) the real GA workload: a mix of random genomes (seeded), each run to a fall, the energy
    limit or the time cap, controller and energy accounting included. With both
    formulations the genomes are run alternately (A, B, A, B, ...) so that other load on the
    machine hits both alike;
(c) accuracy: fitness of fixed genomes (the shipped human genomes, if present) at the search
    step against a converged reference: 1 ms step, Newton relative tolerance 1e-7 (a reference
    at the search tolerance is itself off by up to 0.7 % at 1e-3); "walks" marks the genomes
    that reach the energy limit at both (falls are chaotic at any step); a muscle-tendon genome
    runs under generic_ode2 only (the kinematic tree cannot build that model);
(d) with --sweep: Newton settings for the generic_ode2 formulation (modified Newton with the
    Jacobian kept across steps, renewed every step, or full Newton; relative tolerances;
    spectral radius), each with its cost and its fitness error against the 1 ms reference on
    the hand-crafted genome and --sweep-random random genomes.

Figures: simulated seconds per wall second on one core (× real time; also per CPU second
of this process, steadier on a shared machine), evaluations/s, and the solver's work per
nominal step: Newton iterations, Jacobians, and the Python user-function calls they cost
(kinematic tree: one per residual and 20 per numerical Jacobian; generic ODE2: two per
residual, the second answered from the first, and one per analytic Jacobian).

(e) with --muscle-models (issue 22: the new model's cost per simulated second beside the rigid
2003 model's, in one sitting; (a)–(d) are then skipped): one shipped gait per muscle model,
each replayed with the settings its file records, layered as ``python -m pipeline simulate``
does (`pipeline.commands.simulate.settings_from_args`; the file's ``model.muscle_model`` must be
the one it stands for):

- ``rigid_2003``: twelve Hill muscles, no tendons, the five-state pattern generator;
  ``--rigid-gait``, default ``morphologies/human/genomes/best.json`` (0.72 m/s on 3000 J);
- ``muscle_tendon``: Geyer & Herr 2010's seven muscle-tendon units a leg under reflex control
  (``ModelSettings.muscle_model: muscle_tendon``, ``ControllerSettings.kind: reflex``);
  ``--gait`` (a search's best.json will do: it is read once, into a copy), default
  ``morphologies/human/genomes/speed_1.3.json`` when shipped, else
  ``morphologies/human/genomes/reflex_gh2010.json`` (GH2010's own gains: falls after about 1 s).
  A gait that falls before 3 s (the cost-at-speed window's start) is mostly start-up, not
  walking: a warning says so, and the figures then do not answer issue 22.

Each simulator is built once and warmed up (one discarded run: Numba's kernels load, Exudyn's
system is assembled); then rounds run the models alternately (A, B, A, B, ...) so that other
load on the machine hits both alike, for ``--duration`` wall seconds (default 120) or exactly
``--rounds``. Each `Simulator.run` is timed with this process's CPU time
(``time.process_time``: time the host gives other guests or processes is not counted) and wall
time. Figures: simulated seconds per CPU second and per wall second (× real time), median and
range over rounds; CPU µs per solver step; per round, the cost per simulated second of each
model ÷ the rigid model's (CPU and wall), median and range; the host's CPU steal
(`machine.CpuSteal`) and the load average. The stop reasons and distances show every round
replays the same run (both are deterministic). Ends with a Markdown block for
``bench/RESULTS.md``: date, machine, code revision and the command.
"""
from __future__ import annotations

import argparse
import hashlib
import os
import shlex
import statistics
import sys
import tempfile
import time
from argparse import Namespace
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

from machine import CpuSteal, describe, revision  # noqa: E402  (bench/machine.py: the script's folder is on sys.path)
from pipeline.commands.simulate import settings_from_args  # noqa: E402
from pipeline.controller import GENOME_LENGTH, load_genome  # noqa: E402
from pipeline.model import FORMULATIONS  # noqa: E402
from pipeline.settings import MUSCLE_MODELS  # noqa: E402
from pipeline.simulate import SimulationSettings, Simulator, genome_settings  # noqa: E402

HUMAN = ROOT / "morphologies" / "human"
NEWTON_MODES = ("modified", "per-step", "full")
MODEL_LABELS = {"rigid_2003": "rigid 2003 (12 Hill muscles, no tendons; pattern generator)",
                "muscle_tendon": "muscle-tendon (GH2010, 7 MTUs a leg; reflexes)"}
RIGID_GAIT = HUMAN / "genomes" / "best.json"
REFLEX_GAITS = (HUMAN / "genomes" / "speed_1.3.json", HUMAN / "genomes" / "reflex_gh2010.json")
STEADY_FROM_S = 3.0  # a run that falls before this (the cost-at-speed window's start) is mostly start-up


def standing_genome() -> np.ndarray:
    """Every state: light hip extensor, knee extensor and plantarflexor co-activation."""
    state = [1.0, -0.03, -0.02, 0.08, -0.03, -0.02, 0.08]
    return np.array(state * 5)


@dataclass
class Config:
    """One way to run the model: formulation, step and Newton settings."""

    formulation: str
    step_s: float
    newton: str = "modified"
    rel_tol: float = SimulationSettings().newton_relative_tolerance
    spectral_radius: float = 0.8
    contractivity: float = 0.5
    energy_limit_J: float = 5000.0

    def label(self) -> str:
        return (f"{self.formulation} {self.step_s * 1e3:g} ms, Newton {self.newton}, rel.tol {self.rel_tol:g}, "
                f"rho {self.spectral_radius:g}" + (f", contractivity {self.contractivity:g}"
                                                    if self.contractivity != 0.5 else ""))

    def simulator(self, recorded: dict | None = None) -> Simulator:
        """The configured simulator; ``recorded`` settings of a genome file (its controller
        options, energy limit, ...) are kept, except the step, formulation and Newton ones."""
        base = SimulationSettings.from_dict(recorded) if recorded else SimulationSettings(
            energy_limit_J=self.energy_limit_J)
        settings = replace(base, step_s=self.step_s, newton_relative_tolerance=self.rel_tol,
                           spectral_radius=self.spectral_radius,
                           model=replace(base.model, formulation=self.formulation))
        sim = Simulator(HUMAN, settings)
        # Newton variants: SimulationSettings has no field for them (yet), set Exudyn's directly
        newton = sim._sim.timeIntegration.newton
        newton.useModifiedNewton = self.newton != "full"
        newton.modifiedNewtonJacUpdatePerStep = self.newton == "per-step"
        newton.modifiedNewtonContractivity = self.contractivity
        sim.run(np.zeros(GENOME_LENGTH))  # warm up
        return sim


@dataclass
class Tally:
    simulated_s: float = 0.0
    wall_s: float = 0.0
    cpu_s: float = 0.0
    steps: int = 0
    newton: int = 0
    jacobians: int = 0
    runs: int = 0
    reasons: dict = field(default_factory=dict)
    distances: list = field(default_factory=list)

    def add(self, sim: Simulator, genome) -> None:
        started = time.process_time()
        evaluation = sim.run(genome)
        self.cpu_s += time.process_time() - started
        self.wall_s += evaluation.wall_time_s
        self.simulated_s += evaluation.simulated_time_s
        solver = sim.mbs.sys.get("dynamicSolver")
        if solver is not None:
            self.steps += solver.it.currentStepIndex
            self.newton += solver.it.newtonStepsCount
            self.jacobians += solver.it.newtonJacobiCount
        self.runs += 1
        self.reasons[evaluation.stop_reason] = self.reasons.get(evaluation.stop_reason, 0) + 1
        self.distances.append(evaluation.distance_m)

    def python_calls_per_step(self, formulation: str) -> float:
        residuals = (self.newton + self.steps) / max(self.steps, 1)
        jacobians = self.jacobians / max(self.steps, 1)
        if formulation == "kinematic_tree":
            return residuals + 20 * jacobians
        return 2 * residuals + jacobians

    def line(self, formulation: str) -> str:
        s = max(self.steps, 1)
        return (f"{self.simulated_s:.1f} s simulated: {self.simulated_s / self.wall_s:.1f}x real time "
                f"({self.simulated_s / self.cpu_s:.1f}x per CPU s), {self.runs / self.wall_s:.2f} evaluations/s; "
                f"per step {self.newton / s:.2f} Newton iterations, {self.jacobians / s:.2f} Jacobians, "
                f"{self.python_calls_per_step(formulation):.1f} Python calls; {self.reasons}")


def run_interleaved(configs, genomes) -> list[Tally]:
    sims = [c.simulator() for c in configs]
    tallies = [Tally() for _ in configs]
    for genome in genomes:
        for sim, tally in zip(sims, tallies):
            tally.add(sim, genome)
    return tallies


def errors(distances, reference) -> np.ndarray:
    d, r = np.asarray(distances), np.asarray(reference)
    return np.abs(d - r) / np.maximum(np.abs(r), 1e-9)


# ---------------------------------------------------------------------------------------
# (e) the muscle models, one sitting


def default_gait(muscle_model: str) -> Path:
    """The gait a muscle model replays unless told: the rigid model's shipped gait, or the
    first reflex gait of `REFLEX_GAITS` that exists (the last one if none)."""
    if muscle_model == "rigid_2003":
        return RIGID_GAIT
    return next((p for p in REFLEX_GAITS if p.exists()), REFLEX_GAITS[-1])


def shown(path: Path) -> str:
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


@dataclass
class Case:
    """One muscle model and its gait: the simulator, built once, and the timings of its runs
    (simulated, CPU and wall seconds a run)."""

    muscle_model: str
    gait_path: Path
    sim: Simulator = None
    genome: object = None
    step_s: float = 0.0
    sha256: str = ""
    simulated_s: list = field(default_factory=list)
    cpu_s: list = field(default_factory=list)
    wall_s: list = field(default_factory=list)
    outcomes: set = field(default_factory=set)

    def build(self, snapshot_dir: Path) -> float:
        """Read the gait once (a copy in ``snapshot_dir``: a search may rewrite its best.json),
        check its muscle model, build and warm up; returns the CPU seconds that took."""
        data = self.gait_path.read_bytes()
        self.sha256 = hashlib.sha256(data).hexdigest()
        snapshot = snapshot_dir / f"{self.muscle_model}.json"
        snapshot.write_bytes(data)
        started = time.process_time()
        settings, _ = settings_from_args(Namespace(), snapshot)
        if settings.model.muscle_model != self.muscle_model:
            raise SystemExit(f"{shown(self.gait_path)}: records model.muscle_model {settings.model.muscle_model!r}, "
                             f"expected {self.muscle_model!r} (give another gait file)")
        self.step_s = settings.step_s
        self.sim = Simulator(HUMAN, settings)
        self.genome = load_genome(snapshot)
        self.sim.run(self.genome)
        return time.process_time() - started

    def run(self) -> None:
        cpu0, wall0 = time.process_time(), time.perf_counter()
        evaluation = self.sim.run(self.genome)
        self.cpu_s.append(time.process_time() - cpu0)
        self.wall_s.append(time.perf_counter() - wall0)
        self.simulated_s.append(evaluation.simulated_time_s)
        self.outcomes.add(f"{evaluation.stop_reason} at {evaluation.distance_m:.3f} m, "
                          f"{evaluation.simulated_time_s:.2f} s")

    def per_cpu(self) -> list[float]:
        """Simulated seconds per CPU second, each round (× real time)."""
        return [s / c for s, c in zip(self.simulated_s, self.cpu_s)]

    def per_wall(self) -> list[float]:
        """Simulated seconds per wall second, each round (× real time)."""
        return [s / w for s, w in zip(self.simulated_s, self.wall_s)]

    def us_per_step(self) -> float:
        """CPU µs per solver step (median run)."""
        steps = statistics.median(self.simulated_s) / self.step_s
        return 1e6 * statistics.median(self.cpu_s) / steps


def spread(values, digits: int = 1) -> str:
    """Median (min–max)."""
    return f"{statistics.median(values):.{digits}f} ({min(values):.{digits}f}–{max(values):.{digits}f})"


def run_rounds(cases: list[Case], rounds: int | None, duration_s: float) -> None:
    """The cases alternately, ``rounds`` rounds, or (None) rounds until ``duration_s`` wall
    seconds have passed (at least 3)."""
    began = time.perf_counter()
    done = 0
    while (done < rounds) if rounds is not None else (done < 3 or time.perf_counter() - began < duration_s):
        for c in cases:
            c.run()
        done += 1


def cost_ratios(case: Case, reference: Case) -> tuple[list[float], list[float]]:
    """Per round, ``case``'s cost per simulated second ÷ ``reference``'s: (CPU, wall)."""
    cpu = [r / c for r, c in zip(reference.per_cpu(), case.per_cpu())]
    wall = [r / c for r, c in zip(reference.per_wall(), case.per_wall())]
    return cpu, wall


def results_block(cases: list[Case], sitting: dict) -> str:
    """The Markdown entry for bench/RESULTS.md (``sitting``: start, end, rounds, loads, steal, command)."""
    models = [c.muscle_model for c in cases]
    title = ("the muscle-tendon model's cost per simulated second against the rigid 2003 model's"
             if set(models) == set(MUSCLE_MODELS) else f"cost per simulated second of {', '.join(models)}")
    lines = [f"## Issue 22 ({sitting['start']}–{sitting['end']} UTC): {title} — `bench/sim_throughput.py`", "",
             f"`{sitting['command']}`, code at {revision(ROOT)}. One sitting: each `Simulator` built once and "
             f"warmed up, then {sitting['rounds']} round{'s' if sitting['rounds'] != 1 else ''} of the models alternately, each replaying its gait "
             f"with the settings the file records. Machine: {describe()}; load average {sitting['load'][0]:.1f} "
             f"at the start, {sitting['load'][1]:.1f} at the end; {sitting['steal']}.", "",
             "| model | gait (sha256) | step | simulated s a run | CPU s a run | wall s a run | × real time per CPU s "
             "| × real time per wall s | CPU µs per step | outcome (every run) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for c in cases:
        lines.append(f"| {MODEL_LABELS[c.muscle_model]} | `{shown(c.gait_path)}` ({c.sha256[:12]}) | "
                     f"{c.step_s * 1e3:g} ms | {statistics.median(c.simulated_s):.2f} | {spread(c.cpu_s, 3)} | "
                     f"{spread(c.wall_s, 3)} | **{spread(c.per_cpu())}** | {spread(c.per_wall())} | "
                     f"{c.us_per_step():.0f} | {'; '.join(sorted(c.outcomes))} |")
    reference = next((c for c in cases if c.muscle_model == "rigid_2003"), None)
    for c in cases:
        if reference is None or c is reference:
            continue
        cpu, wall = cost_ratios(c, reference)
        lines += ["", f"{c.muscle_model} ÷ rigid_2003, cost per simulated second, per round: **{spread(cpu, 2)} "
                      f"per CPU s**, {spread(wall, 2)} per wall s (median (min–max) of {len(cpu)} rounds; "
                      f"issue 22 asks at most 2)."]
    return "\n".join(lines)


def muscle_models(args) -> None:
    """(e): the muscle models' throughput in one sitting; prints progress, then the Markdown block."""
    gaits = {"rigid_2003": args.rigid_gait, "muscle_tendon": args.gait}
    cases = [Case(m, Path(gaits[m] or default_gait(m)).resolve()) for m in dict.fromkeys(args.muscle_models)]
    print(f"machine: {describe()}; code at {revision(ROOT)}")
    with tempfile.TemporaryDirectory() as snapshots:
        for c in cases:
            print(f"{c.muscle_model}: {shown(c.gait_path)}, build + warm-up {c.build(Path(snapshots)):.2f} CPU s, "
                  f"step {c.step_s * 1e3:g} ms", flush=True)
    load0, start = os.getloadavg()[0], time.strftime("%Y-%m-%d %H:%M", time.gmtime())
    with CpuSteal() as steal:
        run_rounds(cases, args.rounds, args.duration)
    sitting = {"start": start, "end": time.strftime("%H:%M", time.gmtime()), "rounds": len(cases[0].cpu_s),
               "load": (load0, os.getloadavg()[0]), "steal": steal.line(),
               "command": args.command}
    for c in cases:
        if min(c.simulated_s) < STEADY_FROM_S:
            print(f"warning: {shown(c.gait_path)} falls at {min(c.simulated_s):.2f} s: its runs are mostly the "
                  f"start-up, not a gait; give a walking gait (--gait / --rigid-gait)", file=sys.stderr)
    print("\n" + results_block(cases, sitting))


def parse_args(argv=None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--random", type=int, default=200, help="random genomes in the mix")
    parser.add_argument("--step", type=float, default=SimulationSettings().step_s)
    parser.add_argument("--reference-step", type=float, default=0.001)
    parser.add_argument("--energy-limit", type=float, default=5000.0)
    parser.add_argument("--seed", type=int, default=2003)
    parser.add_argument("--formulation", choices=FORMULATIONS + ("both",), default="both")
    parser.add_argument("--newton", choices=NEWTON_MODES, default="modified",
                        help="modified: Jacobian kept across steps (Exudyn's default); per-step: renewed "
                             "at every step; full: every iteration")
    parser.add_argument("--rel-tol", type=float, default=SimulationSettings().newton_relative_tolerance)
    parser.add_argument("--sweep", action="store_true", help="(d): Newton settings for generic_ode2")
    parser.add_argument("--sweep-random", type=int, default=24, help="random genomes per sweep setting")
    parser.add_argument("--muscle-models", nargs="+", choices=MUSCLE_MODELS,
                        help="(e) only: these muscle models' gaits alternately, in one sitting")
    parser.add_argument("--gait", type=Path, help="(e): the muscle_tendon model's reflex gait (default: "
                                                  "speed_1.3.json, else the 1.3 m/s search's best, else reflex_gh2010.json)")
    parser.add_argument("--rigid-gait", type=Path, help=f"(e): the rigid_2003 model's gait (default {shown(RIGID_GAIT)})")
    parser.add_argument("--duration", type=float, default=120.0, help="(e): wall seconds of rounds (at least 3 rounds)")
    parser.add_argument("--rounds", type=int, help="(e): exactly this many rounds, in place of --duration")
    args = parser.parse_args(argv)
    args.command = "python bench/sim_throughput.py " + shlex.join(sys.argv[1:] if argv is None else argv)
    return args


def main(argv=None) -> None:
    args = parse_args(argv)
    if args.muscle_models:
        muscle_models(args)
        return
    formulations = FORMULATIONS if args.formulation == "both" else (args.formulation,)
    configs = [Config(f, args.step, args.newton, args.rel_tol, energy_limit_J=args.energy_limit) for f in formulations]
    print(f"machine: {describe()}; code at {revision(ROOT)}")
    print(f"step {args.step * 1e3:g} ms, energy limit {args.energy_limit:g} J, Newton {args.newton}, "
          f"rel. tol. {args.rel_tol:g}; formulations: {', '.join(formulations)}")
    started = time.perf_counter()
    for c in configs:
        c.simulator()
    print(f"build + warm-up: {time.perf_counter() - started:.2f} s")

    for c, tally in zip(configs, run_interleaved(configs, [standing_genome()])):
        print(f"(a) standing genome, {c.formulation}: {tally.line(c.formulation)}")

    rng = np.random.default_rng(args.seed)
    genomes = rng.uniform(-1.0, 1.0, size=(args.random, GENOME_LENGTH))
    tallies = run_interleaved(configs, genomes)
    for c, tally in zip(configs, tallies):
        print(f"(b) {args.random} random genomes (seed {args.seed}), {c.formulation}: {tally.line(c.formulation)}")
    if len(tallies) == 2:
        a, b = tallies
        diff = np.abs(np.array(a.distances) - np.array(b.distances))
        print(f"    speed-up {b.simulated_s / b.wall_s / (a.simulated_s / a.wall_s):.2f}x wall, "
              f"{b.simulated_s / b.cpu_s / (a.simulated_s / a.cpu_s):.2f}x CPU; fitness of the two formulations "
              f"differs by at most {diff.max():.2e} m (median {np.median(diff):.1e} m)")

    fixed = sorted((HUMAN / "genomes").glob("*.json"))
    if not fixed:
        print("(c) no shipped genomes in morphologies/human/genomes: skipped")
    else:
        print(f"(c) fitness at {args.step * 1e3:g} ms against the {args.reference_step * 1e3:g} ms reference:")
        worst = worst_walk = 0.0
        for c in configs:
            for path in fixed:
                genome = load_genome(path)
                recorded = genome_settings(path)  # each genome runs with its own controller options
                if c.formulation != "generic_ode2" and (recorded.get("model") or {}).get("muscle_model") == "muscle_tendon":
                    print(f"    {c.formulation} {path.name}: skipped (the muscle-tendon model needs generic_ode2)")
                    continue
                energy = recorded.get("energy_limit_J")
                a = c.simulator(recorded).run(genome)
                b = replace(c, step_s=args.reference_step, rel_tol=1e-7).simulator(recorded).run(genome)
                error = abs(a.distance_m - b.distance_m) / max(abs(b.distance_m), 1e-9)
                walks = a.stop_reason == b.stop_reason == "energy_limit"
                worst = max(worst, error)
                worst_walk = max(worst_walk, error) if walks else worst_walk
                print(f"    {c.formulation} {path.name}: {a.distance_m:.3f} m ({a.stop_reason}) vs {b.distance_m:.3f} m "
                      f"({b.stop_reason}): {100 * error:.2f} %" + (" walks" if walks else "")
                      + (f" [genome's own limit {energy} J]" if energy else ""))
        print(f"    worst relative difference {100 * worst:.2f} %; of the genomes that walk {100 * worst_walk:.2f} %")

    if args.sweep:
        sweep(args)


def sweep(args) -> None:
    """(d) Newton settings for generic_ode2 at the search step, against a 1 ms reference."""
    hand = load_genome(HUMAN / "genomes" / "hand_crafted.json")
    rng = np.random.default_rng(args.seed + 1)
    genomes = [hand] + list(rng.uniform(-1.0, 1.0, size=(args.sweep_random, GENOME_LENGTH)))
    base = Config("generic_ode2", args.step, energy_limit_J=args.energy_limit)
    configs = [replace(base, newton="modified", rel_tol=1e-5),
               replace(base, newton="modified", rel_tol=1e-4),
               replace(base, newton="modified", rel_tol=1e-5, contractivity=0.2),
               replace(base, newton="per-step", rel_tol=1e-5),
               replace(base, newton="per-step", rel_tol=1e-4),
               replace(base, newton="per-step", rel_tol=1e-3),
               replace(base, newton="full", rel_tol=1e-5),
               replace(base, newton="full", rel_tol=1e-4),
               replace(base, newton="full", rel_tol=1e-3),
               replace(base, newton="per-step", rel_tol=1e-5, spectral_radius=0.6),
               replace(base, newton="per-step", rel_tol=1e-5, spectral_radius=0.9)]
    references = {"1 ms": replace(base, step_s=args.reference_step, newton="full", rel_tol=1e-7),
                  "0.5 ms": replace(base, step_s=args.reference_step / 2, newton="full", rel_tol=1e-7)}
    print(f"(d) Newton settings, generic_ode2 at {args.step * 1e3:g} ms: hand-crafted + {args.sweep_random} random "
          f"genomes (seed {args.seed + 1}); errors against {args.reference_step * 1e3:g} ms, full Newton, rel.tol 1e-7")
    ref_tallies = run_interleaved(list(references.values()), genomes)
    reference = ref_tallies[0].distances
    e = errors(ref_tallies[1].distances, reference)
    print(f"    the reference's own spread: 0.5 ms vs 1 ms: hand-crafted {100 * e[0]:.2f} %, random median "
          f"{100 * np.median(e[1:]):.2f} %, max {100 * e[1:].max():.1f} %, within 1 %: {int((e <= 0.01).sum())}/{len(e)}")
    for c, tally in zip(configs, run_interleaved(configs, genomes)):
        e = errors(tally.distances, reference)
        absolute = np.abs(np.array(tally.distances) - np.array(reference))
        print(f"    {c.label()}: {tally.simulated_s / tally.cpu_s:.1f}x per CPU s ({tally.simulated_s / tally.wall_s:.1f}x "
              f"wall), {tally.newton / tally.steps:.2f} it + {tally.jacobians / tally.steps:.2f} Jac per step; "
              f"error hand-crafted {100 * e[0]:.2f} %, random median {100 * np.median(e[1:]):.2f} % "
              f"(median {1e3 * np.median(absolute[1:]):.1f} mm), max {100 * e[1:].max():.1f} %, "
              f"within 1 %: {int((e <= 0.01).sum())}/{len(e)}")


if __name__ == "__main__":
    main()
