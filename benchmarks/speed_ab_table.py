"""The before/after table of ``benchmarks/speed_ab.sh``: medians over the rounds of each side,
per (scheme, dim, N, threads), and the new/old ratio of the medians; then the per-step stage
breakdown (µs per particle per step) of each side at one thread.

    python benchmarks/speed_ab_table.py benchmarks/results/speed_ab
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path
from statistics import median


def load(folder: Path) -> dict:
    """{side: {(scheme, dim, N, threads): [result, ...]}} from old_*.json and new_*.json."""
    out = {"old": defaultdict(list), "new": defaultdict(list)}
    for side in out:
        for f in sorted(folder.glob(f"{side}_*.json")):
            for r in json.loads(f.read_text())["results"]:
                out[side][(r["scheme"], r["dim"], r["N"], r["threads"])].append(r)
    return out


def table(data: dict) -> str:
    rows = ["| scheme | dim | N | threads | rounds | RHS µs·core/particle old → new | ratio "
            "| step µs·core/particle old → new | ratio | memory B/particle old → new |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for key in sorted(data["new"]):
        if key not in data["old"]:
            continue
        o, n = data["old"][key], data["new"][key]
        m = {s: {f: median(r[f] for r in rs) for f in
                 ("core_us_per_particle_rhs", "core_us_per_particle_step",
                  "peak_bytes_per_particle")} for s, rs in (("old", o), ("new", n))}
        rhs = m["new"]["core_us_per_particle_rhs"] / m["old"]["core_us_per_particle_rhs"]
        step = m["new"]["core_us_per_particle_step"] / m["old"]["core_us_per_particle_step"]
        rows.append(
            f"| {key[0]} | {key[1]}D | {key[2]} | {key[3]} | {len(o)}/{len(n)} "
            f"| {m['old']['core_us_per_particle_rhs']:.3f} → {m['new']['core_us_per_particle_rhs']:.3f} "
            f"| **{rhs:.2f}** "
            f"| {m['old']['core_us_per_particle_step']:.2f} → {m['new']['core_us_per_particle_step']:.2f} "
            f"| **{step:.2f}** "
            f"| {m['old']['peak_bytes_per_particle']:.0f} → {m['new']['peak_bytes_per_particle']:.0f} |")
    return "\n".join(rows)


def stages(data: dict) -> str:
    rows = []
    for key in sorted(data["new"]):
        if key not in data["old"] or key[3] != 1:
            continue
        names = sorted({k for s in ("old", "new") for r in data[s][key]
                        for k in r["stage_us_per_particle_per_step"]})
        parts = []
        for k in names:
            v = {s: median(r["stage_us_per_particle_per_step"].get(k, 0.0) for r in data[s][key])
                 for s in ("old", "new")}
            if max(v.values()) >= 0.05:
                parts.append(f"{k.rsplit('.', 1)[-1]} {v['old']:.2f} → {v['new']:.2f}")
        rows.append(f"* {key[0]} {key[1]}D N = {key[2]}, 1 thread: " + ", ".join(parts))
    return "\n".join(rows)


def speedup(data: dict) -> str:
    rows = []
    for side in ("old", "new"):
        for key in sorted(data[side]):
            if key[3] != 1 or (key[:3] + (2,)) not in data[side]:
                continue
            t1 = median(r["us_per_particle_step"] for r in data[side][key])
            t2 = median(r["us_per_particle_step"] for r in data[side][key[:3] + (2,)])
            rows.append(f"* {side}: {key[0]} {key[1]}D N = {key[2]}: 2 threads against 1, "
                        f"step {t1 / t2:.2f}×")
    return "\n".join(rows)


if __name__ == "__main__":
    d = load(Path(sys.argv[1]))
    print(table(d))
    print()
    print(stages(d))
    print()
    print(speedup(d))
