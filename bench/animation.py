"""Cost of one gait animation (issue 23 item 4: the default run animates every candidate gait).

    python bench/animation.py [--gait morphologies/human/genomes/best.json] [--fps 15] [--rounds 3]

Replays the gait once (`pipeline simulate`'s settings layers), then renders its GIF
`--rounds` times with `pipeline.figures.animate` at the default config's frame rate and size
(no MP4), printing each round's CPU and wall seconds and the CPU milliseconds per frame, with
the machine's CPU steal beside them. To compare two versions of the code, run this script from
each checkout in turn, alternately, in one sitting.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from machine import CpuSteal, describe, revision  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--gait", default=str(ROOT / "morphologies/human/genomes/best.json"))
    parser.add_argument("--morphology", default=str(ROOT / "morphologies/human"))
    parser.add_argument("--fps", type=float, default=15.0)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    from pipeline import figures
    from pipeline.commands.simulate import settings_from_args
    from pipeline.simulate import record_run
    import pandas as pd

    print(describe())
    print(revision())
    with tempfile.TemporaryDirectory() as tmp:
        run_args = argparse.Namespace(settings=None, ignore_genome_settings=False, step_s=None, energy_limit_J=None,
                                      time_limit_s=None, run_past_limit_s=None)
        settings, sources = settings_from_args(run_args, args.gait)
        record_run(args.morphology, args.gait, settings, Path(tmp) / "run", sources)
        traj = pd.read_csv(Path(tmp) / "run" / "trajectory.csv")
        frames = int(traj["time_s"].iloc[-1] * args.fps) + 1
        print(f"{args.gait}: {traj['time_s'].iloc[-1]:.2f} s simulated, {frames} frames at {args.fps:g} fps")
        for k in range(args.rounds):
            with CpuSteal() as steal:
                cpu0, wall0 = time.process_time(), time.perf_counter()
                figures.animate(traj, Path(tmp) / "animation.gif", fps=args.fps, mp4=False)
                cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
            print(f"round {k + 1}: {cpu:.2f} CPU s, {wall:.2f} wall s, {1000 * cpu / frames:.1f} CPU ms per frame; "
                  f"{steal.line()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
