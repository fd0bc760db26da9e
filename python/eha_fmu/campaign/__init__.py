"""Uncertainty campaigns: a TOML design (`spec`) run in batches on
dask.distributed (`run`) through one of two engines (`engines`: the native
Rust loop or the fmpy master over the FMUs); `cli` is `eha-campaign`,
`bench` the throughput benchmark, `tune` the robust tuning of the defaults."""
