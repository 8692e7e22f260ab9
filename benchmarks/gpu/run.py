"""The body of ``benchmarks/gpu/run.sh`` (its header says what it runs): one process with a
wall-clock budget, writing results.json and summary.md into the output directory after every
part, so that a part cut short still leaves the others' numbers."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

OUT = Path(sys.argv[1] if len(sys.argv) > 1 else "benchmarks/results/gpu")
ROOT = Path(__file__).resolve().parents[2]
T0 = time.perf_counter()
BUDGET = float(os.environ.get("LESPH_GPU_BUDGET_S", 470))

from lesph.backends import cuda  # noqa: E402

SIM = cuda.simulator()
if SIM:        # the fewest timed steps lesph bench allows (a dry run checks the lines, not speed)
    os.environ.setdefault("LESPH_BENCH_PARTICLE_STEPS", "1")
# (dim, L/dx) of the ql_delta_les benchmark, the CPU comparison case, the decaying-turbulence
# run; tiny on the simulator (a dry run of the script's every line)
BENCH = [(2, 24), (2, 32), (3, 14), (3, 16)] if SIM else [(2, 600), (2, 1200), (3, 64), (3, 128)]
CPU_CASE = (2, 32) if SIM else (2, 600)
DECAY = {"L_dx": 32, "t_end": 0.02} if SIM else {"L_dx": 600, "t_end": 2.0}

results: dict = {"script": "benchmarks/gpu/run.sh", "simulator": SIM,
                 "started": time.strftime("%Y-%m-%d %H:%M:%S %Z"), "budget_s": BUDGET,
                 "parts": {}}


def elapsed() -> float:
    return time.perf_counter() - T0


def left() -> float:
    return BUDGET - elapsed()


def log(msg: str) -> None:
    print(f"[{elapsed():6.1f} s] {msg}", flush=True)


def save() -> None:
    results["elapsed_s"] = elapsed()
    for name, text in (("results.json", json.dumps(results, indent=2, default=str) + "\n"),
                       ("summary.md", summary())):
        tmp = OUT / f".{name}.tmp"
        tmp.write_text(text)
        tmp.replace(OUT / name)


def run_part(name: str, f) -> None:
    t = time.perf_counter()
    log(f"{name} ...")
    try:
        results["parts"][name] = f() | {"ok": True}
    except Exception as e:                      # a failing part must not lose the others
        import traceback
        results["parts"][name] = {"ok": False, "error": f"{type(e).__name__}: {e}",
                                  "traceback": traceback.format_exc()[-3000:]}
        log(f"{name} FAILED: {type(e).__name__}: {e}")
    results["parts"][name]["wall_s"] = time.perf_counter() - t
    save()


# ------------------------------------------------------------------------------------ parts
def device() -> dict:
    ok, why = cuda.device_status()
    if not ok:
        raise RuntimeError(why)
    smi = ""
    try:
        smi = subprocess.run(["nvidia-smi", "--query-gpu=name,memory.total,driver_version,"
                              "clocks.max.sm", "--format=csv,noheader"], capture_output=True,
                             text=True, timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    import numba
    return {"device": why, "nvidia_smi": smi, "numba": numba.__version__,
            "python": sys.version.split()[0]}


# the checks worth most, first (by node id, pytest runs them in this order): the two that need
# no CPU compile (two runs bitwise, a bitwise restart), the 100-step ql_delta_les run against
# the CPU, the one-RHS checks of ql_delta_les in 2D and 3D, then the sort and the reductions;
# every other check of the file after these, in file order
CHECKS_FIRST = ("test_two_runs_are_bitwise_identical", "test_restart_is_bitwise",
                "test_run_equals_cpu[ql_delta_les-2]",
                "test_one_rhs_equals_cpu_and_dense_reference[ql_delta_les-2]",
                "test_one_rhs_equals_cpu_and_dense_reference[ql_delta_les-3]",
                "test_cell_sort_and_table_equal_the_cpu[2]",
                "test_cell_sort_and_table_equal_the_cpu[3]", "test_reductions")
CHECKS_FILE = "tests/backends/cuda_checks.py"


def ordered_checks(env) -> list[str]:
    """The node ids of CHECKS_FILE, CHECKS_FIRST first (those that exist), then the rest."""
    r = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p",
                        "no:cacheprovider", "-o", "addopts=-m 'not slow'", CHECKS_FILE],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    ids = [x.strip() for x in r.stdout.splitlines() if x.startswith(CHECKS_FILE + "::")]
    first = [f"{CHECKS_FILE}::{t}" for t in CHECKS_FIRST if f"{CHECKS_FILE}::{t}" in ids]
    return first + [t for t in ids if t not in first]


def checks() -> dict:
    """The CUDA checks in one pytest process, most valuable first, cut at a time limit; what
    ran is reported whether or not the limit cut it (per-check outcomes from the -v lines,
    the parity rows from parity.jsonl)."""
    report = OUT / "parity.jsonl"
    report.unlink(missing_ok=True)
    env = dict(os.environ, LESPH_CUDA_REPORT=str(report))
    if not SIM:
        env["LESPH_CUDA_CHECKS"] = "gpu"
    t = time.perf_counter()
    ids = ordered_checks(env)
    limit = max(60.0, min(300.0, left() - 150))
    timed_out = False
    with open(OUT / "checks.log", "w") as logf:
        # one process (the GPU is one device), not the suite's workers
        proc = subprocess.Popen([sys.executable, "-m", "pytest", "-v", "-p",
                                 "no:cacheprovider", "-o", "addopts=-m 'not slow'", *ids],
                                cwd=ROOT, env=env, stdout=logf, stderr=subprocess.STDOUT,
                                start_new_session=True)
        try:
            rc = proc.wait(timeout=limit)
        except subprocess.TimeoutExpired:
            timed_out = True
            os.killpg(proc.pid, 9)
            rc = proc.wait()
    text = (OUT / "checks.log").read_text(errors="replace")
    outcome = {}
    for line in text.splitlines():
        for word in ("PASSED", "FAILED", "ERROR", "SKIPPED"):
            if line.startswith(CHECKS_FILE + "::") and f" {word}" in line:
                outcome[line.split(" ", 1)[0][len(CHECKS_FILE) + 2:]] = word
    worst: dict = {}
    for row in (json.loads(x) for x in report.read_text().splitlines() if x.strip()) \
            if report.exists() else ():
        if "rel" in row:
            k = f"{row['check']} | {row['scheme']} {row['dim']}D N={row['N']}"
            if row["rel"] >= worst.get(k, {"rel": -1.0})["rel"]:
                worst[k] = {"rel": row["rel"], "output": row["output"]}
        else:
            worst[f"{row['check']} | {row.get('scheme', '')} {row['dim']}D"] = {
                k: v for k, v in row.items() if k not in ("check", "scheme", "dim")}
    lines = text.strip().splitlines()
    n_pass = sum(v == "PASSED" for v in outcome.values())
    return {"returncode": rc, "timed_out": timed_out, "limit_s": limit,
            "passed": rc == 0 and not timed_out, "checks": len(ids),
            "ran": len(outcome), "n_passed": n_pass, "outcome": outcome,
            "last_line": (f"cut at {limit:.0f} s: {n_pass} of {len(ids)} checks passed, "
                          f"{len(outcome) - n_pass} failed" if timed_out
                          else lines[-1] if lines else ""),
            "process_wall_s": time.perf_counter() - t, "worst": worst}


def bench() -> dict:
    from lesph import bench as B
    points = []
    for dim, L_dx in BENCH:
        if elapsed() > 0.4 * BUDGET:              # the checks and the run need the rest
            points.append({"dim": dim, "L_dx": L_dx, "skipped": "out of time"})
            continue
        r = B.measure("ql_delta_les", L_dx, 1, 3, dim, backend="cuda")
        r["ns_per_particle_rhs"] = 1e3 * r["us_per_particle_rhs"]
        r["ns_per_particle_step"] = 1e3 * r["us_per_particle_step"]
        log(f"  {dim}D L/dx={L_dx} N={r['N']}: {r['ns_per_particle_rhs']:.2f} ns/particle/RHS, "
            f"{r['ns_per_particle_step']:.2f} ns/particle/step, "
            f"{r['peak_bytes_per_particle']:.0f} B/particle, warm-up {r['warm_up_compile_s']:.1f} s")
        points.append(r)
        save_partial("bench", {"points": points})
    return {"points": points}


def cpu_ratio() -> dict:
    """GPU step against CPU step on the same case (CPU_CASE), 1 thread and all cores."""
    import numba

    from lesph import bench as B
    dim, L_dx = CPU_CASE
    gpu = next((p for p in results["parts"].get("bench", {}).get("points", [])
                if p.get("dim") == dim and p.get("L_dx") == L_dx and "N" in p), None)
    out = {"case": {"dim": dim, "L_dx": L_dx}, "cpu": []}
    for thr in (numba.config.NUMBA_NUM_THREADS, 1):
        if left() < 80:
            out["cpu"].append({"threads": thr, "skipped": "out of time"})
            continue
        r = B.measure("ql_delta_les", L_dx, thr, 1, dim, backend="cpu")
        out["cpu"].append(r)
        if gpu:
            out[f"cpu_step_over_gpu_step_{r['threads']}_threads"] = (
                r["us_per_particle_step"] / gpu["us_per_particle_step"])
        log(f"  CPU {r['threads']} threads: {r['us_per_particle_step']:.3f} us/particle/step")
        save_partial("cpu_ratio", out)
    return out


def decaying() -> dict:
    import numba
    import numpy as np

    from lesph.packing import cache_path
    from lesph.runconfig import resolve
    from lesph.simulation import Simulation
    if not SIM and not cache_path(DECAY["L_dx"]).exists():
        # packing 600^2 here would take the GPU's minutes on the CPU: it travels with the tree
        return {"skipped": f"no packing of {DECAY['L_dx']}^2 at {cache_path(DECAY['L_dx'])} "
                           f"(bash benchmarks/gpu/prepare.sh makes it)"}
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)    # cpu_ratio left it at 1
    p = resolve({"case": "decaying_turbulence", "decaying_turbulence":
                 {"L_dx": DECAY["L_dx"], "Re": 1e4}, "numerics": {"backend": "cuda"},
                 "time": {"t_end": DECAY["t_end"]}})
    t = time.perf_counter()
    sim = Simulation(p)
    sim.initialise()
    sim.record()
    init_s = time.perf_counter() - t
    t_end = p["time"]["t_end"]
    t0, last_log, steps0 = time.perf_counter(), time.perf_counter(), sim.step_count
    while sim.t < t_end * (1 - 1e-12) and left() > 20:
        sim.step()
        if sim.step_count % 100 == 0:
            sim.record()
        if time.perf_counter() - last_log > 20:
            last_log = time.perf_counter()
            rate = (sim.step_count - steps0) / (last_log - t0)
            log(f"  t = {sim.t:.4f}, {sim.step_count} steps, {rate:.1f} steps/s")
            save_partial("decaying", {"L_dx": DECAY["L_dx"], "N": sim.state.n, "t": sim.t,
                                      "steps": sim.step_count - steps0, "init_s": init_s,
                                      "steps_per_s": rate})
    sim.backend.synchronize()
    wall = time.perf_counter() - t0
    sim.record()
    cols = sim.series_columns()
    with open(OUT / "decaying_turbulence.csv", "w") as f:
        f.write(",".join(cols) + "\n")
        for row in sim.series:
            f.write(",".join(str(v) for v in row) + "\n")
    last = dict(zip(cols, sim.series[-1]))
    steps = sim.step_count - steps0
    return {"L_dx": DECAY["L_dx"], "N": sim.state.n, "Re": 1e4, "t_end": t_end, "t": sim.t,
            "steps": steps, "wall_s": wall, "init_s": init_s,
            "steps_per_s": steps / wall if wall > 0 else float("nan"),
            "ns_per_particle_step": 1e9 * wall / max(steps, 1) / sim.state.n,
            "reached_t_end": bool(sim.t >= t_end * (1 - 1e-12)),
            "E_K": last["E_K"], "u_max": last["u_max"],
            "E_residual_over_E_K": float(np.float64(last["E_residual"]) / last["E_K"]),
            "neighbour_builds": sim.nlist.builds}


def save_partial(name: str, value: dict) -> None:
    results["parts"][name] = value | {"ok": None, "partial": True}
    save()


# ------------------------------------------------------------------------------------ summary
def summary() -> str:
    P = results["parts"]
    s = [f"# lesph on the GPU ({'simulator dry run' if SIM else 'real device'})", "",
         f"Started {results['started']}, {results.get('elapsed_s', 0):.0f} s of "
         f"{BUDGET:.0f} s; `bash benchmarks/gpu/run.sh`.", ""]
    d = P.get("device", {})
    s += [f"Device: {d.get('device', '?')} {d.get('nvidia_smi', '')}", ""]
    c = P.get("checks")
    if c:
        s += ["## Checks (tests/backends/cuda_checks.py)", "",
              f"{'PASSED' if c.get('passed') else 'FAILED'}: {c.get('last_line', c.get('error'))}"
              f" ({c.get('wall_s', 0):.0f} s; {c.get('ran', '?')} of {c.get('checks', '?')} "
              f"checks ran, limit {c.get('limit_s', 0):.0f} s)", ""]
        s += [f"- {k}: {v}" for k, v in c.get("outcome", {}).items()]
        s += ["", "| check | worst |", "|---|---|"]
        for k, v in c.get("worst", {}).items():
            s.append(f"| {k} | {v.get('rel', '') if 'rel' in v else v} "
                     f"{'(' + v['output'] + ')' if 'output' in v else ''} |")
        s.append("")
    b = P.get("bench")
    if b:
        s += ["## ql_delta_les, float64", "",
              "| dim | L/dx | N | ns/particle/RHS | ns/particle/step | neighbour ns/particle/step "
              "| GPU B/particle | warm-up (compile) s |", "|---|---|---|---|---|---|---|---|"]
        for r in b.get("points", []):
            if "N" not in r:
                s.append(f"| {r['dim']} | {r['L_dx']} | skipped: {r.get('skipped')} | | | | | |")
                continue
            s.append(f"| {r['dim']} | {r['L_dx']} | {r['N']} | {r['ns_per_particle_rhs']:.2f} | "
                     f"{r['ns_per_particle_step']:.2f} | "
                     f"{1e3 * r['us_per_particle_neighbours_per_step']:.2f} | "
                     f"{r['peak_bytes_per_particle']:.0f} | {r['warm_up_compile_s']:.1f} |")
        s.append("")
        for r in b.get("points", []):
            if "N" in r:
                st = ", ".join(f"{k} {1e3 * v:.2f}" for k, v in
                               r["stage_us_per_particle_per_step"].items())
                s.append(f"- {r['dim']}D N={r['N']} stages (ns/particle/step): {st}")
        s.append("")
    cr = P.get("cpu_ratio")
    if cr:
        s += ["## GPU against CPU (same case)", ""]
        for r in cr.get("cpu", []):
            if "N" in r:
                s.append(f"- CPU {r['threads']} threads: {r['us_per_particle_step']:.3f} "
                         f"us/particle/step")
        s += [f"- {k}: {v:.3g}" for k, v in cr.items() if k.startswith("cpu_step_over")] + [""]
    dt = P.get("decaying")
    if dt:
        s += ["## decaying_turbulence", ""]
        if dt.get("ok") is False:
            s.append(f"failed: {dt.get('error')}")
        elif "skipped" in dt:
            s.append(f"skipped: {dt['skipped']}")
        else:
            s.append(f"L/dx = {dt.get('L_dx')}, N = {dt.get('N')}, Re = 1e4: t = "
                     f"{dt.get('t', 0):.4f} of {dt.get('t_end')} in {dt.get('steps')} steps, "
                     f"{dt.get('wall_s', 0):.1f} s ({dt.get('steps_per_s', 0):.1f} steps/s, "
                     f"{dt.get('ns_per_particle_step', 0):.2f} ns/particle/step); E_K = "
                     f"{dt.get('E_K')}, budget residual / E_K = {dt.get('E_residual_over_E_K')}")
        s.append("")
    for name, v in P.items():
        if v.get("ok") is False:
            s += [f"**{name} failed**: {v.get('error')}", ""]
    return "\n".join(s) + "\n"


def main() -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    log(f"lesph GPU script, output in {OUT}, budget {BUDGET:.0f} s"
        + (" (numba-cuda simulator: dry run at tiny sizes)" if SIM else ""))
    run_part("device", device)
    if not results["parts"]["device"]["ok"]:
        print(f"lesph: error: no GPU: {results['parts']['device']['error']}", file=sys.stderr)
        return 2
    # the benchmark first: its warm-up measures the cold compile (the checks then load the
    # kernels from the disk cache)
    run_part("bench", bench)
    run_part("checks", checks)
    run_part("cpu_ratio", cpu_ratio)
    run_part("decaying", decaying)
    # a part is good when it ran and, for the checks, every check passed within the cut
    good = {k: bool(v.get("ok")) and v.get("passed", True) is not False
            for k, v in results["parts"].items()}
    word = {k: "ok" if g else "cut or failed" if results["parts"][k].get("ok") else "FAILED"
            for k, g in good.items()}
    log("done; " + ", ".join(f"{k}: {w}" for k, w in word.items()))
    return 0 if all(good.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
