"""Snakemake script of rule claims: the paper's claims against the study tables."""
from sabp.claims import ClaimSettings, claim_rows, read_claim_inputs
from sabp.io import atomic_write_text, script_log

snakemake = globals()["snakemake"]
script_log(snakemake.log[0])

studies, optimality, paths = read_claim_inputs(snakemake.input.tables,
                                               snakemake.input.optimality,
                                               snakemake.input.paths)
table = claim_rows(studies, optimality, paths, pe_sim_noisy=snakemake.params.pe_sim_noisy,
                   settings=ClaimSettings.from_dict(snakemake.params.claims))
atomic_write_text(snakemake.output[0], table.to_csv(index=False))
print(table.to_string(index=False))
