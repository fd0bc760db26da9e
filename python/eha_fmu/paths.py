"""Where the checkout, the `eha` binary and the FMUs are: the one resolver
every module of the package uses.

The package runs against a checkout of the project (the Rust binaries and
the FMUs are built there, the scenarios and documents live there). The
checkout is, in order:

1. `EHA_ROOT`, if set;
2. the nearest folder at or above the current directory that holds
   `Cargo.toml` and `modelDescription/`;
3. the folder the package was installed from (an editable install: the
   package sits in `python/eha_fmu/` of the checkout).

`EHA_BIN` overrides the `eha` binary (default `ROOT/target/release/eha`)
and `EHA_FMU_DIR` the FMU folder (default `ROOT/fmu`). Whatever is missing
raises `SetupError` naming the path and the command that makes it.
"""
from __future__ import annotations

import os
from functools import lru_cache


class SetupError(RuntimeError):
    """A checkout, binary or FMU this command needs is not where it should be."""


def _is_checkout(path: str) -> bool:
    return os.path.isfile(os.path.join(path, "Cargo.toml")) and os.path.isdir(os.path.join(path, "modelDescription"))


@lru_cache(maxsize=None)
def root() -> str:
    """The project checkout (see the module's documentation for the order)."""
    env = os.environ.get("EHA_ROOT")
    if env:
        if not _is_checkout(env):
            raise SetupError(f"EHA_ROOT={env} is not a checkout of the project (no Cargo.toml and modelDescription/ there)")
        return os.path.abspath(env)
    here = os.path.abspath(os.getcwd())
    while True:
        if _is_checkout(here):
            return here
        parent = os.path.dirname(here)
        if parent == here:
            break
        here = parent
    installed = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    if _is_checkout(installed):
        return installed
    raise SetupError("no checkout of the project found: run from inside it, or set EHA_ROOT to it")


def path(*parts: str) -> str:
    """A path inside the checkout."""
    return os.path.join(root(), *parts)


def eha_bin(required: bool = True) -> str:
    """The `eha` command-line binary (EHA_BIN, else target/release/eha)."""
    p = os.environ.get("EHA_BIN") or path("target", "release", "eha")
    if required and not os.access(p, os.X_OK):
        raise SetupError(f"{p} is missing: build it with `cargo build --release --bin eha` (or set EHA_BIN)")
    return p


def fmu_dir(version: int = 2) -> str:
    """The folder of the built FMUs (EHA_FMU_DIR, else fmu/), fmi3/ inside it for FMI 3.0."""
    base = os.environ.get("EHA_FMU_DIR") or path("fmu")
    return base if version == 2 else os.path.join(base, "fmi3")


def fmu(model: str, version: int = 2, required: bool = True) -> str:
    """One built FMU, e.g. fmu("EhaPlant") or fmu("EhaController", 3)."""
    p = os.path.join(fmu_dir(version), f"{model}.fmu")
    if required and not os.path.isfile(p):
        raise SetupError(f"{p} is missing: build the FMUs with `scripts/build_fmus.sh` (or set EHA_FMU_DIR)")
    return p
