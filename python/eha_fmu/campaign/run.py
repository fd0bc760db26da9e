"""Run a validated campaign on dask.distributed and write its results.

The runs are split into batches (one dask task each, executed by one of the
engines of campaign_engines.py). As each batch completes, its rows are
added to OUT/results.parquet (rewritten atomically: the file on disk is
always a complete Parquet file holding every finished batch), so an
interrupted campaign resumes where it stopped without redoing a finished
batch. Rows are keyed by run id: none is lost, none is written twice.

Two kinds of failure are told apart:

* a run's own outcome (status "ok", "refused", "diverged", or "error" for an
  importer exception inside one FMU run) is a result: it is kept and never
  run again;
* a batch that never produced outcomes (the task could not be deserialised
  or imported on a worker, its worker was lost beyond the retries, the
  `eha` process was killed, a binary or FMU is missing) is an
  infrastructure failure: its runs are recorded with status "failed" and
  the reason, and the next run of the same command runs that batch again
  instead of counting it as done. `summary["failed_batches"]` and
  `summary["failure"]` (the first reason) say what happened.
"""
import hashlib
import math
import os
import sys
import tempfile
import time
import uuid

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from eha_fmu import paths
from eha_fmu.campaign.engines import METRICS, run_batch

RESULTS = "results.parquet"
RETRIES = 3
# the status of a run whose batch failed outside the model (run again on resume)
FAILED = "failed"


def _base_file(text):
    """The base scenario's text as a file on this worker (cached by content)."""
    h = hashlib.sha256(text.encode()).hexdigest()[:16]
    path = os.path.join(tempfile.gettempdir(), f"eha-campaign-base-{h}.toml")
    if not os.path.exists(path):
        tmp = f"{path}.{os.getpid()}"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    return path


def batch_task(engine, base_text, runs, fmu_dir=None, base_dir=None):
    """One dask task: a batch of runs through one engine. `base_dir` is the base
    scenario's folder, against which its [fmus] paths are resolved."""
    import resource
    t0 = time.perf_counter()
    c0 = time.process_time() + _children_cpu(resource)
    out = run_batch(engine, _base_file(base_text), runs, fmu_dir=fmu_dir, base_dir=base_dir)
    cpu = time.process_time() + _children_cpu(resource) - c0
    return out, time.perf_counter() - t0, os.getpid(), cpu


def _children_cpu(resource):
    r = resource.getrusage(resource.RUSAGE_CHILDREN)  # the eha processes of the native engine
    return r.ru_utime + r.ru_stime


def schema(campaign):
    fields = [pa.field("run_id", pa.int64()), pa.field("batch_id", pa.int64()), pa.field("point", pa.int64()),
              pa.field("engine", pa.string()), pa.field("master", pa.string())]
    types = {"Real": pa.float64(), "Integer": pa.int64(), "Boolean": pa.bool_()}
    for key, section, name in [(c[0], c[1], c[2]) for c in campaign.cross] + \
                              [(p.key, p.section, p.name) for p in campaign.params]:
        fields.append(pa.field(key, types[campaign.core[section][name]["type"]]))
    fields += [pa.field("status", pa.string()), pa.field("message", pa.string()), pa.field("samples", pa.int64())]
    fields += [pa.field(m, pa.int64() if m.startswith("converge") else pa.float64()) for m in METRICS]
    fields += [pa.field("worker_pid", pa.int64()), pa.field("batch_seconds", pa.float64()),
               pa.field("batch_cpu_seconds", pa.float64())]
    return pa.schema(fields)


def _rows(campaign, engine, batch_id, runs, outcomes, seconds, pid, cpu):
    rows = []
    by_id = {o["run_id"]: o for o in outcomes}
    for r in runs:
        o = by_id.get(r["run_id"]) or {"status": "error", "message": "no outcome returned", "samples": 0}
        row = {"run_id": r["run_id"], "batch_id": batch_id, "point": r["point"], "engine": engine,
               "master": r["master"], "status": o["status"], "message": o["message"],
               "samples": o.get("samples", 0), "worker_pid": pid, "batch_seconds": seconds,
               "batch_cpu_seconds": cpu}
        for key in campaign.columns():
            s, n = key.split(".")
            row[key] = r[s][n]
        for m in METRICS:
            row[m] = o.get(m)
        rows.append(row)
    return rows


