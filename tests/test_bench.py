import json
import subprocess
import sys

import pytest


def test_bench_command_writes_json(tmp_path):
    out = tmp_path / "b.json"
    r = subprocess.run([sys.executable, "-m", "lesph", "bench", "--sizes", "24", "--threads", "1",
                        "--repeats", "1", "--json", str(out)], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    (res,) = doc["results"]
    assert res["N"] == 576 and res["threads"] == 1
    for k in ("us_per_particle_rhs", "us_per_particle_step", "neighbour_share_of_step",
              "peak_bytes_per_particle"):
        assert res[k] > 0, k
    assert res["us_per_particle_step"] > res["us_per_particle_rhs"]   # a step holds 4 RHS
    assert "576" in r.stdout
    # the stage breakdown accounts for the whole step: every kernel of the scheme is timed
    st = res["stage_us_per_particle_per_step"]
    assert {"neighbours.sort_reorder", "neighbours.build", "neighbours.displacement",
            "base.eos", "operators.density_gradient", "schemes.rates", "integrators.update",
            "domain.wrap", "other"} <= set(st), st
    assert abs(sum(st.values()) - res["us_per_particle_step"]) < 1e-9 * res["us_per_particle_step"]
    assert all(v >= 0 for k, v in st.items() if k != "other"), st
    kernels = sum(v for k, v in st.items()
                  if not k.startswith("neighbours.") and k != "other")
    assert 0.5 * res["us_per_particle_step"] < kernels < res["us_per_particle_step"]
    assert (tmp_path / "b.png").stat().st_size > 10_000          # the cost-per-particle plot


@pytest.mark.slow
def test_bench_3d_and_several_schemes(tmp_path):
    out = tmp_path / "b3.json"
    r = subprocess.run([sys.executable, "-m", "lesph", "bench", "--dim", "3", "--scheme",
                        "ql_delta_les,sps", "--sizes", "16", "--threads", "1", "--repeats", "1",
                        "--json", str(out), "--plot", str(tmp_path / "p.png")],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    doc = json.loads(out.read_text())
    assert [(x["scheme"], x["dim"], x["N"]) for x in doc["results"]] == \
        [("ql_delta_les", 3, 4096), ("sps", 3, 4096)]
    assert (tmp_path / "p.png").exists()


def test_bench_rejects_bad_sizes(tmp_path):
    r = subprocess.run([sys.executable, "-m", "lesph", "bench", "--sizes", "8"],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2 and "lesph: error: --sizes" in r.stderr


def test_bench_rejects_unknown_scheme(tmp_path):
    r = subprocess.run([sys.executable, "-m", "lesph", "bench", "--scheme", "delta_sph,nope"],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2 and "unknown scheme 'nope'" in r.stderr
    assert not (tmp_path / "bench.json").exists()


def test_bench_times_a_checkpointed_state_without_touching_its_run(tmp_path):
    run = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "lesph", "run", "taylor_green", "--quiet",
                        "--set", "taylor_green.L_dx=24", "--set", "taylor_green.start=lattice",
                        "--set", "time.t_end=0.05", "--out", str(run)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    before = {p: p.read_bytes() for p in run.rglob("*") if p.is_file()}
    out = tmp_path / "s.json"
    r = subprocess.run([sys.executable, "-m", "lesph", "bench", "--state", str(run),
                        "--scheme", "delta_sph", "--threads", "1", "--repeats", "1",
                        "--json", str(out)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    (res,) = json.loads(out.read_text())["results"]
    assert res["N"] == 576 and res["state"]["case"] == "taylor_green"
    assert abs(res["state"]["t"] - 0.05) < 1e-12          # the last checkpoint's time
    assert res["us_per_particle_step"] > res["us_per_particle_rhs"] > 0
    assert {p: p.read_bytes() for p in run.rglob("*") if p.is_file()} == before


def test_bench_state_must_be_a_run_with_a_checkpoint(tmp_path):
    (tmp_path / "empty").mkdir()
    r = subprocess.run([sys.executable, "-m", "lesph", "bench", "--state",
                        str(tmp_path / "empty")], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2 and "--state" in r.stderr and "params.toml" in r.stderr
