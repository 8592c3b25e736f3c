"""The thesis's way as a variant: parsing, scene key, hooks, and every catalogue scene."""

from dataclasses import replace

import numpy as np
import pytest

from cfcore.catalogue import SceneCatalogue
from cfcore.gs4_second import GS4SecondOrder
from cfcore.scene import IntegratorChoice, SceneError
from cfcore.scene_file import scene_from_toml, scene_to_toml
from cfcore.variant import FLAGS, Variant, explicit_scheme
from verification.driver.cli import main
from verification.driver.run import run_scene

CATALOGUE = list(SceneCatalogue())


def _velocities(scene) -> int:
    return len({tuple(leg.velocity) for s in scene.sources if s.moving for leg in s.path})


@pytest.mark.parametrize("text,flags", [
    (None, ()), ("ours", ()), ("thesis", FLAGS), ("E6,E1", ("E1", "E6")), (" raw ", ("raw",)),
])
def test_parse(text, flags):
    assert Variant.parse(text).flags == flags


@pytest.mark.parametrize("text", ["E2", "thesis,E1", "", ",", "Thesis"])
def test_parse_refuses_unknown_names(text):
    if text == "":  # empty means ours
        assert Variant.parse(text).is_ours
        return
    with pytest.raises(SceneError, match="expected 'ours', 'thesis'"):
        Variant.parse(text)


def test_thesis_resolves_per_scene():
    cat = SceneCatalogue()
    edge = Variant.parse("thesis").for_scene(cat.get("cattaneo-edge-approach"))
    assert edge.flags == ("raw", "E3", "E4", "E6", "explicit", "pointwise")  # W1 = 1: no E1
    gear = replace(cat.get("carey-tsai"), integrator=IntegratorChoice("gear"))
    assert Variant.parse("thesis").for_scene(gear).flags == ("raw", "E4", "E6")  # W1 = 1
    cn = replace(gear, integrator=IntegratorChoice("crank-nicolson"))
    assert Variant.parse("thesis").for_scene(cn).flags == ("raw", "E1", "E4", "E6")


def test_explicit_scheme_is_the_chapter_7_set():
    """U0 (1, 0, 0), eta = (0, 0, 1) adapted: GS4-1 with L5W2 = 0, W1 = 1, L6W1 = 3/2."""
    s = explicit_scheme()
    u0 = GS4SecondOrder.u0(1.0, 0.0, 0.0)
    assert (s.W1, s.L4W1, s.L5W2, s.L6W1, s.lam4, s.lam5) == (1.0, 1.0, 0.0, 1.5, 1.0, 1.0)
    assert (u0.W1, u0.L4W1, u0.L6W1, u0.lam5) == (s.W1, s.L4W1, s.L6W1, s.lam5)


def test_scene_file_key_round_trips():
    scene = SceneCatalogue().get("erf-bar")
    text = scene_to_toml(scene)
    assert 'variant = "ours"' in text  # `show` prints the key
    text = text.replace('variant = "ours"', 'variant = "thesis"')
    assert scene_from_toml(text).discretization.variant == "thesis"
    with pytest.raises(SceneError, match="discretization.variant"):
        scene_from_toml(text.replace('variant = "thesis"', 'variant = "E99"'))


@pytest.mark.parametrize("scene", CATALOGUE, ids=[s.id for s in CATALOGUE])
def test_every_scene_runs_the_thesis_way_or_says_why_not(scene):
    """Tiny resolution: runs with the thesis's flags, or one-line refusal (E3, several
    source velocities: the chapter-7 code has one)."""
    if _velocities(scene) > 1:
        with pytest.raises(SceneError) as err:
            run_scene(scene, "mps", resolution=10, variant="thesis")
        assert "\n" not in str(err.value) and "one source velocity" in str(err.value)
        return
    r = run_scene(scene, "mps", resolution=10, variant="thesis")
    want = Variant.parse("thesis").for_scene(scene)
    assert r.info["variant"] == "thesis" and tuple(r.info["variant_flags"]) == want.flags
    assert r.formulation == "collocated" and np.isfinite(r.T).all()
    assert any(n.startswith("variant thesis:") for n in r.notes)


