#!/usr/bin/env python3
"""Run an uncertainty campaign (scenarios/campaigns/*.toml) on dask.distributed.

    venv/bin/eha-campaign scenarios/campaigns/ci_16.toml --out out/ci_16
    venv/bin/eha-campaign CAMPAIGN.toml --engine fmu --workers 2
    venv/bin/eha-campaign CAMPAIGN.toml --scheduler tcp://HOST:8786

The campaign file is validated first (every error names its key); nothing
runs if it is wrong. By default a LocalCluster with one worker per core is
started; --scheduler uses a running scheduler instead: start it and its
workers from an environment with this package installed (scripts/venv.sh
makes venv/), on machines with a built checkout (target/release/eha, fmu/):

    venv/bin/dask scheduler &
    venv/bin/dask worker tcp://HOST:8786 --nthreads 1 &

Results go to OUT/results.parquet, one row per run (parameters, status,
message, metrics); running the same command again resumes an interrupted
campaign. OUT/summary.md is the metrics table.

Exit status: 0 when every run has an outcome (ok, refused, diverged or a
run's own error); 3 when some batches failed outside the model (an import
error on a worker, a worker lost beyond its retries, a killed process, a
missing binary): their runs are recorded with status "failed", the reason
is the last line printed, and the same command runs them again; 2 for a
campaign file that does not validate.
"""
import argparse
import os
import sys

from eha_fmu.campaign.engines import ENGINES
from eha_fmu.campaign.spec import Campaign, CampaignError
from eha_fmu.paths import SetupError


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("campaign", help="campaign TOML")
    ap.add_argument("--out", help="output directory (default out/campaigns/NAME)")
    ap.add_argument("--engine", choices=ENGINES, default="native")
    ap.add_argument("--scheduler", help="address of a running dask scheduler, e.g. tcp://HOST:8786")
    ap.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
    ap.add_argument("--batch-size", type=int, help="runs per task (default: about 8 tasks per worker)")
    ap.add_argument("--restart", action="store_true", help="discard existing results in OUT")
    ap.add_argument("--check", action="store_true", help="validate and list the design; run nothing")
    ap.add_argument("--no-progress", action="store_true")
    a = ap.parse_args(argv)
    try:
        c = Campaign(a.campaign)
    except (CampaignError, SetupError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{c.name}: {len(c.runs)} runs ({c.plan} design of {len(c.points())} points"
          f" x {len(c._cross_combos())} crossed x {len(c.masters)} master orders)", file=sys.stderr)
    if a.check:
        return 0
    from eha_fmu.campaign.run import run_campaign
    out = a.out or os.path.join("out", "campaigns", c.name)
    if a.engine == "native" and c.foreign:
        print(f"error: the native engine runs the project's own models, and the base scenario puts "
              f"{', '.join(os.path.basename(x.path) for x in c.foreign.values())} in the loop: use --engine fmu",
              file=sys.stderr)
        return 2
    s = run_campaign(c, out, engine=a.engine, scheduler=a.scheduler, workers=a.workers, batch_size=a.batch_size,
                     restart=a.restart, progress=not a.no_progress)
    import pyarrow.parquet as pq
    t = pq.read_table(s["path"]).to_pandas()
    cross = [k for k in c.columns() if k in {x[0] for x in c.cross}]
    groups = ["master"] + cross
    import numpy as np
    lines = [f"# {c.name}: {len(t)} runs ({a.engine} engine)", "", c.description, "",
             "| " + " | ".join(groups) + " | runs | ok | refused | diverged | error | failed | median max abs e_pos (m) | p95 | worst |",
             "|" + "---|" * (len(groups) + 9)]
    for key, g in t.groupby(groups):
        key = key if isinstance(key, tuple) else (key,)
        ok = g[g.status == "ok"]["tracking_max_pos"].to_numpy(dtype=float)
        bad = int((g.status != "ok").sum())
        st = {x: int((g.status == x).sum()) for x in ("ok", "refused", "diverged", "error", "failed")}
        med, p95 = (np.median(ok), np.percentile(ok, 95)) if len(ok) else (np.nan, np.nan)
        worst = "diverged/refused" if bad else f"{ok.max():.3g}"
        lines.append("| " + " | ".join(map(str, key)) + f" | {len(g)} | {st['ok']} | {st['refused']} | "
                     f"{st['diverged']} | {st['error']} | {st['failed']} | {med:.3g} | {p95:.3g} | {worst} |")
    md = "\n".join(lines) + "\n"
    with open(os.path.join(out, "summary.md"), "w") as f:
        f.write(md)
    print(md)
    print(f"{s['executed_batches']} batches run, {s['skipped_batches']} already done; "
          f"{s['runs']} runs in {s['path']} ({s['seconds']:.1f} s, {s['workers']} workers)", file=sys.stderr)
    failed = int((t.status == "failed").sum())
    if failed:
        print(f"error: {failed} of {len(t)} runs failed outside the model and are not results; fix the cause "
              f"and run the same command again to retry them. First reason: {s['failure'] or _first_reason(t)}",
              file=sys.stderr)
        return 3
    return 0


def _first_reason(t):
    m = t[t.status == "failed"].message
    return m.iloc[0] if len(m) else "unknown"


if __name__ == "__main__":
    sys.exit(main())
