# Stage `tables`: the control comparison table and the complete claims table of
# a scope. Rule `tables` builds the paper case's (results/tables/, flagged for
# the report with the captions its job renders), rule `scenario_tables` a
# scenario's (results/scenarios/<name>/tables/, not in the report: a report
# caption is one file per rule, and the report shows the paper case). Both are
# made by the loop below from one definition.


for _rule, _scope, _flagged in (
    ("tables", RESULTS, True),
    ("scenario_tables", SCENARIO_SCOPE, False),
):

    rule:
        name:
            _rule
        input:
            closedloop=tables_input("closedloop"),
            montecarlo=tables_input("montecarlo"),
            margins=tables_input("margins"),
            lqr=tables_input("lqr"),
            control_claims=tables_input("control_claims"),
            margins_check=tables_input("margins_check"),
            synthesis=synthesis_records,
        output:
            **tables_outputs("{scope}", _flagged),
        log:
            "{scope}/logs/tables/tables.log",
        benchmark:
            "{scope}/benchmarks/tables/tables.tsv"
        wildcard_constraints:
            scope=_scope,
        conda:
            "../envs/piezofgm.yaml"
        params:
            n_values=scoped(lambda c: c["control"]["n_values"]),
            n_reference=scoped(lambda c: c["control"]["n_reference"]),
            settling_band=scoped(lambda c: c["simulation"]["settling_band"]),
            thickness=scoped(lambda c: c["piezo"]["thickness"]),
            max_field=scoped(lambda c: c["piezo"]["max_field"]),
            caption_templates=lambda wildcards: {
                "comparison": caption_template("control_comparison")(wildcards),
                "claims": caption_template("claims")(wildcards),
            },
            config_paths=config_paths(
                n_values="control.n_values",
                n_reference="control.n_reference",
                settling_band="simulation.settling_band",
                thickness="piezo.thickness",
                max_field="piezo.max_field",
            ),
            code=code_digest("tables.py"),
        script:
            "../scripts/tables.py"


for _scope in SCOPE_CONFIGS:
    (FINAL_TARGETS if _scope == RESULTS else STUDY_TARGETS).extend(
        f"{_scope}/tables/{name}"
        for name in (
            "control_comparison.csv",
            "control_comparison.md",
            "claims.csv",
            "claims.md",
        )
    )