@pytest.mark.parametrize("flag", ["raw", "E4", "E6"])
def test_each_flag_changes_the_solution(flag):
    """Same scene, ours vs one flag: the fields differ (each hook is live)."""
    scene = {"raw": "steady-square", "E4": "erf-bar", "E6": "square-pulsed-fourier"}[flag]
    scene = SceneCatalogue().get(scene)
    a = run_scene(scene, "mps", resolution=16)
    b = run_scene(scene, "mps", resolution=16, variant=flag)
    gap = float(np.max(np.abs(a.T[-1] - b.T[-1])) / np.max(np.abs(a.T[-1])))
    assert gap > 1e-6, gap


def test_e1_changes_a_cattaneo_source_run_only():
    cat = SceneCatalogue()
    for sid, changes in (("square-pulsed-cattaneo", True), ("square-pulsed-fourier", False)):
        a = run_scene(cat.get(sid), "mps", resolution=12)
        b = run_scene(cat.get(sid), "mps", resolution=12, variant="E1")
        gap = float(np.max(np.abs(a.T[-1] - b.T[-1])))
        assert (gap > 1e-9) == changes, (sid, gap)


@pytest.mark.parametrize("argv,code,needle", [
    (["run", "erf-bar", "--variant", "thesis", "--resolution", "10"], 0, ""),
    (["run", "erf-bar", "--variant", "thesis", "--solver", "fem", "--resolution", "10"], 1,
     "--solver mps"),
    (["run", "square-path-fourier", "--variant", "thesis", "--resolution", "10"], 1,
     "one source velocity"),
    (["run", "erf-bar", "--variant", "thesis", "--formulation", "pairwise"], 1, "collocated"),
    (["run", "erf-bar", "--variant", "nonsense"], 1, "expected 'ours'"),
    (["run", "cattaneo-edge-approach", "--variant", "thesis", "--integrator", "gear",
      "--resolution", "10"], 1, "drop --integrator"),
    (["run", "cattaneo-edge-approach", "--variant", "E4,explicit", "--solver", "fem",
      "--resolution", "10"], 0, ""),
])
def test_cli_variant(argv, code, needle, capsys, tmp_path):
    assert main(argv + ["--out", str(tmp_path / "o")]) == code
    err = capsys.readouterr().err
    if code:
        assert err.count("\n") == 1 and needle in err, err


def test_e3_rows_are_the_chapter_7_code():
    """K_TT gains +V v.G (no rho c); the qC block is tau V v.G with no identity (E2 there)."""
    from cfcore.system import build_cf_system
    from mps import discretise
    from mps.geometry import particles_for
    from mps.neighbours import find_neighbours
    from mps.operators import corrected_gradient

    scene = SceneCatalogue().get("cattaneo-edge-approach")
    scene = replace(scene, discretization=replace(scene.discretization, resolution=12))
    ours = build_cf_system(discretise(scene, formulation="collocated").operators,
                           scene.material)  # E3 adds its rows to the collocated ones
    e3 = replace(scene, discretization=replace(scene.discretization, variant="E3"))
    mine = build_cf_system(discretise(e3).operators, scene.material)
    p = particles_for(scene.domain, 12)
    n, d = p.n, p.dim
    disc = scene.discretization
    G = corrected_gradient(find_neighbours(p.points, disc.kernel_radius * p.h, disc.weight), d)
    v = np.array(scene.sources[0].path[0].velocity[:d])
    V = p.volumes * scene.domain.thickness
    vG = (V[:, None] * (v[0] * G[:n] + v[1] * G[n:]).toarray())
    dK = (mine.K - ours.K).toarray()
    assert np.max(np.abs(dK[:n, :n] - vG)) < 1e-12 * np.max(np.abs(vG))
    qq = mine.K[n:, n:].toarray()
    want = scene.material.tau * np.kron(np.eye(d), vG)
    assert np.max(np.abs(qq - want)) < 1e-12 * np.max(np.abs(want))
    assert np.max(np.abs(dK[:n, n:])) == 0.0 and np.max(np.abs(dK[n:, :n])) == 0.0
