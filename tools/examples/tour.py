#!/usr/bin/env python3
"""A tour of the Python module: a particle, exact ρ, its exact depth statistics, mass properties
and mesh, a reduced particle by the optimiser, and an impact ensemble of it. Run from the
repository: PYTHONPATH=build/python /usr/bin/python3 tools/examples/tour.py"""
import numpy as np

import qsphere

ref = qsphere.Particle("data/particles/reference.json")     # R = 1; or qsphere.generate_regular(...)
print(ref, ref.spheres.shape)

u = np.random.default_rng(0).normal(size=(1_000_000, 3))    # any lengths: normalised as `qsphere rho` does
rho = qsphere.rho(ref, u)                                    # exact, bit-identical to the CLI; NaN for a hole
print(f"rho in [{rho.min():.6f}, {rho.max():.6f}] R over {len(rho)} directions")

e = qsphere.profile(ref, exact=True)                         # the dict of `qsphere profile --exact --json`
print(f"z_mean {e['solid_angle']['z_mean']:.6f} R, z_max {e['z_max']:.6f} R, p = {np.round(e['solid_angle']['p'][:4], 4)}...")

m = qsphere.props(ref, density=2200, scale=2.5e-3)           # kg, m, kg m^2: R = 2.5 mm of fused silica
print(f"mass {m['mass']:.5e} kg, principal moments {m['principal_moments']} kg m^2")

V, F, C = qsphere.mesh(ref, tolerance=1e-3)                  # vertices, triangles, crease edges
print(f"mesh: {len(V)} vertices, {len(F)} triangles, {len(C)} crease edges")

a = qsphere.optimize(ref, n=40, seed=1, max_seconds=0, max_evals=3000)  # an evaluation budget: same result anywhere
print(f"N = {len(a)}: histogram error {a.meta['histogram_error_heldout_percent']:.2f} % (exact, held out)")

scene = qsphere.Scene.load("data/scenes/paper.toml")
columns, summary = qsphere.impacts(scene, particle=a, impacts=10_000, seed=1)
f = summary["statistics"]["f_max"]
print(f"{summary['count']} impacts: F_max {f['mean']:.3f} ± {f['ci95']:.3f} N, "
      f"multiple contacts in {np.mean(columns['contacts_max'] >= 2):.1%}")
