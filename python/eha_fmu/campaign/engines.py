"""The two campaign engines behind one interface, `run_batch(engine, base,
runs)`: a list of runs (dicts with run_id, master, stop_time and the
controller / plant overrides) in, one outcome dict per run out, in order:
run_id, status ("ok", "refused", "diverged"), message, samples and the
metrics of eha_fmu.cosim (None when no sample ran).

* native: the Rust closed loop, `eha campaign` (src/simulation/campaign.rs);
  one process per batch.
* fmu: the fmpy master of eha_fmu.cosim (`cosim.run`, `cosim.metrics`)
  over fmu/EhaController.fmu and fmu/EhaPlant.fmu.
* fmu-native: the same FMUs through the Rust FMU master, `eha campaign
  --engine fmu` (src/cosim/); one process per batch, the FMUs loaded once.

Both compute the same metrics from the same definitions; with the same
master order they agree bit for bit (tests/python/test_campaign.py).
"""
import json
import subprocess

from eha_fmu import paths

ROOT = paths.root()
ENGINES = ("native", "fmu", "fmu-native")
METRICS = ["tracking_max_pos", "tracking_max_vel", "tracking_max_acc", "tracking_rms_pos", "tracking_rms_vel",
           "tracking_rms_acc", "estimation_max_pos", "estimation_max_vel", "estimation_max_acc",
           "estimation_rms_pos", "estimation_rms_vel", "estimation_rms_acc", "u_rms", "u_max",
           "converge_steps_pos", "converge_steps_acc"]


def _toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        # repr is the shortest string that reads back as the same double
        r = repr(v)
        return r if any(c in r for c in ".en") else r + ".0"
    raise TypeError(f"cannot write {v!r} to a batch")


def batch_toml(base, runs):
    lines = [f"base = {json.dumps(base)}"]
    for r in runs:
        lines.append("[[run]]")
        lines.append(f"id = {int(r['run_id'])}")
        if r.get("master"):
            lines.append(f"master = {json.dumps(r['master'])}")
        if r.get("stop_time") is not None:
            lines.append(f"stop_time = {_toml_value(float(r['stop_time']))}")
        for s in ("controller", "plant"):
            kv = ", ".join(f"{k} = {_toml_value(v)}" for k, v in r.get(s, {}).items())
            lines.append(f"{s} = {{ {kv} }}")
    return "\n".join(lines) + "\n"


def _native(base, runs, check=False, fmu_dir=None, engine="native", base_dir=None):
    cmd = [paths.eha_bin(), "campaign", "-", "--engine", engine] + (["--check"] if check else [])
    if engine == "fmu":
        cmd += ["--fmu-dir", fmu_dir or paths.fmu_dir()] + (["--base-dir", base_dir] if base_dir else [])
    p = subprocess.run(cmd, input=batch_toml(base, runs), capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"eha campaign: {p.stderr.strip()}")
    out = [json.loads(line) for line in p.stdout.splitlines() if line.strip()]
    if [o["id"] for o in out] != [int(r["run_id"]) for r in runs]:
        raise RuntimeError("eha campaign returned a different set of runs than it was given")
    for o in out:
        o["run_id"] = o.pop("id")
    return out


def native_batch(base, runs):
    return _native(base, runs)


def native_check(base, runs):
    """Validate each run's configuration (as the FMUs do at initialisation), without running it."""
    return _native(base, runs, check=True)


def fmu_batch(base, runs, fmu_dir=None, base_dir=None):

    from eha_fmu import cosim
    out = []
    for r in runs:
        sc = cosim.load_scenario(base)
        if base_dir is not None:
            sc["_dir"] = base_dir
        sc["controller"] = {**sc["controller"], **r.get("controller", {})}
        sc["plant"] = {**sc["plant"], **r.get("plant", {})}
        if r.get("stop_time") is not None:
            sc["stop_time"] = float(r["stop_time"])
        if r.get("master"):
            sc["master"] = r["master"]
        o = {"run_id": int(r["run_id"]), "status": "ok", "message": "", "samples": 0}
        rows = None
        try:
            rows = cosim.run(sc, fmu_dir=fmu_dir, progress=False)
        except cosim.Refused as e:
            o.update(status="refused", message=str(e))
        except cosim.Diverged as e:
            o.update(status="diverged", message=str(e))
            rows = e.rows
        except Exception as e:  # an importer error is an outcome too, never a lost row
            o.update(status="error", message=f"{type(e).__name__}: {e}")
        m = cosim.metrics(rows) if rows is not None and len(rows) else None
        o["samples"] = 0 if rows is None else int(len(rows))
        for k in METRICS:
            o[k] = None if m is None else (int(m[k]) if k.startswith("converge") else float(m[k]))
        out.append(o)
    return out


def run_batch(engine, base, runs, fmu_dir=None, base_dir=None):
    if engine == "native":
        return native_batch(base, runs)
    if engine == "fmu":
        return fmu_batch(base, runs, fmu_dir, base_dir)
    if engine == "fmu-native":
        return _native(base, runs, fmu_dir=fmu_dir, engine="fmu", base_dir=base_dir)
    raise ValueError(f"engine '{engine}' is not one of {ENGINES}")
