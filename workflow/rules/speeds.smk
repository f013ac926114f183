# The speed grid (issue 15, off by default: speed_grid.run): per species and speed, the least
# metabolic cost at a prescribed mean speed (pipeline.cost_at_speed:make_cost_at_speed_fitness,
# feasibility first: speed held within speed_tolerance, the energy limit reached), the human at
# human_speeds_m_per_s and every other species at the same Froude numbers v^2/(g L); each
# search's best gait simulated and walking-tested; the points and the cost-speed curves
# (pipeline.cost_speed_curves) go into the comparison report.

from pipeline.gait import speed_at_froude
from pipeline.gait import leg_length_from_morphology

from pipeline.constants import GRAVITY_M_PER_S2

SPEED_GRID = config["speed_grid"]
_SPECIES_FOLDERS = species_folders()
for _key in ("generations_by_species", "simulation_by_species"):  # a misspelt species would be ignored
    _unknown = sorted(set(SPEED_GRID[_key]) - set(_SPECIES_FOLDERS))
    if _unknown:
        raise WorkflowError(f"config speed_grid.{_key}: no species folder {', '.join(_unknown)} in {MORPHOLOGIES}; "
                            f"expected one of {', '.join(_SPECIES_FOLDERS)}")


def _leg_length(species):
    return leg_length_from_morphology(load_morphology(MORPHOLOGIES / species))


def speed_targets(species):
    """Target speeds (m/s) of a species: the human's speeds (for others, those of
    ``other_species_at_human_speeds_m_per_s``) at the same Froude numbers."""
    human_leg = _leg_length(BASELINE)
    speeds = SPEED_GRID["human_speeds_m_per_s"]
    if species != BASELINE and SPEED_GRID["other_species_at_human_speeds_m_per_s"]:
        speeds = SPEED_GRID["other_species_at_human_speeds_m_per_s"]
    froude = [v * v / (GRAVITY_M_PER_S2 * human_leg) for v in speeds]
    leg = human_leg if species == BASELINE else _leg_length(species)
    return [speed_at_froude(f, leg) for f in froude]


SPEED_TARGETS = {s: speed_targets(s) for s in SPECIES} if SPEED_GRID["run"] else {}


def speed_dir(species, k):
    return f"{RESULTS}/{species}/speeds/v{k}"


def speed_seed(wildcards):
    return job_seed(config["seed"], wildcards.species, "speed", int(wildcards.k))


def speed_contents(species, k):
    """The evolve --config of one speed: the species' search settings with the speed objective."""
    out = {key: value for key, value in search_contents(species).items() if key not in ("fitness", "factory_kwargs")}
    out["factory"] = "pipeline.cost_at_speed:make_cost_at_speed_fitness"
    out["factory_kwargs"] = {"target_speed_m_per_s": SPEED_TARGETS[species][k],
                             "window_start_s": SPEED_GRID["window_start_s"],
                             "speed_tolerance": SPEED_GRID["speed_tolerance"],
                             "walking_test": SPEED_GRID["walking_test"],
                             "start_up_grade": SPEED_GRID["start_up_grade"]}
    out["simulation"] = {**out["simulation"], "energy_limit_J_per_kg": SPEED_GRID["energy_limit_J_per_kg"],
                         **SPEED_GRID["simulation_by_species"].get(species, {})}
    out["cmaes"] = {**SEARCH["cmaes"], "sigma0": SPEED_GRID["sigma0"]}
    return out


def speed_checkpoint(wildcards):
    k = int(wildcards.k)
    identity = _checkpoint_identity(wildcards.species, speed_contents(wildcards.species, k), speed_seed(wildcards),
                                    SPEED_GRID["popsize"], f"speed-{k}", genome=start_genome(wildcards.species)[0])
    return str(checkpoint_file(f"{RESULTS}/checkpoints/{wildcards.species}", f"speed-v{k}", identity))


def speed_generations(species):
    """CMA-ES generations of a species' speed searches (the baseline, or a named species, may get more)."""
    if species in SPEED_GRID["generations_by_species"]:
        return SPEED_GRID["generations_by_species"][species]
    return SPEED_GRID["baseline_generations"] if species == BASELINE and SPEED_GRID["baseline_generations"] \
        is not None else SPEED_GRID["generations"]


