"""Stage `tables`: the control comparison table and the complete claims table (piezofgm.studies.tables)."""

import xarray as xr

import pipeline_io
from captions import write_caption
from piezofgm.io import artifacts
from piezofgm.studies.captions import caption_values
from piezofgm.studies.scenarios import NO_COMPARISON, infeasible_tables
from piezofgm.studies.synthesis_records import is_feasible
from piezofgm.studies.tables import tables


def main(snakemake):
    log = pipeline_io.get_logger(snakemake)
    params = pipeline_io.params_dict(snakemake)
    templates = params.pop("caption_templates")
    out = snakemake.output
    records = [xr.load_dataset(f) for f in snakemake.input.synthesis]
    feasible = all(is_feasible(ds) for ds in records)
    fragment = pipeline_io.csv_rows(snakemake.input.control_claims)  # none where no closed loop is built
    if not feasible:  # a scope in which a design found no verified controller
        comparison, claims = infeasible_tables(records, fragment)
    else:
        inputs = {key: [xr.load_dataset(f) for f in snakemake.input[key]]
                  for key in ("closedloop", "montecarlo", "margins", "lqr")}
        comparison, claims = tables(**inputs, fragment=fragment, params=params)
    for r in claims.rows:
        log.info("%s: %s = %s -> %s", r["claim"], r["metric"], r.get("value", ""), r["holds"])
    for table, csv_path, md_path in ((comparison, out.comparison_csv, out.comparison_md),
                                     (claims, out.claims_csv, out.claims_md)):
        artifacts.write_table(table.rows, csv_path, md_path, config=params, title=table.title, source="tables",
                              columns=table.columns)
    for item, key, path in (("control_comparison", "comparison", out.comparison_caption),
                            ("claims", "claims", out.claims_caption)):
        if not feasible:
            with artifacts.atomic_path(path) as tmp, open(tmp, "w") as fh:
                fh.write(NO_COMPARISON)
        else:
            write_caption(path, {**params, "caption_template": templates[key]}, caption_values(item, inputs))


if __name__ == "__main__":
    main(snakemake)  # noqa: F821
