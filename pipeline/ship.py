"""Ship a gait: a candidate genome file becomes a morphology's shipped ``genomes/best.json``.

    python -m pipeline ship MORPH CANDIDATE.json --out MORPH/genomes/best.json \
        [--previous FILE] [--stage-result PATH] [--summary TEXT] [--machine TEXT]

CANDIDATE is a search's output (`python -m pipeline evolve`'s ``best.json``, or an older
search's file with ``genome``, ``settings.simulation``, ``recipe`` and ``provenance``). The
command runs the walking test (`pipeline.robustness.walking_test`) and refuses a gait that
fails it, measures the steady state the way the reports do (the command passes
`pipeline.analyse.steady_state`: ``simulate`` then `pipeline.analyse.analyse_result`; this module,
on the search's side, imports no analysis), and writes ``--out`` atomically with the genome, the
settings it needs, the encoding's values and the provenance: the previous shipped file's
stages (``--previous``, default ``--out`` itself) plus this candidate's (its command, seed,
evaluations, wall and CPU time).
"""
from __future__ import annotations

import hashlib
import json
import sys
import tempfile
from dataclasses import asdict
from pathlib import Path
from typing import Callable

from pipeline.errors import UserError

STAGE_KEYS = ("command", "encoding", "optimiser", "fitness", "seed", "evaluations", "wall_time_s", "cpu_time_s")


class ShipError(UserError):
    """The candidate cannot be shipped (fails the walking test, or is unreadable)."""


def stage_of(candidate: dict, number: int, result: str) -> dict:
    """The provenance stage a candidate adds: its search's command, seed, evaluations, times."""
    own = dict(candidate.get("provenance") or {})
    stage = {"stage": number, **{k: own.get(k, candidate.get(k)) for k in STAGE_KEYS}}
    stage["result"] = result
    return {k: v for k, v in stage.items() if v is not None}


def ship(morphology_dir: str | Path, candidate_path: str | Path, out: str | Path, previous: str | Path | None = None,
         stage_result: str | None = None, summary: str | None = None, machine: str | None = None, *,
         steady_state: Callable[[str | Path, str | Path, Path], dict]) -> dict:
    """Check and write the shipped file (see the module docstring); return what was written.
    ``steady_state(morphology_dir, candidate, work_dir)`` measures the gait's steady state (the
    command passes `pipeline.analyse.steady_state`: the search side does not import the analysis).
    Raises `ShipError` (and writes nothing) if the candidate fails the walking test."""
    from pipeline.controller import load_genome
    from pipeline.optimise.checkpoint import atomic_write_text
    from pipeline.simulate import SimulationSettings, genome_settings
    from pipeline.robustness import walking_test

    candidate_path, out = Path(candidate_path), Path(out)
    previous = Path(previous) if previous is not None else out
    candidate = json.loads(candidate_path.read_text(encoding="utf-8"))
    before = json.loads(previous.read_text(encoding="utf-8")) if previous.is_file() else {}
    recorded = genome_settings(candidate_path)
    genome = load_genome(candidate_path)
    result = walking_test(morphology_dir, genome, SimulationSettings.from_dict(recorded))
    print(result.summary(), file=sys.stderr)
    if not result.passes:
        raise ShipError(f"{candidate_path}: fails the walking test; not shipped ({result.summary()})")
    with tempfile.TemporaryDirectory() as tmp:
        steady = steady_state(morphology_dir, candidate_path, Path(tmp))
    conditions = [asdict(c) for c in result.conditions]
    prev = before.get("provenance") or {}
    stages = list(prev.get("stages", []))
    provenance = {
        "summary": summary if summary is not None else prev.get("summary", ""),
        "options_needed": prev.get("options_needed", []),
        "stages": stages + [stage_of(candidate, len(stages) + 1, stage_result or str(candidate_path))],
        "machine": machine if machine is not None else prev.get("machine", ""),
        "check": "tests/test_shipped_genome.py runs the walking test and the steady-state cost on the current model",
        "walking_test": conditions,
        "energy_limit_J": SimulationSettings.from_dict(recorded).energy_limit_J,
        "distance_on_energy_limit_m": conditions[0]["distance_m"],
        "steady_state": steady,
        "genome_sha256": hashlib.sha256(json.dumps([float(g) for g in genome]).encode()).hexdigest(),
    }
    shipped = {"genome": [float(g) for g in genome], "fitness_m": candidate.get("fitness_m"),
               "robust_fitness_m": min(c["distance_m"] for c in conditions),
               "settings": {"simulation": recorded}}
    for key in ("encoding", "recipe", "parameters"):
        if key in candidate:
            shipped[key] = candidate[key]
    shipped["provenance"] = provenance
    atomic_write_text(out, json.dumps(shipped, indent=1) + "\n")
    return shipped
