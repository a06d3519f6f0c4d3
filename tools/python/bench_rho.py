#!/usr/bin/env python3
"""Directions per second of exact ρ: qsphere.rho() from Python on a numpy array of random
directions against the `qsphere rho` command on the same directions (text in, text out, as it is
used), and on the spherical Fibonacci lattice (directions in order, coherent rays: Embree's
fastest case) against the library's casting alone on that lattice (bench_radial_depth, Google
Benchmark). Prints a Markdown table.

Usage: PYTHONPATH=build/python /usr/bin/python3 tools/python/bench_rho.py [--directions 10000000]
       [--build build] [--particle data/particles/reference.json] [--repeat 3]
"""
import argparse
import json
import os
import subprocess
import tempfile
import time

import numpy as np

import qsphere

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def best(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--directions", type=int, default=10_000_000)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--particle", default=os.path.join(ROOT, "data", "particles", "reference.json"))
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    m = a.directions
    d = np.random.default_rng(1).normal(size=(m, 3))
    p = qsphere.Particle(a.particle)
    qsphere.rho(p, d[:1000])  # the Embree scene is built once, on first use
    t_py = best(lambda: qsphere.rho(p, d), a.repeat)
    ours = qsphere.rho(p, d)

    exe = os.path.join(a.build, "tools", "qsphere")
    with tempfile.TemporaryDirectory() as tmp:
        dirs, out = os.path.join(tmp, "dirs.txt"), os.path.join(tmp, "rho.txt")
        np.savetxt(dirs, d, fmt="%.17g")
        t_cli = best(lambda: subprocess.run([exe, "--quiet", "rho", a.particle, "--directions", dirs, "-o", out],
                                            check=True), a.repeat)
        theirs = np.loadtxt(out)
    assert np.array_equal(ours, theirs), "Python and CLI differ"

    i = np.arange(m) + 0.5  # the spherical Fibonacci lattice of DirectionSampler, in its order
    z = 1 - 2 * i / m
    phi = np.pi * (3 - np.sqrt(5)) * i
    lattice = np.stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z], axis=1)
    t_lattice = best(lambda: qsphere.rho(p, lattice), a.repeat)

    rows = [("random", "qsphere.rho() (numpy in and out)", t_py, t_py),
            ("random", "`qsphere rho` (text file in, -o file out)", t_cli, t_py),
            ("lattice", "qsphere.rho() (numpy in and out)", t_lattice, t_lattice)]
    bench = os.path.join(a.build, "tests", "bench", "bench_radial_depth")
    if os.path.exists(bench):
        r = subprocess.run([bench, "--benchmark_filter=BM_Exact/N:300/threads:2/", "--benchmark_format=json"],
                           check=True, capture_output=True, text=True)
        b = json.loads(r.stdout)["benchmarks"][0]
        rows.append(("lattice", "RayCaster::cast alone (bench_radial_depth, 2^21 directions)", m / b["items_per_second"], t_lattice))
    print(f"{m} directions, particle {os.path.basename(a.particle)} (N = {len(p)}), {os.cpu_count()} cores, best of {a.repeat}\n")
    print("| directions | path | time (s) | M directions/s | qsphere.rho() ÷ this, in directions/s |")
    print("|---|---|---:|---:|---:|")
    for kind, name, t, t_ours in rows:
        print(f"| {kind} | {name} | {t:.3f} | {m / t / 1e6:.2f} | {t / t_ours:.0%} |")


if __name__ == "__main__":
    main()
