"""The muscle-tendon model's throughput against the rigid 2003 model: now `bench/sim_throughput.py`.

    python bench/mtu_throughput.py [--repeats 5] [--mtu-genome PATH]

runs ``python bench/sim_throughput.py --muscle-models rigid_2003 muscle_tendon --rounds REPEATS
[--gait PATH]`` (its docstring, part (e), says what is measured). Kept so that the command of
the issue-22 entry of 2026-12-19 in ``bench/RESULTS.md`` still runs; the default muscle-tendon
gait is sim_throughput's (that entry's ``results/search/reflex_walk_s1/best.json`` is gone).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import sim_throughput  # bench/sim_throughput.py (the script's folder is on sys.path)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="rounds of the two models")
    parser.add_argument("--mtu-genome", type=Path, help="the muscle-tendon model's reflex gait")
    args = parser.parse_args(argv)
    forwarded = ["--muscle-models", "rigid_2003", "muscle_tendon", "--rounds", str(args.repeats)]
    sim_throughput.main(forwarded + (["--gait", str(args.mtu_genome)] if args.mtu_genome else []))


if __name__ == "__main__":
    main()
