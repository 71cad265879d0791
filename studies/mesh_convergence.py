"""Mesh-convergence study of the default wings: frequencies and mass vs mesh size.

    python studies/mesh_convergence.py [--out DIR]

Writes mesh_convergence.csv (one row per design and mesh size) and prints where.
"""
import argparse
import json
from pathlib import Path

from orni_exudyn import load_design, reduce_wing
from orni_exudyn.io.results import write_rows_csv

SIZES = {"main_wing": [0.009, 0.006, 0.004, 0.003], "tail_wing": [0.01, 0.0065, 0.004, 0.003]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="results/studies")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for name, sizes in SIZES.items():
        d0 = load_design(name)
        for h in sizes:
            rw = reduce_wing(d0.with_overrides(mesh={"size": h}), use_cache=False)
            f = rw.frequencies_hz
            rows.append({"design": name, "mesh_size_m": h, "n_nodes": rw.n_nodes,
                         "n_elements": rw.mesh.n_elements, "mass_g": rw.mass * 1e3,
                         **{f"f{i + 1}_hz": round(float(f[i]), 3) for i in range(min(6, len(f)))}})
            print(json.dumps(rows[-1]))
    p = write_rows_csv(out / "mesh_convergence.csv", rows, "orni-exudyn mesh convergence")
    print(f"wrote {p}")


if __name__ == "__main__":
    main()
