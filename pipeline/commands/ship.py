"""``python -m pipeline ship MORPH CANDIDATE.json --out MORPH/genomes/best.json``: the walking
test, the steady-state analysis and the provenance of a candidate gait (`pipeline.ship`)."""
from __future__ import annotations

import json

from pipeline.analyse import steady_state
from pipeline.ship import ship


def ship_command(args) -> int:
    shipped = ship(args.morphology, args.candidate, args.out, args.previous, args.stage_result, args.summary,
                   args.machine, steady_state=steady_state)
    print(json.dumps(shipped["provenance"]["steady_state"], indent=1))
    print(f"shipped {args.candidate} -> {args.out}")
    return 0


def register_cli(subparsers) -> None:
    p = subparsers.add_parser("ship", help="walking test + steady-state analysis + provenance -> genomes/best.json")
    p.add_argument("morphology", help="morphology folder, e.g. morphologies/human")
    p.add_argument("candidate", help="candidate genome JSON (an evolve best.json)")
    p.add_argument("--out", required=True, help="the shipped file to write, e.g. MORPH/genomes/best.json")
    p.add_argument("--previous", help="the previously shipped file whose stages are kept (default: --out)")
    p.add_argument("--stage-result", dest="stage_result",
                   help="where the candidate is kept in the repository (recorded as the stage's result)")
    p.add_argument("--summary", help="one paragraph for provenance.summary (default: the previous file's)")
    p.add_argument("--machine", help="the machine the search ran on (default: the previous file's)")
    p.set_defaults(func=ship_command)
