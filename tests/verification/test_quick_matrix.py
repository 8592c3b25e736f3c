"""The quick study matrix as a CI gate: every study's gate holds, key numbers asserted."""

import json

import pytest

from verification.executor import RunSpec, run_specs
from verification.study_runner import run_all


@pytest.fixture(scope="module")
def quick_results(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    index = run_all(out, quick=True, jobs=2, progress=False)
    assert index.exists()
    return out, json.loads((out / "results.json").read_text())


def by_name(results, name):
    return next(s for s in results["studies"] if s["name"] == name)


def test_report_files(quick_results):
    out, results = quick_results
    assert (out / "summary.md").exists() and (out / "index.html").exists()
    assert isinstance(results["studies"], list) and results["studies"]
    for s in results["studies"]:
        assert {"scene", "solver", "norm", "observed_order"} <= set(s)
        for r in s["runs"]:
            assert {"resolution", "dt", "error", "wall_time", "unknowns"} <= set(r)


def test_every_gate_passes(quick_results):
    _, results = quick_results
    failed = [(s["name"], s["gate"]) for s in results["studies"] if not s["passed"]]
    assert not failed, failed


@pytest.mark.parametrize("name", ["erf-bar MPS collocated, space", "erf-bar MPS pairwise, space",
                                  "erf-bar FEM P1, space"])
def test_erf_space_order(quick_results, name):
    s = by_name(quick_results[1], name)
    assert s["observed_order"] >= 1.9, f"observed order {s['observed_order']:.3f}"


@pytest.mark.parametrize("preset", ["gear", "crank-nicolson", "generalized-alpha(0.5)"])
def test_time_order(quick_results, preset):
    s = by_name(quick_results[1], f"disc-source-fourier time order, {preset}")
    assert s["observed_order"] >= 1.95, f"observed order {s['observed_order']:.3f}"


def test_energy_balance_round_off(quick_results):
    for s in quick_results[1]["studies"]:
        if s["kind"] == "energy":
            e = s["runs"][0]["error"]
            assert e is not None and e < 1e-9, (s["name"], e)


def test_every_catalogue_scene_in_report(quick_results):
    from cfcore.catalogue import SceneCatalogue

    scenes = {s["scene"] for s in quick_results[1]["studies"]}
    assert set(SceneCatalogue().ids()) <= scenes


# (erratum, quantity, low, high): ours at the correct value, the thesis's variant off by
# the amount its own equation implies (E1: the extra tau dS/dt term injects tau S0 t = 0.5
# on top of S0 t^2 / 2 = 0.5, so stored / delivered = 2; E5: eq. (130) is half the image
# solution, relative L2 1; E8: the printed start is 10 mm off the path's closing point)
ERRATA_BOUNDS = [
    ("E1", "ours", 1.0 - 1e-5, 1.0 + 1e-5), ("E1", "thesis", 1.99, 2.01),
    ("E2", "ours", 0.0, 1e-2), ("E2", "thesis", 5e-2, 1.0),
    ("E4", "ours", 0.0, 1.5e-4), ("E4", "thesis", 2e-3, 5e-2),
    ("E5", "ours", 0.0, 1e-4), ("E5", "thesis", 0.99, 1.01),
    ("E6", "ours", 0.0, 1e-12), ("E6", "thesis", 1e-2, 1e-1),
    ("E8", "ours", 0.0, 1e-12), ("E8", "thesis", 0.01 - 1e-12, 0.01 + 1e-12),
    ("E9", "difference", 1e-2, 3e-2),
]


@pytest.mark.parametrize("key,quantity,low,high", ERRATA_BOUNDS)
def test_errata_measured(quick_results, key, quantity, low, high):
    """Each measured erratum: ours at the correct value, the thesis's way measurably off
    (E1 1.0000005 / 2.000001; E2 8.19e-3 / 1.01e-1; E4 6.2e-5 / 3.93e-3 at the thesis's
    dt = 1e-4; E5 5.0e-6 / 1.00; E6 0 / 1.65e-2; E8 7.8e-18 / 0.0100 m; E9 1.97e-2)."""
    row = {e["id"]: e for e in quick_results[1]["errata"]}[key]
    value = row["measured"][quantity]
    assert low <= value <= high, f"{key} {quantity}: {value:.6g} outside [{low}, {high}]"


def test_dask_local_cluster(tmp_path):
    pytest.importorskip("distributed")
    specs = [RunSpec("erf-bar", "mps", resolution=r) for r in (50, 100)]
    out = run_specs(specs, tmp_path / "cache", jobs=2, executor="dask")
    assert all(out[s]["errors"]["relative_l2"] < 5e-3 for s in specs)
    again = run_specs(specs, tmp_path / "cache", jobs=2, executor="dask")
    assert all(again[s]["cached"] for s in specs)
