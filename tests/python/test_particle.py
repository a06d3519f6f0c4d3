# Particles from files, arrays and the generator; the N×4 view; save; errors as ValueError.
import json
import os
import re

import numpy as np
import pytest

import qsphere
from conftest import cli


def test_particle_reads_the_file_and_views_its_spheres_without_copy(reference, reference_path):
    with open(reference_path) as f:
        doc = json.load(f)
    s = reference.spheres
    assert s.shape == (300, 4) and s.dtype == np.float64
    # The file holds 17 significant digits: float() reads them back bit for bit.
    assert np.array_equal(s, np.array(doc["spheres"], dtype=float))
    assert reference.enveloping_radius == doc["enveloping_radius"]
    assert not s.flags.writeable
    assert s.base is not None  # a view into the particle, not a copy
    assert len(reference) == 300
    assert reference.meta["generator"] == doc["meta"]["generator"]


def test_generate_regular_is_the_cli_generator_byte_for_byte(tmp_path):
    p = qsphere.generate_regular(n=120, radius=0.25, depth=0.04, seed=7)
    out = tmp_path / "g.json"
    cli("generate", "regular", "--n", 120, "--radius", 0.25, "--depth", 0.04, "--seed", 7, "-o", out)
    assert p.to_json() == out.read_text()
    ico = qsphere.generate_regular(n=42, grid="icosphere", seed=3)
    cli("generate", "regular", "--n", 42, "--grid", "icosphere", "--seed", 3, "-o", out)
    assert ico.to_json() == out.read_text()


def test_particle_from_array_round_trips_through_save(tmp_path):
    spheres = np.array([[0.1, 0.0, 0.0, 0.8], [-0.2, 0.1, 0.0, 0.7]])
    p = qsphere.Particle(spheres, enveloping_radius=1.0, meta={"made_by": "test"})
    path = tmp_path / "p.json"
    p.save(path)
    q = qsphere.Particle(str(path))
    assert np.array_equal(q.spheres, spheres)
    assert q.meta["made_by"] == "test"
    assert q.to_json() == p.to_json()
    assert not list(tmp_path.glob("*.tmp*"))  # the temporary file was renamed


def test_meta_round_trips_with_its_arrays_and_refuses_nan(reference):
    # A particle's own meta holds numpy arrays (the optimiser's bin edges): they go back as lists.
    meta = dict(reference.meta, edges=np.array([0.0, 0.5, 1.0]))
    p = qsphere.Particle(reference.spheres, meta=meta)
    assert np.array_equal(p.meta["edges"], [0.0, 0.5, 1.0]) and p.meta["seed"] == reference.meta["seed"]
    with pytest.raises(ValueError, match="^meta: must be a JSON-serialisable dict"):
        qsphere.Particle(reference.spheres, meta={"x": float("nan")})
    with pytest.raises(ValueError, match="^meta: must be a JSON-serialisable dict"):
        qsphere.Particle(reference.spheres, meta={"x": object()})


def test_a_non_contiguous_or_float32_array_is_converted():
    base = np.zeros((2, 8))
    base[:, ::2] = [[0.1, 0, 0, 0.8], [-0.2, 0.1, 0, 0.7]]
    p = qsphere.Particle(base[:, ::2])
    assert np.array_equal(p.spheres, base[:, ::2])
    p32 = qsphere.Particle(np.array([[0, 0, 0, 0.5]], dtype=np.float32))
    assert p32.spheres[0, 3] == 0.5


@pytest.mark.parametrize(
    "spheres, message",
    [
        (np.array([[0.5, 0, 0, 0.8]]), "spheres: spheres[0]"),       # reaches outside R
        (np.array([[0, 0, 0, -0.1]]), "spheres: spheres[0]"),        # negative radius
        (np.array([[np.nan, 0, 0, 0.1]]), "spheres: spheres[0]"),    # not finite
        (np.zeros((0, 4)), "spheres"),                               # no subsphere
        (np.zeros((3, 3)), "spheres: must be an N×4 array of x, y, z, r (got shape (3, 3))"),
    ],
)
def test_invalid_spheres_raise_value_error_naming_the_entry(spheres, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        qsphere.Particle(spheres)


def test_a_bad_file_raises_value_error_with_the_cli_message(data, tmp_path):
    bad = os.path.join(data, "invalid")
    files = sorted(f for f in os.listdir(bad) if f.endswith(".json"))
    assert files
    for f in files:
        path = os.path.join(bad, f)
        r = cli("props", path, check=False)
        assert r.returncode == 2
        with pytest.raises(ValueError) as e:
            qsphere.props(qsphere.Particle(path))
        # The CLI prints "qsphere: <message>"; the message is the same.
        assert str(e.value) in r.stderr, (f, str(e.value), r.stderr)
    with pytest.raises(ValueError, match="missing.json"):
        qsphere.Particle(str(tmp_path / "missing.json"))
    with pytest.raises(TypeError):
        qsphere.Particle(42)
