#!/usr/bin/env python3
"""Campaign throughput: runs per second per worker of the three engines
(native, fmu: fmpy, fmu-native: the Rust FMU master), and the speed-up from
1 to 2 dask workers, on the 8 s default loop (SSMCF, the reduced plant, each
of a2 .. b in [0.8, 1.2] x nominal, a Latin hypercube); then native and
fmu-native side by side, alternating, on the same 1,000 runs on 2 workers.

    venv/bin/python -m eha_fmu.campaign.bench            # measure, write the JSON and the section
    venv/bin/python -m eha_fmu.campaign.bench --section  # only rewrite the section from the JSON

Targets (benchmarks, never timed tests): 10,000 native runs in < 2 min on a
2-core machine; 1,000 FMU runs in < 10 min; the Rust FMU engine at >= 0.7x the
native engine's runs/s, and 1,000 of its runs in < 5 s on 2 workers. Writes docs/metrics/campaign_bench.json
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

from eha_fmu import paths

ROOT = paths.root()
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
    from eha_fmu.campaign.run import client_for, run_campaign
    from eha_fmu.campaign.spec import Campaign
    path = os.path.join(tmp, f"bench_{engine}_{n}.toml")
    with open(path, "w") as f:
        f.write(CAMPAIGN.format(engine=engine, n=n, base=os.path.join(ROOT, "scenarios", "default.toml")))
    c = Campaign(path)
    l0, t0 = load(), time.perf_counter()
    client, cluster = client_for(workers=workers)
    client.wait_for_workers(workers, timeout=300)
    t_up = time.perf_counter() - t0
    try:
        s = run_campaign(c, os.path.join(tmp, f"out_{engine}_{n}_{workers}_{time.time_ns()}"), engine=engine, client=client,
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


def side_by_side(n, reps, tmp):
    """native and fmu-native alternating on the same campaign (2 workers)."""
    pairs = []
    for i in range(reps):
        order = ("native", "fmu-native") if i % 2 == 0 else ("fmu-native", "native")
        got = {e: measure(e, n, 2, tmp) for e in order}
        pairs.append({"native": got["native"], "fmu-native": got["fmu-native"],
                      "ratio": got["fmu-native"]["runs_per_s"] / got["native"]["runs_per_s"],
                      "cpu_ratio": got["native"]["cpu_s_per_run"] / got["fmu-native"]["cpu_s_per_run"]})
    return pairs


def side_section(pairs):
    import statistics
    n = pairs[0]["native"]["runs"]
    out = ["", f"Side by side: native and fmu-native alternating ({len(pairs)} pairs, each engine once per pair, "
               f"order swapped every pair), the same {n}-run campaign on 2 workers, same FMUs (fmu/):", "",
           "| pair | native wall s | fmu-native wall s | runs/s ratio fmu-native / native | native CPU ms per run | fmu-native CPU ms per run | CPU ratio | load before |",
           "|---|---|---|---|---|---|---|---|"]
    for i, p in enumerate(pairs):
        a, b = p["native"], p["fmu-native"]
        out.append(f"| {i + 1} | {a['campaign_s']:.2f} | {b['campaign_s']:.2f} | {p['ratio']:.2f} | "
                   f"{1000 * a['cpu_s_per_run']:.2f} | {1000 * b['cpu_s_per_run']:.2f} | {p['cpu_ratio']:.2f} | {a['load_before']} |")
    ratio = statistics.median(p["ratio"] for p in pairs)
    cpu = statistics.median(p["cpu_ratio"] for p in pairs)
    wall = statistics.median(p["fmu-native"]["campaign_s"] * 1000 / n for p in pairs)
    free = statistics.median(p["fmu-native"]["cpu_s_per_run"] for p in pairs) * 1000 / 2
    out += ["", f"* Target fmu-native >= 0.7x native's runs/s on our FMUs: median ratio {ratio:.2f} "
                f"({'met' if ratio >= 0.7 else '**missed**'}); in CPU time per run {cpu:.2f}.",
            f"* Target 1000 fmu-native runs of the 8 s default loop in < 5 s on 2 workers: median {wall:.2f} s "
            f"({'measured' if n == 1000 else f'scaled from {n} runs'}; {'met' if wall < 5 else '**missed**'} at the load shown); "
            f"its CPU time on two free cores {free:.2f} s."]
    return out


def section(data):
    rows = data["results"]
    by = {(r["engine"], r["workers"]): r for r in rows}
    out = [START, "## Uncertainty campaigns (eha_fmu.campaign.bench)", "",
           f"The 8 s default loop (SSMCF on the reduced plant, a Latin hypercube over a2 .. b in [0.8, 1.2] x nominal) "
           f"as a dask campaign on a LocalCluster of 1 and 2 workers (one thread each), results to Parquet. "
           f"Measured at commit {data['commit']} on {data['date']}, {data['cpus']} CPUs; the machine was shared: the "
           f"load average (1, 5, 15 min) is given before and after each measurement. Wall time of the campaign "
           f"excludes the cluster start-up (given separately); 'per busy second' divides by the time the tasks "
           f"themselves took; 'CPU ms per run' is the CPU time (user + system) the tasks used, engine "
           f"processes included, which the load does not inflate.", "",
           *([f"The native and fmu rows are kept from the measurement at commit {data['kept']['commit']} on "
              f"{data['kept']['date']} (`--only-rust`); the fmu-native rows and the side-by-side pairs are from "
              f"this one.", ""] if data.get("kept") else []),
           "| engine | workers | runs | ok | batch size | cluster start-up s | campaign wall s | runs/s | runs/s per worker | runs per busy second | CPU ms per run | load before | load after |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['engine']} | {r['workers']} | {r['runs']} | {r['ok']} | {r['batch_size']} | {r['startup_s']:.1f} | "
                   f"{r['campaign_s']:.1f} | {r['runs_per_s']:.2f} | {r['runs_per_s_per_worker']:.2f} | "
                   f"{r['runs_per_busy_s']:.2f} | {1000 * r['cpu_s_per_run']:.2f} | {r['load_before']} | {r['load_after']} |")
    out.append("")
    for e in ("native", "fmu", "fmu-native"):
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
    if data.get("side_by_side"):
        out += side_section(data["side_by_side"])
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
    ap.add_argument("--fmu-native", type=int, nargs=2, default=[1000, 1000], metavar=("N1", "N2"),
                    help="Rust FMU engine runs on 1 and on 2 workers")
    ap.add_argument("--side", type=int, nargs=2, default=[1000, 3], metavar=("N", "PAIRS"),
                    help="native and fmu-native side by side: runs and pairs")
    ap.add_argument("--only-rust", action="store_true",
                    help="measure only fmu-native and the side-by-side pairs (keep the saved rows of the others)")
    a = ap.parse_args()
    if not a.section:
        res = []
        kept = None
        if a.only_rust and os.path.exists(JSON):
            with open(JSON) as f:
                old = json.load(f)
            res = [r for r in old["results"] if r["engine"] != "fmu-native"]
            kept = {"commit": old.get("kept", old)["commit"], "date": old.get("kept", old)["date"]}
        plan = [("fmu-native", a.fmu_native)] if a.only_rust else [
            ("native", a.native), ("fmu", a.fmu), ("fmu-native", a.fmu_native)]
        with tempfile.TemporaryDirectory() as tmp:
            for engine, (n1, n2) in plan:
                res.append(measure(engine, n1, 1, tmp))
                res.append(measure(engine, n2, 2, tmp))
            pairs = side_by_side(a.side[0], a.side[1], tmp)
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                                cwd=ROOT).stdout.strip()
        data = {"commit": commit, "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                "cpus": os.cpu_count(), "results": res, "side_by_side": pairs}
        if kept:
            data["kept"] = kept
        os.makedirs(os.path.dirname(JSON), exist_ok=True)
        with open(JSON, "w") as f:
            json.dump(data, f, indent=1)
    with open(JSON) as f:
        write_section(json.load(f))
    print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
