"""Uncertainty campaigns: both engines on 2 dask workers, the Parquet file,
resume and a killed worker, recorded failures, rejected campaign files."""
import os
import signal
import textwrap

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from conftest import ROOT
from eha_fmu.campaign.engines import METRICS
from eha_fmu.campaign.run import run_campaign
from eha_fmu.campaign.spec import Campaign, CampaignError

CI16 = os.path.join(ROOT, "scenarios", "campaigns", "ci_16.toml")
DEFAULT = os.path.join(ROOT, "scenarios", "default.toml")


@pytest.fixture(scope="module")
def client():
    from eha_fmu.campaign.run import client_for
    c, cluster = client_for(workers=2)
    c.wait_for_workers(2, timeout=120)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def ci16():
    return Campaign(CI16)


@pytest.fixture(scope="module")
def native16(client, ci16, tmp_path_factory):
    out = tmp_path_factory.mktemp("native16")
    s = run_campaign(ci16, str(out), engine="native", client=client, progress=False)
    return s, pq.read_table(s["path"])


def write(tmp_path, text, name="c.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text).replace("BASE", DEFAULT))
    return str(p)


def test_ci16_design(ci16):
    assert len(ci16.runs) == 16
    # the corners of b x a2 x a3 at 0.8 and 1.2 of the thesis values, twice
    b = sorted({r["plant"]["b"] for r in ci16.runs})
    assert b == [0.8 * 13.1, 1.2 * 13.1]
    assert sorted({r["plant"]["a3"] for r in ci16.runs}) == [1.2 * -71.0, 0.8 * -71.0]
    # a varied coefficient selects the custom set with the others at nominal
    assert all(r["plant"]["param_set"] == 0 and r["plant"]["a11"] == 2100.0 for r in ci16.runs)
    assert [r["master"] for r in ci16.runs] == ["gauss-seidel"] * 8 + ["jacobi"] * 8


@pytest.mark.compat(importer="fmpy", fmu="both", fmi_version="2.0", platform="linux64",
                    check="campaign of 16 runs on 2 dask workers: FMU engine equals native engine bit for bit (Gauss-Seidel and Jacobi)")
def test_engines_agree_bit_for_bit(client, ci16, native16, fmus, tmp_path):
    _, nat = native16
    s = run_campaign(ci16, str(tmp_path), engine="fmu", client=client, progress=False)
    fmu = pq.read_table(s["path"])
    assert nat.num_rows == fmu.num_rows == 16
    assert nat.column("status").to_pylist() == ["ok"] * 16 == fmu.column("status").to_pylist()
    for m in METRICS:
        a, b = nat.column(m).to_pylist(), fmu.column(m).to_pylist()
        assert a == b, m  # same doubles, not merely close
    # the master order matters: Jacobi's one-step delay changes the numbers
    e = nat.column("tracking_rms_pos").to_pylist()
    assert e[:8] != e[8:]


def test_parquet_schema(native16, ci16):
    s, t = native16
    names = t.schema.names
    for col in ["run_id", "batch_id", "point", "engine", "master", "plant.b", "plant.a2", "plant.a3",
                "status", "message", "samples", *METRICS]:
        assert col in names, col
    assert t.schema.field("plant.b").type == pa.float64()
    assert t.schema.field("run_id").type == pa.int64()
    assert t.schema.field("converge_steps_pos").type == pa.int64()
    assert sorted(t.column("run_id").to_pylist()) == list(range(16))
    assert t.column("samples").to_pylist() == [2000] * 16
    md = t.schema.metadata
    assert md[b"campaign"] == b"ci_16" and md[b"digest"] == ci16.digest().encode()
    # the parameter columns hold the values the runs used
    runs = {r["run_id"]: r for r in ci16.runs}
    for rid, b in zip(t.column("run_id").to_pylist(), t.column("plant.b").to_pylist()):
        assert runs[rid]["plant"]["b"] == b


def _same_rows(t, ref):
    t, ref = t.sort_by("run_id"), ref.sort_by("run_id")
    assert t.column("run_id").to_pylist() == list(range(ref.num_rows))  # none lost, none twice
    for m in ["status", *METRICS]:
        assert t.column(m).to_pylist() == ref.column(m).to_pylist(), m


def test_resume_after_interruption(client, ci16, native16, tmp_path):
    _, ref = native16

    class Stop(Exception):
        pass

    def stop_after_3(_client, summary):
        if summary["executed_batches"] == 3:
            raise Stop

    with pytest.raises(Stop):
        run_campaign(ci16, str(tmp_path), engine="native", client=client, batch_size=2, progress=False,
                     on_batch=stop_after_3)
    partial = pq.read_table(tmp_path / "results.parquet")
    assert partial.num_rows == 6 and len(set(partial.column("batch_id").to_pylist())) == 3
    s = run_campaign(ci16, str(tmp_path), engine="native", client=client, progress=False)
    assert s["skipped_batches"] == 3 and s["executed_batches"] == 5 and s["batch_size"] == 2
    _same_rows(pq.read_table(tmp_path / "results.parquet"), ref)
    # a different campaign cannot resume into this file
    other = Campaign(write(tmp_path, open(CI16).read().replace("../default.toml", "BASE")
                           .replace("stop_time = 2.0", "stop_time = 1.0"), "other.toml"))
    with pytest.raises(SystemExit, match="different campaign"):
        run_campaign(other, str(tmp_path), engine="native", client=client, progress=False)


def test_killed_worker_loses_nothing(client, ci16, native16, tmp_path):
    _, ref = native16
    killed = []

    def kill_one(c, summary):
        if not killed:
            pids = c.run(os.getpid)  # {worker address: pid}
            pid = sorted(pids.values())[0]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    # batches of one run of 2 s: the kill lands while most batches are queued or running
    s = run_campaign(ci16, str(tmp_path), engine="native", client=client, batch_size=1, progress=False,
                     on_batch=kill_one)
    assert killed and s["executed_batches"] == 16
    t = pq.read_table(tmp_path / "results.parquet")
    _same_rows(t, ref)
    # the nanny restarted the killed worker: the cluster is whole again
    client.wait_for_workers(2, timeout=120)
    assert killed[0] not in client.run(os.getpid).values()


def test_diverging_and_refused_runs_are_recorded(client, tmp_path, fmus):
    # PID with a huge negative gain and no pump limit diverges; SMC with Kc > 2 psi_c is refused
    # at initialisation (1 - Kc/psi_c outside (-1, 1)) although each bound alone is accepted
    path = write(tmp_path, """
        name = "failures"
        base = "BASE"
        stop_time = 0.5
        algorithms = ["smcf"]
        [uncertain]
        "controller.smc_kc" = { range = [1.0, 19.0] }
        "controller.smc_psi_c" = { range = [9.0, 10.0] }
        [design]
        plan = "corners"
        """)
    c = Campaign(path)
    div = write(tmp_path, """
        name = "diverging"
        base = "BASE"
        stop_time = 0.5
        algorithms = ["pid"]
        [fixed]
        plant = { u_max = 1e12 }
        controller = { u_max = 1e11 }
        [uncertain]
        "controller.pid_kp" = { choices = [20000.0, -1e7] }
        [design]
        plan = "corners"
        """, "div.toml")
    d = Campaign(div)
    for engine in ("native", "fmu"):
        t = pq.read_table(run_campaign(c, str(tmp_path / f"r{engine}"), engine=engine, client=client,
                                       progress=False)["path"]).to_pandas().sort_values("run_id")
        assert len(t) == 4
        bad = t[(t["controller.smc_kc"] == 19.0) & (t["controller.smc_psi_c"] == 9.0)]
        assert list(t.status) == ["ok", "ok", "refused", "ok"] and len(bad) == 1
        assert "smc_kc" in bad.message.iloc[0] or "smc_psi_c" in bad.message.iloc[0], bad.message.iloc[0]
        assert np.isnan(bad.tracking_max_pos.iloc[0])
        t = pq.read_table(run_campaign(d, str(tmp_path / f"d{engine}"), engine=engine, client=client,
                                       progress=False)["path"]).to_pandas().sort_values("run_id")
        assert list(t.status) == ["ok", "diverged"], (engine, list(t.message))
        assert t.message.iloc[1] and t.samples.iloc[1] < 500
        assert t["controller.pid_kp"].iloc[1] == -1e7


BAD = [
    ("unknown variable", '"plant.nope" = { relative = [0.8, 1.2] }', "plant.nope"),
    ("unknown section", '"valve.a2" = { relative = [0.8, 1.2] }', "valve"),
    ("outside what the FMU accepts", '"plant.u_max" = { range = [-1.0, 3000.0] }', "plant.u_max"),
    ("range on an integer", '"plant.seed" = { range = [1.0, 5.0] }', "plant.seed"),
    ("wrong type of choice", '"plant.stiction" = { choices = [1, 0] }', "plant.stiction"),
    ("empty range", '"plant.b" = { relative = [1.0, 1.0] }', "plant.b"),
    ("two kinds of range", '"plant.b" = { relative = [0.8, 1.2], range = [1.0, 2.0] }', "plant.b"),
    ("unknown range key", '"plant.b" = { relativ = [0.8, 1.2] }', "relativ"),
    ("not read by the plant model", '"plant.a2" = { relative = [0.8, 1.2] }', "plant.a2"),
    ("not read by the algorithm", '"controller.pid_kp" = { relative = [0.8, 1.2] }', "controller.pid_kp"),
    ("an output, not a parameter", '"plant.x_pos" = { range = [0.0, 1.0] }', "x_pos"),
]


@pytest.mark.parametrize("what,line,key", BAD, ids=[b[0] for b in BAD])
def test_bad_uncertain_entries_name_the_key(tmp_path, what, line, key):
    path = write(tmp_path, f"""
        base = "BASE"
        [uncertain]
        {line}
        [design]
        plan = "corners"
        """)
    with pytest.raises(CampaignError) as e:
        Campaign(path)
    assert key in str(e.value), str(e.value)


BAD_TOP = [
    ("unknown top-level key", 'bsae = "x"', "bsae"),
    ("empty design", '[design]\nplan = "lhs"\nn = 0', "design.n"),
    ("lhs without parameters", '[design]\nplan = "lhs"\nn = 8', "design"),
    ("unknown plan", '[design]\nplan = "random"', "design.plan"),
    ("no design", "", "design"),
    ("bad master", 'master = "parallel"\n[design]\nplan = "nominal"', "master"),
    ("bad algorithm", 'algorithms = ["lqr"]\n[design]\nplan = "nominal"', "algorithms"),
    ("empty cross", '[cross]\n"controller.dsmc_kc" = []\n[design]\nplan = "nominal"', "controller.dsmc_kc"),
    ("fixed value refused", '[fixed]\ncontroller = { Ts = -1.0 }\n[design]\nplan = "nominal"', "Ts"),
    ("fixed unknown", '[fixed]\nplant = { spring = 1.0 }\n[design]\nplan = "nominal"', "fixed.plant.spring"),
    ("fixed not read", '[fixed]\nplant = { a2 = 40000.0 }\n[design]\nplan = "nominal"', "fixed.plant.a2"),
    ("noise", 'noise = "loud"\n[design]\nplan = "nominal"', "noise"),
    ("sobol size", '[uncertain]\n"plant.b" = { relative = [0.8, 1.2] }\n[design]\nplan = "sobol"\nn = 10', "design.n"),
]


@pytest.mark.parametrize("what,text,key", BAD_TOP, ids=[b[0] for b in BAD_TOP])
def test_bad_campaign_files_name_the_key(tmp_path, what, text, key):
    path = write(tmp_path, 'base = "BASE"\n' + text + "\n")
    with pytest.raises(CampaignError) as e:
        Campaign(path)
    assert key in str(e.value), str(e.value)


def test_committed_campaigns_validate():
    d = os.path.join(ROOT, "scenarios", "campaigns")
    for f in sorted(os.listdir(d)):
        c = Campaign(os.path.join(d, f))
        assert c.runs, f


def test_designs(tmp_path):
    base = 'base = "BASE"\n[fixed]\nplant = { model = 2 }\n[uncertain]\n"plant.b" = { relative = [0.8, 1.2] }\n"plant.a2" = { range = [30000.0, 40000.0] }\n'
    lhs = Campaign(write(tmp_path, base + '[design]\nplan = "lhs"\nn = 20\nseed = 5\ninclude_nominal = true\n'))
    pts = np.array(lhs.points())
    assert pts.shape == (21, 2) and tuple(pts[0]) == (13.1, 39000.0)
    # Latin hypercube: each of 20 equal strata of each range holds one point
    for j, (lo, hi) in enumerate([(0.8 * 13.1, 1.2 * 13.1), (30000.0, 40000.0)]):
        strata = np.floor((pts[1:, j] - lo) / (hi - lo) * 20).astype(int)
        assert sorted(strata) == list(range(20))
    again = Campaign(write(tmp_path, base + '[design]\nplan = "lhs"\nn = 20\nseed = 5\ninclude_nominal = true\n', "b.toml"))
    assert again.points() == lhs.points() and again.digest() == lhs.digest()
    grid = Campaign(write(tmp_path, base + '[design]\nplan = "grid"\nlevels = 3\n', "g.toml"))
    assert len(grid.runs) == 9 and sorted({r["plant"]["a2"] for r in grid.runs}) == [30000.0, 35000.0, 40000.0]
    sal = Campaign(write(tmp_path, base + '[design]\nplan = "saltelli"\nn = 8\n', "s.toml"))
    assert len(sal.runs) == 8 * (2 + 2)


def test_running_scheduler_by_address(client, ci16, native16, tmp_path):
    # --scheduler tcp://HOST:PORT: a client of its own, to a scheduler started elsewhere
    addr = client.scheduler.address
    assert addr.startswith("tcp://127.0.0.1:")
    s = run_campaign(ci16, str(tmp_path), engine="native", scheduler=addr, progress=False)
    assert s["workers"] == 2
    _same_rows(pq.read_table(s["path"]), native16[1])
