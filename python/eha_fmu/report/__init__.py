"""The generated documents: `results` (docs/results.md, the seed's
experiments and claims), `robustness` (docs/robustness.md from the
campaigns), `faults` (its fault section), `compatibility`
(docs/compatibility.md from the test records), `variables` (the FMU
variable tables of docs/variables.md); `cli` is `eha-report`."""
