"""The quick study matrix as a CI gate: every study has a verdict and none fails.

The gates themselves live in `verification.studies.matrix` (the single source of truth); these
tests read them from there and check what the report claims about them.
"""

import json
import re
from html.parser import HTMLParser

import pytest

from verification.studies.executor import RunSpec, run_specs
from verification.studies.runner import run_all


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


def test_every_study_has_a_verdict_and_none_fails(quick_results):
    """pass | fail | info each; no fail; at most a quarter info (info is never a pass)."""
    studies = quick_results[1]["studies"]
    verdicts = [s["verdict"] for s in studies]
    assert set(verdicts) <= {"pass", "fail", "info"}, set(verdicts)
    failed = [(s["name"], s["gate"]) for s in studies if s["verdict"] == "fail"]
    assert not failed, failed
    info = [s["name"] for s in studies if s["verdict"] == "info"]
    assert 4 * len(info) <= len(studies), f"{len(info)} of {len(studies)} info: {info}"
    assert all(s["passed"] == (s["verdict"] == "pass") for s in studies)


def test_gates_come_from_the_matrix(quick_results):
    """The results carry the matrix's gates unchanged, and the claims are held at their
    level: the gmsh-disc MMS at second order, fronts in L1 at >= 0.4, GCI within 0.2 of 2."""
    from verification.studies.matrix import agreement_bounds, study_matrix

    matrix = {st.name: st for st in study_matrix(quick=True)}
    for s in quick_results[1]["studies"]:
        st = matrix[s["name"]]
        assert (s["min_order"], s["max_order"], s["max_error"]) == (
            st.min_order, st.max_order, st.max_error), s["name"]
        if s["name"].startswith("MMS disc (gmsh cloud)") and "pairwise" in s["name"]:
            assert s["min_order"] >= 1.8 and s["observed_order"] >= 1.8, s["gate"]
        if "(GCI)" in s["name"] and s["expected_order"] == 2.0:
            assert s["min_order"] >= 1.8 and s["max_order"] <= 2.2, s["name"]
        elif "(GCI)" in s["name"]:  # the point-sampled eq. (156) source: convergence only
            assert s["scene"] == "disc-source-cattaneo" and s["min_order"] == 0.5, s["name"]
        if s["norm"] == "l1" and s["expected_order"] == 0.5:
            assert s["min_order"] == 0.4 and s["max_error"] is not None, s["name"]
        if s["kind"] == "agreement" and s["name"].endswith(": MPS vs FEM"):
            assert s["max_error"] == agreement_bounds(quick=True).get(s["scene"]), s["name"]


@pytest.mark.parametrize("name", ["erf-bar MPS collocated, space", "erf-bar MPS pairwise, space",
                                  "erf-bar FEM P1, space"])
def test_erf_space_order_and_bound(quick_results, name):
    from verification.studies.matrix import ERF_BOUND

    s = by_name(quick_results[1], name)
    assert s["min_order"] >= 1.9 and s["max_error"] in ERF_BOUND[True].values(), s["gate"]
    assert s["observed_order"] >= s["min_order"], f"observed order {s['observed_order']:.3f}"
    assert s["runs"][-1]["error"] <= s["max_error"], s["gate"]


@pytest.mark.parametrize("preset", ["gear", "crank-nicolson", "generalized-alpha(0.5)"])
def test_time_order(quick_results, preset):
    s = by_name(quick_results[1], f"disc-source-fourier time order, {preset}")
    assert s["observed_order"] >= s["min_order"] >= 1.95, f"{s['observed_order']:.3f}"


def test_energy_studies_gate_both_errors(quick_results):
    """Every energy study holds conservation and source error, for every solver and MPS
    formulation (collocated included, FEM P1 and dual)."""
    energy = [s for s in quick_results[1]["studies"] if s["kind"] == "energy"]
    kinds = {(s["solver"], s["formulation"]) for s in energy}
    assert {("mps", "pairwise"), ("mps", "collocated"), ("mps", "pairwise-upwind"),
            ("fem", None), ("fem", "dual")} <= kinds, kinds
    for s in energy:
        assert s["max_error"] is not None and s["max_source_error"] is not None, s["name"]
        for r in s["runs"]:
            e = r["energy"]
            assert e["conservation_error"] <= s["max_error"], (s["name"], e)
            assert e["source_error"] <= s["max_source_error"], (s["name"], e)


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


class _Sections(HTMLParser):
    """Figures (alt text, data-scene) under each h2 heading of index.html."""

    def __init__(self):
        super().__init__()
        self.sections: list[tuple[str, list[tuple[str, str]]]] = []
        self._in_h2 = False

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "h2":
            self._in_h2 = True
            self.sections.append(("", []))
        elif tag == "img" and self.sections:
            self.sections[-1][1].append((a.get("alt", ""), a.get("data-scene", "")))

    def handle_endtag(self, tag):
        if tag == "h2":
            self._in_h2 = False

    def handle_data(self, data):
        if self._in_h2:
            head, figs = self.sections[-1]
            self.sections[-1] = (head + data, figs)


def test_every_scene_figure_under_its_own_heading(quick_results):
    """index.html: under "Scene X (...)" only figures of X (titles "X: ..."), each scene's
    figures once, and every 2D scene with its snapshot and centreline figures."""
    from cfcore.catalogue import SceneCatalogue

    out, _ = quick_results
    parser = _Sections()
    parser.feed((out / "index.html").read_text())
    seen: dict[str, list[str]] = {}
    for head, figs in parser.sections:
        m = re.match(r"Scene (\S+) \(", head)
        if not m:
            assert not any(tag for _, tag in figs), f"scene figures under {head!r}"
            continue
        scene = m.group(1)
        assert scene not in seen, f"scene {scene} has two sections"
        wrong = [(alt, tag) for alt, tag in figs if alt.split(":")[0] != scene or tag != scene]
        assert not wrong, f"under {head!r}: figures of other scenes {wrong}"
        seen[scene] = [alt for alt, _ in figs]
    cat = SceneCatalogue()
    assert set(seen) == set(cat.ids()), set(cat.ids()) ^ set(seen)
    for scene, alts in seen.items():
        assert len(alts) == len(set(alts)), f"{scene}: a figure twice {alts}"
        if cat.get(scene).dim == 2:
            kinds = {a.split(": ", 1)[1].split(" ")[0] for a in alts}
            assert {"T", "centreline"} <= kinds, (scene, alts)


def test_results_json_holds_numbers_with_provenance(quick_results):
    """results.json <= 2 MB (field arrays stay in npz files) and records its provenance."""
    out, results = quick_results
    size = (out / "results.json").stat().st_size
    assert size <= 2_000_000, f"results.json {size / 1e6:.2f} MB"
    prov = results["provenance"]
    keys = {"version", "git_commit", "numpy", "scipy", "scikit-fem", "cores", "date"}
    assert keys <= set(prov), prov
    assert (out / results["figure_data"]).exists()