def build_id(engine, fmu_dir=None, foreign=None):
    """What computed the rows: the eha binary, the FMUs of the loop (ours or the base's foreign ones), or
    both (fmu-native: the Rust master over the FMUs)."""
    foreign = foreign or {}
    fmus = [foreign[role].path if role in foreign else os.path.join(fmu_dir or paths.fmu_dir(), f"{m}.fmu")
            for role, m in (("controller", "EhaController"), ("plant", "EhaPlant"))]
    files = {"native": [paths.eha_bin()], "fmu-native": [paths.eha_bin(), *fmus]}.get(engine, fmus)
    h = hashlib.sha256()
    for f in files:
        with open(f, "rb") as fh:
            h.update(hashlib.sha256(fh.read()).digest())
    return h.hexdigest()[:16]


class Results:
    """OUT/results.parquet: every finished batch, rewritten atomically per batch."""

    def __init__(self, out_dir, campaign, engine, batch_size, restart=False, fmu_dir=None):
        self.path = os.path.join(out_dir, RESULTS)
        self.schema = schema(campaign).with_metadata({
            "campaign": campaign.name, "digest": campaign.digest(), "engine": engine,
            "build": build_id(engine, fmu_dir, getattr(campaign, "foreign", None)),
            "batch_size": str(batch_size), "runs": str(len(campaign.runs))})
        self.tables = []
        if os.path.exists(self.path) and not restart:
            t = pq.read_table(self.path)
            md = {k.decode(): v.decode() for k, v in (t.schema.metadata or {}).items()}
            for key in ("digest", "engine", "build", "batch_size"):
                if md.get(key) != self.schema.metadata[key.encode()].decode():
                    raise SystemExit(f"{self.path} holds a different campaign ({key} {md.get(key)!r} != "
                                     f"{self.schema.metadata[key.encode()].decode()!r}): use another --out or --restart")
            # a batch that failed outside the model is not done: drop its rows, run it again
            failed = pc.equal(t.column("status"), FAILED)
            self.retry = set(t.filter(failed).column("batch_id").to_pylist())
            t = t.filter(pc.invert(failed))
            self.tables.append(t.cast(self.schema))
        else:
            self.retry = set()
        self.done = set(self.tables[0].column("batch_id").to_pylist()) if self.tables else set()

    def add(self, rows):
        self.tables.append(pa.Table.from_pylist(rows, schema=self.schema))
        self.write()

    def write(self):
        table = pa.concat_tables(self.tables) if self.tables else self.schema.empty_table()
        table = table.sort_by("run_id")  # rows in run order, whatever order batches finish in
        self.tables = [table]
        tmp = self.path + ".tmp"
        pq.write_table(table, tmp)
        os.replace(tmp, self.path)

    def table(self):
        t = pa.concat_tables(self.tables) if self.tables else self.schema.empty_table()
        return t.sort_by("run_id")


def _hopeless(e):
    """A failure that resubmitting cannot cure in this call (a missing binary or FMU,
    a module the scheduler cannot import): reported at once, retried on the next run."""
    from eha_fmu.paths import SetupError
    text = str(e)
    return isinstance(e, (SetupError, ModuleNotFoundError, ImportError)) or \
        "No module named" in text or "deserializ" in text


def default_batch_size(total, workers, engine):
    cap = 20 if engine == "fmu" else 200  # the fmpy engine's runs are 40x longer
    return max(1, min(cap, math.ceil(total / (8 * max(workers, 1)))))


def client_for(scheduler=None, workers=None):
    """A client of the scheduler at `scheduler`, or of a new LocalCluster."""
    from dask.distributed import Client, LocalCluster
    if scheduler:
        return Client(scheduler), None
    # the workers import eha_fmu as installed in this environment (pyproject.toml)
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=40)
    return Client(cluster), cluster


