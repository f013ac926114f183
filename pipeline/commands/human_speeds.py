"""``python -m pipeline human-speeds [--genomes FOLDER] --out DIR``: the human's gaits at
prescribed speeds, each replayed as ``simulate`` does, judged against issue 22's "done when"
(`pipeline.human_speeds`)."""
from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

from pipeline import human_speeds as hs
from pipeline.commands.simulate import settings_from_args
from pipeline.simulate import record_run

DEFAULT_GENOMES = "morphologies/human/genomes"
DEFAULT_MORPHOLOGY = "morphologies/human"


def simulate_replay(morphology: str | Path):
    """``replay(gait_file, run_dir)`` that does what ``python -m pipeline simulate MORPHOLOGY
    GAIT_FILE --out RUN_DIR`` does (no flags: the code's defaults under the gait file's settings)."""
    def replay(gait_file: Path, run_dir: Path):
        settings, sources = settings_from_args(SimpleNamespace(), gait_file)
        return record_run(str(morphology), str(gait_file), settings, run_dir, sources)

    return replay


def human_speeds_command(args) -> int:
    gaits = hs.find_gaits(args.genomes)
    missing = hs.missing_speeds(gaits)
    found = ", ".join(f"{hs.speed_text(v)} m/s {p.name}" for v, p in gaits.items())
    print(f"{len(gaits)} gait(s) in {args.genomes}: {found}"
          + (f"; missing {', '.join(hs.speed_text(v) for v in missing)} m/s" if missing else ""))
    result = hs.judge_speeds(gaits, args.out, simulate_replay(args.morphology), progress=print)
    for check in result.checks:
        print(f"{'PASS' if check.passes else 'FAIL'}  {check.name}: {check.measured}")
    passed = sum(c.passes for c in result.checks)
    print(f"{passed} of {len(result.checks)} checks pass; wrote {len(result.written)} files to {args.out}")
    return 0


def register_cli(subparsers) -> None:
    p = subparsers.add_parser("human-speeds", help="replay the human's speed_<v>.json gaits and judge them "
                                                   "against issue 22 (cost-speed, gait at 1.3 m/s)")
    p.add_argument("--genomes", default=DEFAULT_GENOMES,
                   help=f"folder of speed_<v>.json gait files and walk_1.3.json (default {DEFAULT_GENOMES})")
    p.add_argument("--morphology", default=DEFAULT_MORPHOLOGY, help=f"morphology folder (default {DEFAULT_MORPHOLOGY})")
    p.add_argument("--out", required=True, help="output folder (human_speeds.csv/.md, cost_speed.png, gait figures)")
    p.set_defaults(func=human_speeds_command)
