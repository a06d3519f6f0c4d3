# A Yade script (Yade is not a qsphere dependency): builds a clump from a qsphere particle, sets
# the scene's mass model on it, and runs one normal wall impact beside qsphere's impact in the same
# orientation. SI units; quaternions map body to world.
#
#   PYTHONPATH=build/python yade -n -x tools/examples/yade_clump.py [particle.json] [scene.toml] [index]
#
# Defaults: the reference particle, the paper's scene, impact 0 of the scene's seed. The clump's
# members are placed in the world orientation of that impact, its lowest point on the wall z = 0,
# moving at -v0; Hertz (Mindlin without friction or damping) between each member and the wall
# (a fixed sphere of radius 1e6 R).
# The mass and inertia are the scene's (qsphere's summary: the enveloping sphere's for the paper),
# not the sum of the members Yade would give a clump of overlapping spheres (2.4 x too heavy for
# the reference). Yade keeps the clump's reference point at the members' centroid, a little off
# the particle's centre of mass: that, and the step, is what separates the two F_max (2.4e-5
# relative for the reference's impact 0, measured).
import os
import sys

import numpy as np

import qsphere
from yade import utils

# Yade runs the script with exec(): __file__ is Yade's own; the data folder is QSPHERE_DATA or
# ./data (run from the repository).
data = os.environ.get("QSPHERE_DATA", os.path.join(os.getcwd(), "data"))
args = [a for a in sys.argv[1:] if not a.startswith("-")]
particle_path = args[0] if len(args) > 0 else os.path.join(data, "particles", "reference.json")
scene_path = args[1] if len(args) > 1 else os.path.join(data, "scenes", "paper.toml")
index = int(args[2]) if len(args) > 2 else 0

particle = qsphere.Particle(particle_path)
scene = qsphere.Scene.load(scene_path)
# qsphere's impacts 0..index of the scene's seed: the orientation to reproduce, its F_max, and the
# mass model's mass and inertia (kg, kg m^2) as the scene sets them.
columns, summary = qsphere.impacts(scene, particle=particle, impacts=index + 1)
q = [columns[k][index] for k in ("qw", "qx", "qy", "qz")]
mass = summary["scene"]["mass_kg"]
ixx, iyy, izz, ixy, ixz, iyz = summary["scene"]["inertia_kg_m2"]
material = summary["scene"]["particle_material"]
scale = summary["scene"]["scale_m"] / particle.enveloping_radius
v0 = summary["scene"]["v0"]


def rotate(q, v):
    w, x, y, z = q
    u = np.array([x, y, z])
    return v + 2 * np.cross(u, np.cross(u, v) + w * v)


centres = np.array([rotate(q, s[:3] * scale) for s in particle.spheres])
radii = particle.spheres[:, 3] * scale
centres[:, 2] -= (centres[:, 2] - radii).min()  # the lowest point touches the wall at t = 0

mat = O.materials.append(FrictMat(young=material["E"], poisson=material["nu"], density=material["density"], frictionAngle=0))
# The wall as a fixed sphere of radius 1e6 R touching z = 0 from below: Yade's own Wall gives a
# Hertz contact the effective radius R_k R_k / (R_k + R_k) = R_k / 2 (its Ig2 sets both radii to the
# sphere's), 1/sqrt(2) of the wall's stiffness; the big sphere gives R_k (1 - 1e-6).
big = 1e6 * particle.enveloping_radius * scale
wall = O.bodies.append(utils.sphere((0, 0, -big), big, material=mat, fixed=True))
clump, members = O.bodies.appendClumped([utils.sphere(tuple(c), r, material=mat) for c, r in zip(centres, radii)])
b = O.bodies[clump]
summed_mass = b.state.mass
b.state.mass = mass
if max(abs(ixy), abs(ixz), abs(iyz)) > 1e-12 * ixx or not np.allclose([ixx, iyy], izz, rtol=1e-12):
    raise SystemExit("yade_clump.py: the example sets isotropic inertia only (rotation = isotropic scenes)")
b.state.inertia = Vector3(ixx, iyy, izz)
b.state.vel = Vector3(0, 0, -v0)

O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_MindlinPhys()],
                    [Law2_ScGeom_MindlinPhys_Mindlin()]),
    NewtonIntegrator(damping=0, gravity=(0, 0, 0)),
]
O.dt = 1e-8
f_max, t_last, steps = 0.0, 0.0, 0
while steps < 200000:
    O.step()
    steps += 1
    f = O.forces.f(wall)[2]
    if abs(f) > 0:
        f_max, t_last = max(f_max, abs(f)), O.time
    elif f_max > 0 and b.state.vel[2] > 0:
        break
print(f"yade_clump.py: {len(members)} members; mass {mass:.6g} kg (the members summed: {summed_mass:.6g} kg)")
f_ours = columns["f_max"][index]
print(f"yade_clump.py: F_max {f_max:.8g} N in Yade (dt 1e-8 s), {f_ours:.8g} N in qsphere (relative difference "
      f"{f_max / f_ours - 1:+.2e}); T_c {1e6 * t_last:.5g} us in Yade, {1e6 * columns['t_contact'][index]:.5g} us in qsphere")
