# ρ, depth statistics, mass properties, meshes, exports and support statistics from Python against
# `qsphere` on the same inputs: bit-identical where the CLI prints 17 digits (its JSON does).
import json
import os

import numpy as np
import pytest

import qsphere
from conftest import cli, cli_json, same


def test_rho_is_bit_identical_to_the_cli(reference, reference_path, tmp_path):
    rng = np.random.default_rng(5)
    d = rng.normal(size=(20000, 3)) * rng.choice([1e-200, 1.0, 1e300], size=(20000, 1))  # any non-zero length
    d[:3] = [[0, 0, 1], [1, 0, 0], [0.3, -0.4, 1e-9]]
    f = tmp_path / "dirs.txt"
    np.savetxt(f, d, fmt="%.17g")
    theirs = np.array([float(x) for x in cli("rho", reference_path, "--directions", f).stdout.split()])
    ours = qsphere.rho(reference, d)
    assert ours.dtype == np.float64 and ours.shape == (20000,)
    assert np.array_equal(ours, theirs)  # %.17g round-trips: equality is bit equality
    assert np.array_equal(qsphere.rho(reference_path, d, threads=1), ours)  # a path works, any thread count


def test_rho_from_angles_matches_the_cli_and_gives_nan_for_a_hole(tmp_path):
    a = np.array([[0.3, 1.0], [2.0, -1.0], [np.pi, 0.0]])
    f = tmp_path / "angles.txt"
    np.savetxt(f, a, fmt="%.17g")
    # Two small balls far apart: most directions from O meet neither (holes).
    p = qsphere.Particle(np.array([[0, 0, 0.8, 0.2], [0, 0, -0.8, 0.2]]))
    p.save(tmp_path / "holes.json")
    theirs = cli("rho", tmp_path / "holes.json", "--directions", f, "--angles").stdout.split()
    ours = qsphere.rho(p, a, angles=True)
    assert [("nan" if np.isnan(x) else float(x)) for x in ours] == [("nan" if t == "nan" else float(t)) for t in theirs]
    assert np.isnan(ours[0]) and ours[2] == 1.0  # phi = pi: straight down onto the lower ball's far side


def test_rho_rejects_bad_directions_naming_the_row(reference):
    with pytest.raises(ValueError, match=r"directions: row 1: direction must be a finite non-zero vector"):
        qsphere.rho(reference, np.array([[0, 0, 1.0], [0, 0, 0]]))
    with pytest.raises(ValueError, match="M×3"):
        qsphere.rho(reference, np.zeros((4, 2)))
    with pytest.raises(ValueError, match="threads"):
        qsphere.rho(reference, np.ones((1, 3)), threads=-1)
    assert qsphere.rho(reference, np.zeros((0, 3))).shape == (0,)


def test_profile_sampled_and_exact_equal_the_cli_json(reference, reference_path):
    ours = qsphere.profile(reference, rays=20000, bins=12)
    same(ours, cli_json("profile", reference_path, "--rays", 20000, "--bins", 12, "--json"))
    assert isinstance(ours["histogram"]["p"], np.ndarray) and ours["histogram"]["p"].shape == (12,)
    rnd = qsphere.profile(reference, rays=5000, measure="paper-angles", random=True, seed=9, range=(0.0, 0.05))
    same(rnd, cli_json("profile", reference_path, "--rays", 5000, "--measure", "paper-angles", "--random", "--seed", 9,
                       "--range", 0, 0.05, "--json"))
    exact = qsphere.profile(reference, exact=True, bins=20)
    same(exact, cli_json("profile", reference_path, "--exact", "--bins", 20, "--json"))
    with pytest.raises(ValueError, match="measure"):
        qsphere.profile(reference, measure="area")


def test_props_equal_the_cli_json(reference, reference_path):
    same(qsphere.props(reference), cli_json("props", reference_path, "--json"))
    scaled = qsphere.props(reference, density=2200, scale=2.5e-3)
    same(scaled, cli_json("props", reference_path, "--json", "--density", 2200, "--scale", 2.5e-3))
    assert scaled["inertia"].shape == (3, 3)
    # The union of the subspheres leaves the core empty: less volume, more area (its walls).
    u = qsphere.props(reference)
    assert u["union"]["volume"] < u["volume"] and u["union"]["area"] > u["area"]
    assert u["cavity_volume"] == u["volume"] - u["union"]["volume"]


