#!/usr/bin/env python3
"""The reference row of the paper's Table 2 and its Fig. 6 (the distribution of the maximum
contact force F_max), from Python: the reference particle generated as the paper's, its impact
ensemble in the paper's scene, the perfect sphere beside it.

Usage (from the repository, after tools/test or tools/quickstart):
    PYTHONPATH=build/python /usr/bin/python3 tools/examples/study.py [--impacts 10000] [--seed 1]
        [--figure fig6.png] [--threads 0]
Units: N, µs. The same seed gives the same numbers at any thread count.
"""
import argparse
import csv
import os
import sys

import numpy as np

import qsphere

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(ROOT, "data")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--impacts", type=int, default=10000, help="impacts (the paper: 10000)")
    ap.add_argument("--seed", type=int, default=1, help="orientation seed")
    ap.add_argument("--figure", default="fig6.png", help="F_max histogram (PNG); empty: none")
    ap.add_argument("--threads", type=int, default=0, help="0: all cores")
    a = ap.parse_args()

    # The reference particle: N = 300 subspheres of radius 0.2 R on a Fibonacci grid, sunk by up to
    # 0.05 R (the same bytes as data/particles/reference.json).
    reference = qsphere.generate_regular(n=300, radius=0.2, depth=0.05, seed=1)
    profile = qsphere.profile(reference, exact=True)
    print(f"reference: N = {len(reference)}, z_mean = {profile['solid_angle']['z_mean']:.5f} R, "
          f"z_max = {profile['z_max']:.5f} R (exact)")

    scene = qsphere.Scene.load(os.path.join(DATA, "scenes", "paper.toml"))
    done = [-1]

    def progress(f):  # a bar on stderr, as the CLI draws
        step = int(40 * f)
        if step != done[0] and sys.stderr.isatty():
            done[0] = step
            print(f"\rimpacts [{'#' * step}{' ' * (40 - step)}]", end="" if f < 1 else "\n", file=sys.stderr)

    columns, summary = qsphere.impacts(scene, particle=reference, impacts=a.impacts, seed=a.seed, threads=a.threads,
                                       progress=progress)
    sphere_columns, _ = qsphere.impacts(qsphere.Scene.load(os.path.join(DATA, "scenes", "sphere.toml")), impacts=1)

    with open(os.path.join(DATA, "paper", "table2.csv")) as f:
        paper = {row["sample"]: row for row in csv.DictReader(f)}["reference"]
    st = summary["statistics"]
    f_mean, f_ci = st["f_max"]["mean"], st["f_max"]["ci95"]
    t_mean, t_ci = 1e6 * st["t_contact"]["mean"], 1e6 * st["t_contact"]["ci95"]
    print(f"\nTable 2, reference row ({summary['count']} impacts, seed {summary['seed']}, "
          f"{summary['run']['impacts_per_s']:.0f} impacts/s on {summary['run']['threads']} threads)")
    print("| sample | N | F_max (N) ours | paper | T_c (µs) ours | paper |")
    print("|---|---:|---:|---:|---:|---:|")
    print(f"| reference | {len(reference)} | {f_mean:.2f} ± {f_ci:.2f} | {paper['f_max_N']} | "
          f"{t_mean:.2f} ± {t_ci:.2f} | {paper['t_contact_us']} |")
    print(f"| sphere | 1 | {sphere_columns['f_max'][0]:.2f} | – | {1e6 * sphere_columns['t_contact'][0]:.2f} | – |")
    multi = np.mean(columns["contacts_max"] >= 2)
    print(f"multiple contacts in {100 * multi:.1f} % of the impacts; at most {columns['contacts_max'].max()} at once")

    if a.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 4))
        f, f_sphere = columns["f_max"], sphere_columns["f_max"][0]
        edges = np.linspace(0.95 * min(f.min(), f_sphere), 1.05 * max(f.max(), f_sphere), 41)
        counts, _ = np.histogram(f, bins=edges)
        ax.bar(edges[:-1], counts / counts.sum(), width=np.diff(edges), align="edge", label="reference (N = 300)")
        ax.axvline(f_sphere, color="k", ls="--", label="sphere (p = 1)")
        ax.set_xlabel("F_max (N)")
        ax.set_ylabel("probability")
        ax.set_title(f"Fig. 6: maximum contact force, {summary['count']} impacts")
        ax.legend()
        fig.tight_layout()
        fig.savefig(a.figure, dpi=120)
        print(f"wrote {a.figure}")


if __name__ == "__main__":
    main()
