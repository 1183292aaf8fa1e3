# Stage `findings`: results/tables/findings.md, where each finding of the paper
# holds in the readings of the study (the paper case and the scenarios), the
# best reading, what the paper case shows and the paper numbers no reading
# reproduces, rendered from the run's tables (piezofgm.studies.findings).


rule findings:
    input:
        assumptions=f"{RESULTS}/tables/assumptions.csv",
        claims=f"{RESULTS}/tables/claims.csv",
        table1=f"{RESULTS}/tables/table1.csv",
        comparison=f"{RESULTS}/tables/control_comparison.csv",
    output:
        f"{RESULTS}/tables/findings.md",
    log:
        f"{RESULTS}/logs/findings/findings.log",
    benchmark:
        f"{RESULTS}/benchmarks/findings/findings.tsv"
    conda:
        CONDA_ENV
    params:
        multiplier=config["control"]["robust"]["multiplier"],
        error_bound=config["reduction"]["error_bound"]["kind"],
        config_paths=config_paths(
            multiplier="control.robust.multiplier",
            error_bound="reduction.error_bound.kind",
        ),
        code=code_digest("findings.py"),
    script:
        "../scripts/findings.py"


STUDY_TARGETS.append(f"{RESULTS}/tables/findings.md")
