"""``python -m pipeline simulate MORPH GENOME.json --out DIR`` and
``python -m pipeline walking-test MORPH GENOME.json --out robustness.json``.

Both replay a genome with its settings in layers (`settings_from_args`): the code's defaults,
the settings the genome file records, a ``--settings`` file, then the flags.
"""
from __future__ import annotations

from pathlib import Path

from pipeline.controller import GENOME_LENGTH, load_genome
from pipeline.files import atomic_path, atomic_write_json
from pipeline.robustness import walking_test
from pipeline.settings import SimulationSettings, genome_settings, layer_settings, settings_sources
from pipeline.simulate import Simulator, record_run


def simulate_command(args) -> int:
    warn_if_other_body(args.genome, args.morphology)
    settings, sources = settings_from_args(args, args.genome)
    evaluation = record_run(args.morphology, args.genome, settings, args.out, sources)
    print(f"{evaluation.stop_reason}: {evaluation.distance_m:.3f} m, {evaluation.metabolic_energy_J:.1f} J, "
          f"{evaluation.simulated_time_s:.2f} s simulated in {evaluation.wall_time_s:.2f} s -> {args.out}")
    return 0


def warn_if_other_body(genome_path, morphology_dir) -> None:
    """Say on stderr when the gait file was searched on another body than the morphology's now
    (its recorded morphology_sha256): it may then not walk as its search scored it."""
    import sys

    from pipeline.errors import UserError
    from pipeline.human_speeds import body_note, search_record
    try:
        note = body_note(search_record(genome_path), morphology_dir)
    except (UserError, OSError):  # an unreadable file is reported by the replay itself
        return
    if note:
        print(f"warning: {genome_path}: {note}", file=sys.stderr)


SETTINGS_FLAGS = ("step_s", "energy_limit_J", "time_limit_s", "run_past_limit_s")


def settings_from_args(args, genome_path=None) -> tuple[SimulationSettings, dict]:
    """The run's settings from its layers (`pipeline.settings`): the code's defaults, the
    settings ``genome_path`` records (unless ``--ignore-genome-settings``), the ``--settings``
    file, then the flags. Returns the settings and what to record beside them:
    ``settings_sources`` ({dotted key: "genome", "settings file", "flags" or "default"}) and
    ``settings_files`` (the genome and settings files read)."""
    layers, files = [], {}
    if genome_path is not None and not getattr(args, "ignore_genome_settings", False):
        recorded = genome_settings(genome_path)
        if recorded:
            layers.append(("genome", recorded))
            files["genome"] = str(genome_path)
    if getattr(args, "settings", None):
        import yaml
        layers.append(("settings file", yaml.safe_load(Path(args.settings).read_text()) or {}))
        files["settings file"] = str(args.settings)
    layers.append(("flags", {key: getattr(args, key) for key in SETTINGS_FLAGS if getattr(args, key, None) is not None}))
    merged, given = layer_settings(layers)
    settings = SimulationSettings.from_dict(merged)
    return settings, {"settings_sources": settings_sources(settings.as_dict(), given), "settings_files": files}


def add_settings_arguments(p) -> None:
    """The simulation-settings flags shared by the commands that simulate (read by
    `settings_from_args`): flags over the ``--settings`` file over the genome file's own."""
    p.add_argument("--energy-limit", dest="energy_limit_J", type=float, help="metabolic energy limit (J)")
    p.add_argument("--step", dest="step_s", type=float, help="solver step (s)")
    p.add_argument("--time-limit", dest="time_limit_s", type=float, help="simulated time cap (s)")
    p.add_argument("--settings", help="YAML file of simulation settings (keys of SimulationSettings); "
                                      "overrides the settings the genome file records")
    p.add_argument("--ignore-genome-settings", action="store_true",
                   help="do not apply the simulation settings the genome file records (default: apply them)")


def walking_test_command(args) -> int:
    settings, sources = settings_from_args(args, args.genome)
    genome = load_genome(args.genome)
    result = walking_test(args.morphology, genome, settings)
    data = result.to_dict()
    data["settings"] = settings.as_dict()
    data.update(sources)
    data["genome_file"] = str(args.genome)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_json(out, data)
    print(result.summary())
    return 0


def register_cli(subparsers) -> None:
    p = subparsers.add_parser("simulate", help="simulate one genome; write summary.json and trajectory.csv")
    p.add_argument("morphology", help="morphology folder, e.g. morphologies/human")
    p.add_argument("genome", help=f"genome JSON: a list of {GENOME_LENGTH} numbers in [-1, 1] or {{'genome': [...]}}")
    p.add_argument("--out", required=True, help="output folder")
    add_settings_arguments(p)
    p.add_argument("--run-past-limit", dest="run_past_limit_s", type=float, help="keep simulating after the limit (s)")
    p.set_defaults(func=simulate_command)

    p = subparsers.add_parser("walking-test", help="run the walking test (step/2, mass ±5 %%) on a genome")
    p.add_argument("morphology", help="morphology folder")
    p.add_argument("genome", help="genome JSON")
    p.add_argument("--out", required=True, help="robustness.json to write")
    add_settings_arguments(p)
    p.set_defaults(func=walking_test_command)
