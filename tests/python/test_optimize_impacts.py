# The optimiser, scenes and impact ensembles from Python against `qsphere optimize` and `qsphere
# impact` on the same inputs; overrides and errors.
import csv
import json
import os

import numpy as np
import pytest

import qsphere
from conftest import cli, same


def read_csv_columns(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {h: [r[i] for r in body] for i, h in enumerate(header)}


def test_impacts_equal_qsphere_impact(data, tmp_path):
    scene_path = os.path.join(data, "scenes", "paper.toml")
    columns, summary = qsphere.impacts(qsphere.Scene.load(scene_path), impacts=300, seed=11)
    cli("impact", scene_path, "--impacts", 300, "--seed", 11, "-o", tmp_path / "run")
    theirs = read_csv_columns(tmp_path / "run" / "impacts.csv")
    assert list(columns) == list(theirs)  # the columns of impacts.csv, in order
    for name, values in columns.items():
        assert values.shape == (300,), name
        # The CSV holds shortest round-trip decimals: float() reads each double back exactly.
        assert np.array_equal(values.astype(float), np.array([float(x) for x in theirs[name]])), name
    with open(tmp_path / "run" / "summary.json") as f:
        same(summary, json.load(f), ignore=("run",))
    assert summary["run"]["threads"] >= 1 and summary["count"] == 300


def test_impacts_of_a_given_particle_with_overrides_equal_the_cli(data, tmp_path):
    scene_path = os.path.join(data, "scenes", "paper.toml")
    p = qsphere.generate_regular(n=60, radius=0.3, depth=0.05, seed=2)
    p.save(tmp_path / "p.json")
    scene = qsphere.Scene.load(scene_path, mass="solid", rotation="full", orientation="uniform")
    assert (scene.mass_model, scene.rotation, scene.orientation) == ("solid", "full", "uniform")
    columns, summary = qsphere.impacts(scene, particle=str(tmp_path / "p.json"), impacts=100, seed=5)
    cli("impact", scene_path, "--particle", tmp_path / "p.json", "--impacts", 100, "--seed", 5, "--mass", "solid",
        "--rotation", "full", "--orientation", "uniform", "-o", tmp_path / "run")
    theirs = read_csv_columns(tmp_path / "run" / "impacts.csv")
    assert np.array_equal(columns["f_max"], np.array([float(x) for x in theirs["f_max"]]))
    with open(tmp_path / "run" / "summary.json") as f:
        same(summary, json.load(f), ignore=("run",))
    # A Particle object gives the same impacts as its file.
    by_object, _ = qsphere.impacts(scene, particle=p, impacts=100, seed=5)
    assert np.array_equal(by_object["f_max"], columns["f_max"])


def test_impacts_are_the_same_at_any_thread_count(data):
    scene = qsphere.Scene.load(os.path.join(data, "scenes", "paper.toml"))
    one, _ = qsphere.impacts(scene, impacts=400, seed=3, threads=1)
    two, _ = qsphere.impacts(scene, impacts=400, seed=3, threads=2)
    for k in one:
        assert np.array_equal(one[k], two[k]), k


def test_scene_errors_are_value_errors_with_the_cli_message(data, tmp_path):
    bad = os.path.join(data, "invalid", "scene_unknown_key.toml")
    r = cli("impact", bad, "-o", tmp_path / "x", check=False)
    assert r.returncode == 2
    with pytest.raises(ValueError) as e:
        qsphere.Scene.load(bad)
    assert str(e.value) in r.stderr
    scene_path = os.path.join(data, "scenes", "paper.toml")
    with pytest.raises(ValueError, match="mass: unknown value 'heavy'"):
        qsphere.Scene.load(scene_path, mass="heavy")
    with pytest.raises(ValueError, match="impacts"):
        qsphere.impacts(qsphere.Scene.load(scene_path), impacts=0)
    with open(scene_path) as f:
        text = f.read().replace("[impacts]", "[impacts]\ncolour = 1", 1)
    with pytest.raises(ValueError, match=r"^<string>: impacts.colour \(line \d+\): unknown key"):
        qsphere.Scene.parse(text)


def test_optimize_equals_qsphere_optimize_under_an_evaluation_budget(reference_path, tmp_path):
    args = dict(n=40, seed=3, max_seconds=0, max_evals=60, rays=2000, rays_start=1000, bins=10)
    p = qsphere.optimize(reference_path, **args)
    cli("optimize", "--reference", reference_path, "--n", 40, "--seed", 3, "--max-seconds", 0, "--max-evals", 60,
        "--rays", 2000, "--rays-start", 1000, "--bins", 10, "-o", tmp_path / "cli.json")
    theirs = qsphere.Particle(str(tmp_path / "cli.json"))
    assert np.array_equal(p.spheres, theirs.spheres)
    mine, other = p.meta, theirs.meta
    same(mine, other, ignore=("time_s",))
    assert mine["evaluations"] == 60 and mine["reference"] == reference_path
    one = qsphere.optimize(reference_path, threads=1, **args)
    assert np.array_equal(one.spheres, p.spheres)


def test_optimize_calls_progress_and_stops_on_its_exception(reference):
    seen = []
    # A second or so of evaluations: the callable is called about every 50 ms, then with 1.0.
    qsphere.optimize(reference, n=20, max_seconds=0, max_evals=3000, rays=1000, rays_start=1000, progress=seen.append)
    assert seen[-1] == 1.0 and any(0 < f < 1 for f in seen) and all(0 <= f <= 1 for f in seen)
    assert seen == sorted(seen)

    class Enough(Exception):
        pass

    def stop(fraction):
        raise Enough()

    with pytest.raises(Enough):
        qsphere.optimize(reference, n=20, max_seconds=120, rays=1000, rays_start=1000, progress=stop)


def test_optimize_rejects_bad_options_by_keyword(reference):
    with pytest.raises(ValueError, match="^max_evals: give at least one stopping rule"):
        qsphere.optimize(reference, max_seconds=0)
    with pytest.raises(ValueError, match="^n: must be an integer from 4"):
        qsphere.optimize(reference, n=2, max_evals=1)
    with pytest.raises(ValueError, match="^scene: match contact needs an impact scene"):
        qsphere.optimize(reference, max_evals=1, match="contact")
    with pytest.raises(TypeError, match="colour"):
        qsphere.optimize(reference, max_evals=1, colour=1)
