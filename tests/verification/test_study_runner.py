"""Study analysis: the MPS-vs-FEM agreement and the GCI successive differences transfer
fields by interpolation (identity, injection, the FE basis), never by a smoothing fit."""

import numpy as np
import pytest

from verification.studies.executor import run_specs
from verification.studies.runner import _successive_differences, analyse
from verification.studies.study import Study


def test_disc_source_agreement_is_the_nodal_difference(tmp_path):
    """disc-source-fourier, resolution 40: MPS pairwise and FEM P1 share their points, so the
    printed agreement is the nodal difference (the old MLS transfer printed 6.65e-2 where the
    review measured 1.10e-2 with griddata, on the untruncated Gaussian of the first catalogue;
    with the eq. (156) truncated profile the nodal difference is 2.07e-2)."""
    st = Study(name="a", scene="disc-source-fourier", solver="mps", kind="agreement",
               resolutions=(40,), formulation="pairwise")
    numbers = run_specs(st.specs(), tmp_path, jobs=1)
    out = analyse(st, numbers, tmp_path)
    a, b = (np.load(tmp_path / f"{numbers[s]['key']}.npz") for s in st.specs())
    assert np.array_equal(a["points"], b["points"])
    w, Ta, Tb = a["weights"], a["T"][-1], b["T"][-1]
    nodal = np.sqrt(np.sum(w * (Ta - Tb) ** 2) / np.sum(w * Tb**2))
    printed = out["runs"][0]["error"]
    assert abs(printed - nodal) <= 1e-12 * nodal, f"printed {printed:.6e}, nodal {nodal:.6e}"


def _cache_field(cache, key, points, T):
    w = np.full(len(points), 1.0 / len(points))
    np.savez(cache / f"{key}.npz", points=points, weights=w, T=T[None, :],
             cells=np.zeros((0, points.shape[1] + 1), dtype=np.int64))


@pytest.mark.parametrize("dim", [1, 2])
def test_successive_differences_use_injection(tmp_path, dim):
    """Lattices at h = 1/10, 1/20, 1/40 carrying f + h^2 g: on nested lattices the
    differences are (h_i^2 - h_{i+1}^2) g at the coarse points, order exactly 2."""
    st = Study(name="g", scene="x", solver="mps", kind="space", resolutions=(10, 20, 40),
               reference="finest")
    numbers, runs = {}, []
    for n, spec in zip(st.resolutions, st.specs()):
        axes = np.meshgrid(*[np.linspace(0.0, 1.0, n + 1)] * dim, indexing="ij")
        x = np.stack([a.ravel() for a in axes], axis=1)
        f = 2.0 + np.cos(3 * x).sum(1) + (1.0 / n) ** 2 * np.sin(5 * x).sum(1)
        _cache_field(tmp_path, f"k{n}", x, f)
        numbers[spec] = {"key": f"k{n}"}
        runs.append({"h": 1.0 / n, "error": None})
    _successive_differences(st, runs, numbers, tmp_path)
    e = np.array([r["error"] for r in runs[:-1]])
    order = np.log(e[0] / e[1]) / np.log(2.0)
    assert runs[-1]["error"] is None
    assert abs(order - 2.0) < 0.05, f"order {order:.4f} from differences {e}"


def test_ivp_curves_one_line_per_method_and_resolution():
    """The bench's GS4 dt sweep at 200 and 400 divisions gives two curves, each in sweep
    order; a case at one resolution keeps the plain label."""
    from verification.studies.runner import ivp_curves

    runs = [{"method": "GS4 gear", "res": res, "dt": dt, "wall_s": w, "error": e}
            for res, (dt, w, e) in [(200, (2e-5, 4.5e-4, 2.8e-4)), (200, (1e-5, 4.6e-4, 6e-5)),
                                    (400, (2e-5, 5.8e-4, 2.9e-4)), (400, (1e-5, 8e-4, 7e-5))]]
    runs.append({"method": "BDF", "tol": 1e-3, "res": 200, "wall_s": 7e-3, "error": 3e-4})
    curves = ivp_curves({"erf-bar": {"runs": runs}, "one": {"runs": runs[:2]}})
    assert curves["erf-bar"] == {"GS4 gear (dt sweep, 200)": [(4.5e-4, 2.8e-4), (4.6e-4, 6e-5)],
                                 "GS4 gear (dt sweep, 400)": [(5.8e-4, 2.9e-4), (8e-4, 7e-5)],
                                 "BDF (tolerance sweep, 200)": [(7e-3, 3e-4)]}, curves
    assert list(curves["one"]) == ["GS4 gear (dt sweep)"], curves["one"]