def speed_points():
    return [(s, k) for s in SPEED_TARGETS for k in range(len(SPEED_TARGETS[s]))]


wildcard_constraints:
    k="[0-9]+",


SPEED_GRID_FILES = {"points": f"{RESULTS}/comparison/speed_grid.csv",
                    "curves": f"{RESULTS}/comparison/cost_speed_curves.csv",
                    "figure": f"{RESULTS}/comparison/cost_speed_curves.png"}


rule speed_settings:
    output:
        f"{RESULTS}/settings/{{species}}/speed-v{{k}}.yaml",
    params:
        contents=lambda wc: speed_contents(wc.species, int(wc.k)),
    threads: 1
    resources:
        runtime=5,
        mem_mb=200,
    run:
        Path(output[0]).parent.mkdir(parents=True, exist_ok=True)
        Path(output[0]).write_text(yaml.safe_dump(json.loads(json.dumps(params.contents)), sort_keys=True),
                                   encoding="utf-8")


rule speed_search:
    input:
        genome=lambda wc: start_genome(wc.species)[0],
        validation=f"{RESULTS}/{{species}}/validation.txt",
        settings=f"{RESULTS}/settings/{{species}}/speed-v{{k}}.yaml",
    output:
        best=f"{RESULTS}/{{species}}/speeds/v{{k}}/search/best.json",
        history=f"{RESULTS}/{{species}}/speeds/v{{k}}/search/history.csv",
    params:
        folder=lambda wc: str(MORPHOLOGIES / wc.species),
        seed=speed_seed,
        out=lambda wc: f"{speed_dir(wc.species, wc.k)}/search",
        checkpoint=speed_checkpoint,
        generations=lambda wc: speed_generations(wc.species),
        popsize=SPEED_GRID["popsize"],
    threads: SEARCH["threads"]
    resources:
        runtime=lambda wc, threads: max(10, math.ceil(2 * SPEED_GRID["popsize"] * (speed_generations(wc.species) + 1)
                                                      * SEARCH["seconds_per_evaluation"] / 4 / threads / 60) + 5),
        mem_mb=lambda wc, threads: 1000 + 500 * threads,
    log:
        f"{RESULTS}/logs/speed_search/{{species}}/v{{k}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/speed_search/{{species}}/v{{k}}.tsv"
    shell:
        "{PIPELINE} evolve {params.folder} --config {input.settings} --start shaped --optimiser cmaes"
        " --seed {params.seed} --generations {params.generations} --population {params.popsize}"
        " --genome {input.genome} --workers {threads} --checkpoint {params.checkpoint} --out {params.out}"
        " --quiet > {log} 2>&1"


rule speed_run:  # the genome file's recorded settings (the speed search's budget) replay it
    input:
        genome=f"{RESULTS}/{{species}}/speeds/v{{k}}/search/best.json",
    output:
        summary=f"{RESULTS}/{{species}}/speeds/v{{k}}/run/summary.json",
        trajectory=f"{RESULTS}/{{species}}/speeds/v{{k}}/run/trajectory.csv",
        robustness=f"{RESULTS}/{{species}}/speeds/v{{k}}/run/robustness.json",
    params:
        folder=lambda wc: str(MORPHOLOGIES / wc.species),
        out=lambda wc: f"{speed_dir(wc.species, wc.k)}/run",
    threads: 1
    resources:
        runtime=60,
        mem_mb=1500,
    log:
        f"{RESULTS}/logs/speed_run/{{species}}/v{{k}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/speed_run/{{species}}/v{{k}}.tsv"
    shell:
        "({PIPELINE} simulate {params.folder} {input.genome} --out {params.out}"
        " && {PIPELINE} walking-test {params.folder} {input.genome} --out {output.robustness}) > {log} 2>&1"


RECOST = SPEED_GRID["baseline_recost_energetics"]


def recost_points():
    """(species, k, energetics) of the baseline's speed-grid gaits re-costed under other energetics."""
    return [(s, k, e) for s, k in speed_points() if s == BASELINE for e in RECOST]


