# One report per species (the human's first: every other species' report shows its gate),
# then the comparison across species. The human's report shows its shipped gaits at prescribed
# speeds under issue 22's model when there are any (rule human_speeds).


rule human_speeds:
    input:
        unpack(human_speeds_inputs),
    output:
        report(directory(HUMAN_SPEEDS_DIR), patterns=["{name}.png"], caption="../report/human_speeds.rst",
               category="Human at prescribed speeds"),
    params:
        genomes=str(HUMAN_GENOMES),
        folder=str(MORPHOLOGIES / BASELINE),
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    log:
        f"{RESULTS}/logs/human_speeds.log",
    benchmark:
        f"{RESULTS}/benchmarks/human_speeds.tsv"
    shell:
        "{PIPELINE} human-speeds --genomes {params.genomes} --morphology {params.folder} --out {output}"
        " > {log} 2>&1"


rule species_report:
    input:
        unpack(species_report_inputs),
    output:
        html=report(f"{RESULTS}/{{species}}/report/{{species}}.html", caption="../report/species.rst",
                    category="Species", labels={"species": "{species}"}),
        json=f"{RESULTS}/{{species}}/report/{{species}}.json",
    params:
        runs=lambda wc: [run_dir(wc.species, r) for r in candidate_runs(wc.species)],
        folder=lambda wc: str(MORPHOLOGIES / wc.species),
        who=who_option,
        gate=gate_options(),
        seed=config["seed"],
        fibre=fibre_option,
        human_speeds=human_speeds_option,
    threads: 1
    resources:
        runtime=15,
        mem_mb=2000,
    log:
        f"{RESULTS}/logs/species_report/{{species}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/species_report/{{species}}.tsv"
    shell:
        "{PIPELINE} report species {params.runs} --morphology {params.folder} --name {wildcards.species}"
        " {params.who} {params.gate} --base-seed {params.seed} {params.fibre} {params.human_speeds}"
        " --html {output.html} --json {output.json}"
        " > {log} 2>&1"


rule comparison_report:
    input:
        unpack(speed_grid_inputs),
        species=[species_json(s) for s in SPECIES],
        html=[species_html(s) for s in SPECIES],
    output:
        html=report(COMPARISON["html"], caption="../report/comparison.rst", category="Comparison"),
        csv=report(COMPARISON["csv"], caption="../report/comparison_csv.rst", category="Comparison"),
        json=COMPARISON["json"],
    params:
        human=species_json(BASELINE),
        gate=gate_options(),
        speed_grid=speed_grid_option,
    threads: 1
    resources:
        runtime=15,
        mem_mb=2000,
    log:
        f"{RESULTS}/logs/comparison_report.log",
    benchmark:
        f"{RESULTS}/benchmarks/comparison_report.tsv"
    shell:
        "{PIPELINE} report compare {input.species} --human {params.human} {params.gate}"
        " {params.speed_grid} --html {output.html} --csv {output.csv} --json {output.json} > {log} 2>&1"