def test_mesh_writes_the_cli_file_and_returns_its_arrays(reference, reference_path, tmp_path):
    V, F, C = qsphere.mesh(reference, tolerance=3e-3, path=tmp_path / "py.off")
    cli("mesh", reference_path, "--tolerance", 3e-3, "-o", tmp_path / "cli.off")
    assert (tmp_path / "py.off").read_bytes() == (tmp_path / "cli.off").read_bytes()
    # The OFF file (17 digits) holds the same vertices and triangles.
    lines = [l for l in (tmp_path / "cli.off").read_text().split("\n") if l.strip()]
    nv, nf = map(int, lines[1].split()[:2])
    assert V.shape == (nv, 3) and F.shape == (nf, 3)
    assert np.array_equal(V, np.array([list(map(float, l.split())) for l in lines[2 : 2 + nv]]))
    assert np.array_equal(F, np.array([list(map(int, l.split()))[1:] for l in lines[2 + nv : 2 + nv + nf]]))
    # Closed and 2-manifold: every undirected edge in exactly two triangles, once in each direction.
    directed = {(int(a), int(b)) for t in F for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}
    assert len(directed) == 3 * len(F) and all((b, a) in directed for a, b in directed)
    # Crease edges, checked independently: a triangle whose three vertices lie on exactly one
    # subsphere (to 1e-12 R; vertices are on the surface to ~1e-15 R) is on that subsphere; an
    # edge between two such triangles is a crease edge exactly when their subspheres differ.
    s = reference.spheres
    on = np.abs(np.linalg.norm(V[:, None, :] - s[None, :, :3], axis=2) - s[None, :, 3]) < 1e-12
    common = on[F[:, 0]] & on[F[:, 1]] & on[F[:, 2]]
    sphere_of = np.where(common.sum(axis=1) == 1, common.argmax(axis=1), -1)
    assert (common.sum(axis=1) >= 1).all()  # every triangle lies on a subsphere
    creases = {(int(a), int(b)) for a, b in C}
    assert all(a < b for a, b in creases) and len(creases) == len(C)
    triangles_of = {}
    for t, (a, b, c) in enumerate(F):
        for e in ((a, b), (b, c), (c, a)):
            triangles_of.setdefault((int(min(e)), int(max(e))), []).append(t)
    checked = 0
    for e, ts in triangles_of.items():
        assert len(ts) == 2
        k0, k1 = sphere_of[ts[0]], sphere_of[ts[1]]
        if k0 >= 0 and k1 >= 0:
            checked += 1
            assert (e in creases) == (k0 != k1), e
    assert checked > 0.9 * len(triangles_of) and len(creases) > 0
    with pytest.raises(ValueError, match="unknown mesh extension"):
        qsphere.mesh(reference, path=tmp_path / "m.xyz")


@pytest.mark.parametrize("fmt", ["xyzr", "liggghts", "yade", "lammps", "deme", "vtp"])
def test_export_writes_the_cli_files(reference, reference_path, tmp_path, fmt):
    # The same name in two folders: the snippets name their file.
    (tmp_path / "py").mkdir()
    (tmp_path / "cli").mkdir()
    written = qsphere.export(reference, fmt, tmp_path / "py" / "c", scale=2.5e-3, density=2200)
    cli("export", reference_path, "--format", fmt, "-o", tmp_path / "cli" / "c", "--scale", 2.5e-3, "--density", 2200)
    assert written
    assert len(written) == len(list((tmp_path / "cli").iterdir()))
    for w in written:
        other = tmp_path / "cli" / os.path.basename(w)
        assert open(w, "rb").read() == other.read_bytes()


def test_support_equals_the_cli_json(reference, reference_path, data):
    scene_path = os.path.join(data, "scenes", "paper.toml")
    scene = qsphere.Scene.load(scene_path)
    ours = qsphere.support(reference, scene, multi_contact_directions=20000)
    same(ours, cli_json("support", reference_path, "--scene", scene_path, "--multi-contact-directions", 20000, "--json"))
    sampled = qsphere.support(reference, scene, rays=20000, random=True, seed=4)
    same(sampled, cli_json("support", reference_path, "--scene", scene_path, "--rays", 20000, "--random", "--seed", 4, "--json"))


def test_clumps_of_other_tools_read_as_the_cli_reads_them(tmp_path):
    # A Yade textClumps file of two clumps: read_clumps gives both, props of each equals the
    # CLI's record of it; a chain that is no radial graph has a union mesh of one closed shell.
    f = tmp_path / "two.txt"
    f.write_text("#format x_y_z_r_clumpId\n0 0 0 1 3\n1 0 0 1 3\n1.8 0.2 0 0.6 3\n10 0 0 0.5 8\n")
    clumps = qsphere.read_clumps(f, input_format="yade")
    assert [c[0] for c in clumps] == ["3", "8"]
    theirs = cli_json("props", f, "--input-format", "yade", "--json")["clumps"]
    for (cid, p), t in zip(clumps, theirs):
        ours = qsphere.props(p)
        for k in ("volume", "area", "centroid", "inertia", "union", "cavities", "pieces", "solid_from"):
            same(ours[k], t[k])
        assert np.allclose(p.meta["file_origin"], t["file_origin"], rtol=0, atol=0)
    V, F, C = qsphere.mesh(clumps[0][1], tolerance=5e-3, surface="union")
    assert V.shape[1] == 3 and F.shape[1] == 3 and len(C) > 0
    with pytest.raises(ValueError, match="surface"):
        qsphere.mesh(clumps[0][1], surface="inside")
    x = tmp_path / "c.xyzr"
    x.write_text("0 0 0 1\n1 0 0 1\n")
    assert len(qsphere.Particle(x)) == 2  # one-clump files by the extension
    x.write_text("0 0 0 1\n1 0 0\n")
    with pytest.raises(ValueError, match=r"c.xyzr: line 2: expected 4 numbers"):
        qsphere.Particle(x)
