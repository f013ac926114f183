"""Throughput of the muscle-tendon model against the rigid 2003 model, in one sitting (prints a table).

    python bench/mtu_throughput.py [--repeats 5] [--mtu-genome PATH]

(a) rigid: the 2003 model (twelve Hill muscles, no tendons, the five-state pattern generator)
    replaying the shipped human gait, ``morphologies/human/genomes/best.json``;
(b) muscle-tendon: Geyer & Herr 2010's seven MTUs per leg under reflex control
    (``ModelSettings.muscle_model: muscle_tendon``) replaying
    ``results/search/reflex_walk_s1/best.json`` if present, else
    ``morphologies/human/genomes/reflex_gh2010.json``.

Each genome runs with the settings its file records, layered as ``python -m pipeline simulate``
does (`pipeline.commands.simulate.settings_from_args`). Each simulator is built once and warmed
up (one discarded run: Numba's compiled kernels load, Exudyn's system is assembled); then
``--repeats`` rounds run (a), (b), (a), (b), ... alternately so that other load on the machine
hits both alike, each `Simulator.run` timed with this process's CPU time (``time.process_time``,
which does not count time the host gives to other guests or processes) and wall time.

Figures: simulated seconds per CPU second and per wall second (× real time), the median over
rounds with the range; CPU µs per solver step (step = the genome's ``step_s``); the ratio
(b) / (a) per round, median and range. Stop reasons and distances show that every round replays
the same run (both are deterministic).
"""
from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from argparse import Namespace
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

from machine import CpuSteal  # noqa: E402  (bench/machine.py; the script's folder is on sys.path)
from pipeline.commands.simulate import settings_from_args  # noqa: E402
from pipeline.controller import load_genome  # noqa: E402
from pipeline.simulate import Simulator  # noqa: E402

HUMAN = ROOT / "morphologies" / "human"
RIGID_GENOME = HUMAN / "genomes" / "best.json"
MTU_GENOMES = (ROOT / "results" / "search" / "reflex_walk_s1" / "best.json", HUMAN / "genomes" / "reflex_gh2010.json")


@dataclass
class Case:
    """One model and genome: its simulator, built once, and the timings of its runs."""

    label: str
    genome_path: Path
    sim: Simulator = None
    genome: object = None
    step_s: float = 0.0
    simulated_s: list = field(default_factory=list)
    cpu_s: list = field(default_factory=list)
    wall_s: list = field(default_factory=list)
    outcomes: set = field(default_factory=set)

    def build(self) -> float:
        """Build and warm up; returns the CPU seconds that took."""
        started = time.process_time()
        settings, _ = settings_from_args(Namespace(), self.genome_path)
        self.step_s = settings.step_s
        self.sim = Simulator(HUMAN, settings)
        self.genome = load_genome(self.genome_path)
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
        return [s / c for s, c in zip(self.simulated_s, self.cpu_s)]

    def per_wall(self) -> list[float]:
        return [s / w for s, w in zip(self.simulated_s, self.wall_s)]

    def us_per_step(self) -> float:
        steps = statistics.median(self.simulated_s) / self.step_s
        return 1e6 * statistics.median(self.cpu_s) / steps


def spread(values, digits: int = 1) -> str:
    """Median (min–max)."""
    return f"{statistics.median(values):.{digits}f} ({min(values):.{digits}f}–{max(values):.{digits}f})"


def versions() -> str:
    from importlib.metadata import version

    parts = [f"python {platform.python_version()}"]
    for package in ("exudyn", "numba", "numpy"):
        try:
            parts.append(f"{package} {version(package)}")
        except Exception:  # not installed under that name
            pass
    return ", ".join(parts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="rounds of (a), (b)")
    parser.add_argument("--mtu-genome", type=Path, default=next((p for p in MTU_GENOMES if p.exists()), MTU_GENOMES[1]))
    args = parser.parse_args()
    cases = [Case("rigid 2003 model", RIGID_GENOME), Case("muscle-tendon (GH2010, reflex)", args.mtu_genome)]
    print(f"machine: {platform.node()} {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs; "
          f"{versions()}; load average {os.getloadavg()[0]:.1f} at the start")
    for c in cases:
        print(f"{c.label}: {c.genome_path.relative_to(ROOT) if c.genome_path.is_relative_to(ROOT) else c.genome_path}"
              f", build + warm-up {c.build():.2f} CPU s, step {c.step_s * 1e3:g} ms")
    started = time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime())
    with CpuSteal() as steal:
        for _ in range(args.repeats):
            for c in cases:
                c.run()
    print(f"{args.repeats} rounds from {started}, load average {os.getloadavg()[0]:.1f} at the end; {steal.line()}")
    print("\n| model | runs | simulated s a run | CPU s a run | wall s a run | × real time per CPU s | "
          "× real time per wall s | CPU µs per step | outcome |")
    print("|---|---|---|---|---|---|---|---|---|")
    for c in cases:
        print(f"| {c.label} | {len(c.cpu_s)} | {statistics.median(c.simulated_s):.2f} | {spread(c.cpu_s, 3)} | "
              f"{spread(c.wall_s, 3)} | {spread(c.per_cpu())} | {spread(c.per_wall())} | {c.us_per_step():.0f} | "
              f"{'; '.join(sorted(c.outcomes))} |")
    rigid, mtu = cases
    cpu_ratio = [b / a for a, b in zip(rigid.per_cpu(), mtu.per_cpu())]
    wall_ratio = [b / a for a, b in zip(rigid.per_wall(), mtu.per_wall())]
    print(f"\nmuscle-tendon / rigid throughput, per round: CPU {statistics.median(cpu_ratio):.3f} "
          f"({min(cpu_ratio):.3f}–{max(cpu_ratio):.3f}), wall {statistics.median(wall_ratio):.3f} "
          f"({min(wall_ratio):.3f}–{max(wall_ratio):.3f}); the muscle-tendon model costs "
          f"{1 / statistics.median(cpu_ratio):.2f}× the rigid one's CPU per simulated second")


if __name__ == "__main__":
    main()