def speed_point_spec(species, k, run="run"):
    return (f"{speed_dir(species, k)}/{run}:{species}:{SPEED_TARGETS[species][k]!r}:"
            f"{job_seed(config['seed'], species, 'speed', k)}")


wildcard_constraints:
    energetics="|".join(RECOST) if RECOST else "none",


rule recost_settings:
    output:
        f"{RESULTS}/settings/energetics-{{energetics}}.yaml",
    threads: 1
    resources:
        runtime=5,
        mem_mb=200,
    run:
        Path(output[0]).parent.mkdir(parents=True, exist_ok=True)
        Path(output[0]).write_text(yaml.safe_dump({"model": {"energetics": wildcards.energetics}}), encoding="utf-8")


rule speed_recost:  # the same gait (its recorded settings) under other muscle energetics, walking-tested again
    input:
        genome=f"{RESULTS}/{{species}}/speeds/v{{k}}/search/best.json",
        settings=f"{RESULTS}/settings/energetics-{{energetics}}.yaml",
    output:
        summary=f"{RESULTS}/{{species}}/speeds/v{{k}}/run-{{energetics}}/summary.json",
        trajectory=f"{RESULTS}/{{species}}/speeds/v{{k}}/run-{{energetics}}/trajectory.csv",
        robustness=f"{RESULTS}/{{species}}/speeds/v{{k}}/run-{{energetics}}/robustness.json",
    params:
        folder=lambda wc: str(MORPHOLOGIES / wc.species),
        out=lambda wc: f"{speed_dir(wc.species, wc.k)}/run-{wc.energetics}",
    threads: 1
    resources:
        runtime=60,
        mem_mb=1500,
    log:
        f"{RESULTS}/logs/speed_recost/{{species}}/v{{k}}-{{energetics}}.log",
    shell:
        "({PIPELINE} simulate {params.folder} {input.genome} --settings {input.settings} --out {params.out}"
        " && {PIPELINE} walking-test {params.folder} {input.genome} --settings {input.settings}"
        " --out {output.robustness}) > {log} 2>&1"


rule speed_analyse:  # the baseline's speed-grid gaits: metrics and joint angles beside the published pattern
    input:
        summary=f"{RESULTS}/{{species}}/speeds/v{{k}}/run/summary.json",
        robustness=f"{RESULTS}/{{species}}/speeds/v{{k}}/run/robustness.json",
        pattern=str(GAIT_PATTERN),
    output:
        directory(f"{RESULTS}/{{species}}/speeds/v{{k}}/run/analysis"),
    params:
        run_dir=lambda wc: f"{speed_dir(wc.species, wc.k)}/run",
    threads: 1
    resources:
        runtime=15,
        mem_mb=2000,
    log:
        f"{RESULTS}/logs/speed_analyse/{{species}}/v{{k}}.log",
    shell:
        "{PIPELINE} analyse {params.run_dir} --out {output} --gait-pattern {input.pattern} --no-animation > {log} 2>&1"


rule speed_grid:
    input:
        [f"{speed_dir(s, k)}/run/robustness.json" for s, k in speed_points()],
        [f"{speed_dir(s, k)}/run/analysis" for s, k in speed_points() if s == BASELINE and GAIT_PATTERN.is_file()],
        [f"{speed_dir(s, k)}/run-{e}/robustness.json" for s, k, e in recost_points()],
    output:
        points=SPEED_GRID_FILES["points"],
        curves=SPEED_GRID_FILES["curves"],
        figure=SPEED_GRID_FILES["figure"],
    params:
        points=" ".join([speed_point_spec(s, k) for s, k in speed_points()]
                        + [speed_point_spec(s, k, f"run-{e}") for s, k, e in recost_points()]),
        stem=SPEED_GRID_FILES["figure"][:-len(".png")],
        window=SPEED_GRID["window_start_s"],
        tolerance=SPEED_GRID["speed_tolerance"],
    threads: 1
    resources:
        runtime=10,
        mem_mb=2000,
    log:
        f"{RESULTS}/logs/speed_grid.log",
    shell:
        "{PIPELINE} report speed-grid {params.points} --window-start {params.window}"
        " --speed-tolerance {params.tolerance} --human {BASELINE} --csv {output.points}"
        " --curves-csv {output.curves} --figure-stem {params.stem} > {log} 2>&1"
