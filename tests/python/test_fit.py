# qsphere.fit against `qsphere fit` on the same mesh (a file, and the same mesh as arrays): the
# same balls and record, bit for bit (the evaluation budget makes the fit machine-independent).
import json

import numpy as np
import pytest

import qsphere
from conftest import cli, same


def octahedron():
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    f = []
    for x in (0, 1):
        for y in (2, 3):
            for z in (4, 5):
                s = (1 if x == 0 else -1) * (1 if y == 2 else -1) * (1 if z == 4 else -1)
                f.append([x, y, z] if s > 0 else [x, z, y])
    return v, np.array(f)


def write_off(path, v, f):
    with open(path, "w") as o:
        o.write(f"OFF\n{len(v)} {len(f)} 0\n")
        for p in v:
            o.write(" ".join(f"{c:.17g}" for c in p) + "\n")
        for t in f:
            o.write("3 " + " ".join(map(str, t)) + "\n")


def test_fit_from_a_file_and_from_arrays_matches_the_cli(tmp_path):
    v, f = octahedron()
    write_off(tmp_path / "oct.off", v, f)
    cli("fit", tmp_path / "oct.off", "-o", tmp_path / "p.json", "--n", "3", "--evals-per-n", "60",
        "--record", tmp_path / "r.json")
    theirs = json.load(open(tmp_path / "r.json"))
    balls = np.array(json.load(open(tmp_path / "p.json"))["spheres"])
    for shape, faces in ((tmp_path / "oct.off", None), (v, f)):
        p, rec = qsphere.fit(shape, faces=faces, n=3, evals_per_n=60)
        assert np.array_equal(p.spheres, balls)
        same(rec["errors"], theirs["errors"])
        same(rec["union"], theirs["union"])
        assert rec["format"] == "qsphere-fit/1" and rec["n"] == 3
    # Exact errors: |U △ M| = |U \ M| + |M \ U| and the volume difference, each over |M|.
    e = theirs["errors"]
    assert e["symmetric_difference"] == pytest.approx(e["union_only"] + e["solid_only"], abs=1e-12)
    assert 0 < e["symmetric_difference"] < 0.5


def test_fit_refuses_bad_arrays_naming_the_rule():
    v, f = octahedron()
    with pytest.raises(ValueError, match=r"vertices.*shape \(V, 3\)"):
        qsphere.fit(v[:, :2], faces=f, n=2)
    with pytest.raises(ValueError, match=r"face 0 names vertex 9 of 6"):
        qsphere.fit(v, faces=np.array([[0, 2, 9]]), n=2)
    with pytest.raises(ValueError, match=r"open|edge"):
        qsphere.fit(v, faces=f[:-1], n=2)  # one face missing: not closed
    with pytest.raises(ValueError, match=r"count or a target"):
        qsphere.fit(v, faces=f)


def test_fit_with_a_time_budget_has_no_evaluation_cap():
    # As `qsphere fit --seconds-per-n`: the time budget replaces the evaluation budget.
    v, f = octahedron()
    p, rec = qsphere.fit(v, faces=f, n=2, seconds_per_n=0.3)
    assert rec["options"]["evals_per_n"] == 0 and rec["options"]["seconds_per_n"] == 0.3
    assert len(p.spheres) == 2


def test_fit_of_a_boolean_volume_matches_the_cli_on_its_npy_file(tmp_path):
    # A voxelised ball, index (i, j, k) the voxel (x, y, z), written as numpy writes it.
    i, j, k = np.meshgrid(np.arange(12), np.arange(12), np.arange(12), indexing="ij")
    vol = (i - 5.4) ** 2 + (j - 5.7) ** 2 + (k - 5.2) ** 2 <= 4.3 ** 2
    np.save(tmp_path / "ball.npy", vol)
    cli("fit", tmp_path / "ball.npy", "--voxel-size", "0.5", "-o", tmp_path / "p.json", "--n", "1",
        "--evals-per-n", "80", "--record", tmp_path / "r.json")
    theirs = json.load(open(tmp_path / "r.json"))
    balls = np.array(json.load(open(tmp_path / "p.json"))["spheres"])
    p, rec = qsphere.fit(vol, n=1, evals_per_n=80, voxel_size=0.5)
    assert np.array_equal(p.spheres, balls)
    same(rec["errors"], theirs["errors"])
    assert rec["voxels"]["solid_voxels"] == int(vol.sum()) == theirs["voxels"]["solid_voxels"]
    # the solid is the voxel boxes' union: |M| = count × side³, exactly
    assert rec["solid"]["volume"] == pytest.approx(vol.sum() * 0.125, rel=1e-13)
    # and the particle carries it: props' `shape`, beside the union's
    shape = qsphere.props(p)["shape"]
    assert shape["volume"] == pytest.approx(vol.sum() * 0.125, rel=1e-13)
    assert shape["centroid"] == pytest.approx(rec["solid"]["centroid"], abs=1e-12)
    with pytest.raises(ValueError, match="voxel_size"):
        qsphere.fit(vol, n=1)
    with pytest.raises(ValueError, match="is NaN"):
        qsphere.fit(np.where(vol, np.nan, 0.0), n=1, voxel_size=1)
