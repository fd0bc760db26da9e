"""Identification from a log: the experiment through the FMUs
(`experiment`), `eha identify` / `eha design` as Python functions (`wrap`)
and the generated docs/identify.md (`report`)."""
from eha_fmu.identify.wrap import IdentifyError, design, identify

__all__ = ["IdentifyError", "design", "identify"]
