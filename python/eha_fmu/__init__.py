"""EHA sliding-mode controller-filters as FMUs: the Python side.

* `eha_fmu.cosim`: the fmpy master of the two FMUs (Gauss-Seidel or Jacobi)
  and the metrics every engine computes;
* `eha_fmu.experiments`: the seed's experiments and claims through the FMUs;
* `eha_fmu.campaign`: uncertainty campaigns on dask.distributed (spec, run,
  engines, throughput bench, robust tuning);
* `eha_fmu.identify`: the identification experiment, wrappers of
  `eha identify` / `eha design` and the identification report;
* `eha_fmu.report`: the generated documents (results, robustness, faults,
  compatibility, variable tables);
* `eha_fmu.paths`: where the checkout, the `eha` binary and the FMUs are.

Console commands: eha-cosim, eha-campaign, eha-identify,
eha-identify-experiment, eha-tune, eha-report (each with --help).
"""
__version__ = "0.1.0"