def run_campaign(campaign, out_dir, engine="native", scheduler=None, workers=None, batch_size=None,
                 restart=False, progress=True, on_batch=None, fmu_dir=None, client=None):
    """Run every batch not yet in OUT/results.parquet. Returns a summary dict;
    `on_batch(client, summary)` is called after each batch is written."""
    from dask.distributed import as_completed
    if engine == "native" and getattr(campaign, "foreign", None):
        roles = ", ".join(f"{r} {os.path.basename(c.path)}" for r, c in campaign.foreign.items())
        raise ValueError(f"the native engine runs the project's own models, and this campaign's base puts "
                         f"foreign FMUs in the loop ({roles}): use an FMU engine (--engine fmu)")
    os.makedirs(out_dir, exist_ok=True)
    own = client is None
    cluster = None
    if own:
        client, cluster = client_for(scheduler, workers)
    try:
        nworkers = len(client.scheduler_info().get("workers", {})) or (workers or 1)
        if batch_size is None:
            existing = os.path.join(out_dir, RESULTS)
            if os.path.exists(existing) and not restart:
                md = pq.read_schema(existing).metadata or {}
                batch_size = int(md.get(b"batch_size", b"0")) or None
        batch_size = batch_size or default_batch_size(len(campaign.runs), nworkers, engine)
        results = Results(out_dir, campaign, engine, batch_size, restart, fmu_dir)
        runs = campaign.runs
        batches = {b: runs[b * batch_size:(b + 1) * batch_size] for b in range(math.ceil(len(runs) / batch_size))}
        todo = [b for b in batches if b not in results.done]
        with open(campaign.base) as f:
            base_text = f.read()
        base_dir = os.path.dirname(os.path.abspath(campaign.base))
        summary = {"runs": len(runs), "batches": len(batches), "batch_size": batch_size,
                   "skipped_batches": len(batches) - len(todo), "executed_batches": 0, "retried_batches": 0,
                   "failed_batches": 0, "failed_runs": 0, "failure": None, "retried_failed": len(results.retry),
                   "workers": nworkers, "engine": engine, "seconds": 0.0, "path": results.path}
        bar = None
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=len(runs), initial=len(runs) - sum(len(batches[b]) for b in todo), unit="run",
                       desc=campaign.name, file=sys.stderr, smoothing=0.1)
        t0 = time.perf_counter()
        # task keys unique to this call: a client that ran another engine or
        # campaign of the same name must never hand back that call's results
        token = uuid.uuid4().hex[:12]
        futures = {}
        for b in todo:
            fut = client.submit(batch_task, engine, base_text, batches[b], fmu_dir, base_dir, key=f"{campaign.name}-{engine}-{token}-b{b}-a0",
                                pure=False, retries=RETRIES)
            futures[fut] = (b, 0)
        ac = as_completed(list(futures))
        written = set(results.done)
        for fut in ac:
            b, attempt = futures.pop(fut)
            if b in written:  # a duplicate result of a retried batch
                continue
            try:
                outcomes, seconds, pid, cpu = fut.result()
            except Exception as e:  # a batch that never ran to outcomes, on every worker it was given
                if attempt < RETRIES and not _hopeless(e):
                    summary["retried_batches"] += 1
                    nf = client.submit(batch_task, engine, base_text, batches[b], fmu_dir, base_dir,
                                       key=f"{campaign.name}-{engine}-{token}-b{b}-a{attempt + 1}", pure=False, retries=RETRIES)
                    futures[nf] = (b, attempt + 1)
                    ac.add(nf)
                    continue
                summary["failed_batches"] += 1
                summary["failed_runs"] += len(batches[b])
                reason = f"{type(e).__name__}: {e}".strip()
                summary["failure"] = summary["failure"] or reason
                outcomes = [{"run_id": r["run_id"], "status": FAILED, "samples": 0,
                             "message": f"batch failed after {attempt + 1} submissions (run it again to retry): {reason}"}
                            for r in batches[b]]
                seconds, pid, cpu = math.nan, -1, math.nan
            results.add(_rows(campaign, engine, b, batches[b], outcomes, seconds, pid, cpu))
            written.add(b)
            summary["executed_batches"] += 1
            if bar is not None:
                bar.update(len(batches[b]))
            if on_batch is not None:
                on_batch(client, summary)
        summary["seconds"] = time.perf_counter() - t0
        if bar is not None:
            bar.close()
        if not todo:
            results.write()
        return summary
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()
