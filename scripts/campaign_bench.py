#!/usr/bin/env python3
"""Campaign throughput: runs per second per worker of both engines, and the
speed-up from 1 to 2 dask workers, on the 8 s default loop (SSMCF, the
reduced plant, each of a2 .. b in [0.8, 1.2] x nominal, a Latin hypercube).

    venv/bin/python scripts/campaign_bench.py            # measure, write the JSON and the section
    venv/bin/python scripts/campaign_bench.py --section  # only rewrite the section from the JSON

Targets (benchmarks, never timed tests): 10,000 native runs in < 2 min on a
2-core machine; 1,000 FMU runs in < 10 min. Writes docs/metrics/campaign_bench.json
and the "Uncertainty campaigns" section of docs/performance.md (between its
markers; scripts/bench.sh puts the section back after regenerating the file).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
JSON = os.path.join(ROOT, "docs", "metrics", "campaign_bench.json")
DOC = os.path.join(ROOT, "docs", "performance.md")
START, END = "<!-- campaign-bench:start -->", "<!-- campaign-bench:end -->"

CAMPAIGN = """
name = "bench_{engine}_{n}"
description = "throughput benchmark"
base = "{base}"
[fixed]
plant = {{ model = 2 }}
[uncertain]
"plant.a2" = {{ relative = [0.8, 1.2] }}
"plant.a3" = {{ relative = [0.8, 1.2] }}
"plant.a11" = {{ relative = [0.8, 1.2] }}
"plant.a12" = {{ relative = [0.8, 1.2] }}
"plant.a13" = {{ relative = [0.8, 1.2] }}
"plant.b" = {{ relative = [0.8, 1.2] }}
[design]
plan = "lhs"
n = {n}
seed = 11
"""


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def measure(engine, n, workers, tmp):
    from campaign_run import client_for, run_campaign
    from campaign_spec import Campaign
    path = os.path.join(tmp, f"bench_{engine}_{n}.toml")
    with open(path, "w") as f:
        f.write(CAMPAIGN.format(engine=engine, n=n, base=os.path.join(ROOT, "scenarios", "default.toml")))
    c = Campaign(path)
    l0, t0 = load(), time.perf_counter()
    client, cluster = client_for(workers=workers)
    client.wait_for_workers(workers, timeout=300)
    t_up = time.perf_counter() - t0
    try:
        s = run_campaign(c, os.path.join(tmp, f"out_{engine}_{n}_{workers}"), engine=engine, client=client,
                         progress=True)
    finally:
        client.close()
        cluster.close()
    import pyarrow.parquet as pq
    t = pq.read_table(s["path"]).to_pandas()
    per_batch = t.drop_duplicates("batch_id")
    busy = float(per_batch["batch_seconds"].sum())
    cpu = float(per_batch["batch_cpu_seconds"].sum())
    r = {"engine": engine, "runs": n, "workers": workers, "startup_s": t_up, "campaign_s": s["seconds"],
         "ok": int((t.status == "ok").sum()), "batch_size": s["batch_size"],
         "runs_per_s": n / s["seconds"], "runs_per_s_per_worker": n / s["seconds"] / workers, "cpu_s_per_run": cpu / n,
         "runs_per_busy_s": n / busy, "load_before": l0, "load_after": load()}
    print(json.dumps(r), file=sys.stderr)
    return r


def section(data):
    rows = data["results"]
    by = {(r["engine"], r["workers"]): r for r in rows}
    out = [START, "## Uncertainty campaigns (scripts/campaign_bench.py)", "",
           f"The 8 s default loop (SSMCF on the reduced plant, a Latin hypercube over a2 .. b in [0.8, 1.2] x nominal) "
           f"as a dask campaign on a LocalCluster of 1 and 2 workers (one thread each), results to Parquet. "
           f"Measured at commit {data['commit']} on {data['date']}, {data['cpus']} CPUs; the machine was shared: the "
           f"load average (1, 5, 15 min) is given before and after each measurement. Wall time of the campaign "
           f"excludes the cluster start-up (given separately); 'per busy second' divides by the time the tasks "
           f"themselves took; 'CPU ms per run' is the CPU time (user + system) the tasks used, engine "
           f"processes included, which the load does not inflate.", "",
           "| engine | workers | runs | ok | batch size | cluster start-up s | campaign wall s | runs/s | runs/s per worker | runs per busy second | CPU ms per run | load before | load after |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['engine']} | {r['workers']} | {r['runs']} | {r['ok']} | {r['batch_size']} | {r['startup_s']:.1f} | "
                   f"{r['campaign_s']:.1f} | {r['runs_per_s']:.2f} | {r['runs_per_s_per_worker']:.2f} | "
                   f"{r['runs_per_busy_s']:.2f} | {1000 * r['cpu_s_per_run']:.2f} | {r['load_before']} | {r['load_after']} |")
    out.append("")
    for e in ("native", "fmu"):
        if (e, 1) in by and (e, 2) in by:
            out.append(f"* {e}: speed-up from 1 to 2 workers {by[(e, 2)]['runs_per_s'] / by[(e, 1)]['runs_per_s']:.2f}x "
                       f"(runs/s, {by[(e, 1)]['runs']} and {by[(e, 2)]['runs']} runs).")
    for e, n, limit in (("native", 10000, 120.0), ("fmu", 1000, 600.0)):
        r = by.get((e, 2))
        if r:
            # measured at n runs, or extrapolated at the measured rate when fewer were run
            t = r["campaign_s"] if r["runs"] == n else n / r["runs_per_s"]
            how = "measured" if r["runs"] == n else f"extrapolated from {r['runs']} runs at {r['runs_per_s']:.2f} runs/s"
            free = n * r["cpu_s_per_run"] / 2
            out.append(f"* Target {n} {e} runs in < {limit:.0f} s on 2 workers: {t:.1f} s, {how} "
                       f"({'met' if t < limit else '**missed**'} at the load shown). The CPU time measured, "
                       f"{1000 * r['cpu_s_per_run']:.2f} ms per run, on two free cores: {free:.1f} s "
                       f"({'within' if free < limit else 'over'} the target; an estimate, not a measurement "
                       f"of wall time).")
    out += ["", END]
    return "\n".join(out)


def write_section(data):
    text = open(DOC).read() if os.path.exists(DOC) else ""
    sec = section(data)
    if START in text and END in text:
        text = text[:text.index(START)] + sec + text[text.index(END) + len(END):]
    else:
        text = text.rstrip("\n") + "\n\n" + sec + "\n"
    with open(DOC, "w") as f:
        f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--section", action="store_true", help="only rewrite the section from the saved JSON")
    ap.add_argument("--native", type=int, nargs=2, default=[2000, 10000], metavar=("N1", "N2"),
                    help="native runs on 1 and on 2 workers")
    ap.add_argument("--fmu", type=int, nargs=2, default=[40, 1000], metavar=("N1", "N2"),
                    help="FMU runs on 1 and on 2 workers")
    a = ap.parse_args()
    if not a.section:
        res = []
        with tempfile.TemporaryDirectory() as tmp:
            for engine, (n1, n2) in (("native", a.native), ("fmu", a.fmu)):
                res.append(measure(engine, n1, 1, tmp))
                res.append(measure(engine, n2, 2, tmp))
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                cwd=ROOT).stdout.strip()
        data = {"commit": commit, "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                "cpus": os.cpu_count(), "results": res}
        os.makedirs(os.path.dirname(JSON), exist_ok=True)
        with open(JSON, "w") as f:
            json.dump(data, f, indent=1)
    with open(JSON) as f:
        write_section(json.load(f))
    print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
