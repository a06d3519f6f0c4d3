# qsphere.Scene: every key readable and settable, checked on set by the scene's own rules, so a
# parameter sweep is a loop; a refused value leaves the scene as it was.
import os

import pytest
import qsphere

DATA = os.environ["QSPHERE_DATA"]
PAPER = os.path.join(DATA, "scenes", "paper.toml")


def test_keys_read_as_the_file_sets_them():
    s = qsphere.Scene.load(PAPER)
    assert s["particle.scale"] == 2.5e-3 and s["particle.material.E"] == 71e9 and s["integrator.dt"] == 1e-7
    assert s["impacts.orientation"] == "paper-angles" and s["effects.damping"] == "none"
    assert "effects.friction" not in s and "impacts.v0" in s
    assert "particle.material.nu" in s.keys()
    with pytest.raises(KeyError, match="effects.friction"):
        s["effects.friction"]


def test_a_sweep_is_a_loop_and_each_value_is_checked():
    base = qsphere.Scene.load(PAPER)
    base.update({"effects.tangential": "coulomb", "effects.friction": 0.1})  # checked together
    f_max = []
    for mu in (0.0, 0.3):
        s = base.copy()
        s["effects.friction"] = mu
        assert s["effects.friction"] == mu
        _, summary = qsphere.impacts(s, impacts=50, seed=2)
        f_max.append(summary["statistics"]["f_max"]["mean"])
    assert base["effects.friction"] == 0.1  # the copies changed, not the base
    assert all(f > 0 for f in f_max)
    # The scene's rules and words, naming the key; the scene is unchanged after a refusal.
    with pytest.raises(ValueError, match=r"effects.friction: friction coefficient must be >= 0"):
        base["effects.friction"] = -1
    assert base["effects.friction"] == 0.1
    with pytest.raises(ValueError, match=r'effects.frction: unknown key \(did you mean "effects.friction"\?\)'):
        base["effects.frction"] = 0.3
    with pytest.raises(ValueError, match="only with damping"):
        base["effects.restitution"] = 0.5
    with pytest.raises(ValueError, match=r"missing required key \"effects.friction\""):
        base["effects.friction"] = None  # removing a key that a choice needs is refused too
    assert base["effects.friction"] == 0.1


def test_removing_a_needed_key_and_units_warnings():
    s = qsphere.Scene.load(PAPER)
    with pytest.raises(ValueError, match="missing required key"):
        s["impacts.v0"] = None
    assert s["impacts.v0"] == 1.0
    s["particle.material.E"] = 72.0
    assert any(w.startswith("particle.material.E: E = 72 Pa") for w in s.warnings), s.warnings
    s["particle.material.E"] = 71e9
    assert s.warnings == []
    s["integrator.dt"] = 1e-3  # the step is checked against the contact when the engine is made
    with pytest.raises(ValueError, match=r"integrator.dt: the step 0.001 s resolves the shortest contact"):
        qsphere.impacts(s, impacts=10)
