import json
import subprocess
import sys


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


def test_bench_rejects_bad_sizes(tmp_path):
    r = subprocess.run([sys.executable, "-m", "lesph", "bench", "--sizes", "8"],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2 and "lesph: error: --sizes" in r.stderr
