"""The lattice spectral solve: recognised only on lattice Kronecker sums, exact to rounding."""

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from cfcore.gs4 import GS4FirstOrder
from cfcore.lattice_solve import LatticeForm, LatticeSolve, kronecker_sum, lattice_form
from cfcore.linsolve import FactorisedSolve, clear_cache
from cfcore.march import GS4Stepper, integrate
from cfcore.scene import Boundary, DiscretizationChoice
from cfcore.step_kernels import AVAILABLE
from cfcore.system import build_cf_system
from mps import discretise

SHAPES = {1: "interval", 2: "rectangle", 3: "box"}
INSULATED = Boundary("all", "insulated")


def effective(tiny_scene, dim, boundary=INSULATED, tau=0.0, F_T=1.0,
              resolution=None, dt=1e-3, size=None):
    """The GS4 effective matrix of a pairwise lattice scene and its stepper."""
    sc = tiny_scene(SHAPES[dim], tau=tau, F_T=F_T, boundary=boundary, dt=dt)
    res = resolution or {1: 300, 2: 30, 3: 9}[dim]
    sc = dataclasses.replace(sc, discretization=DiscretizationChoice(
        resolution=res, formulation="pairwise"))
    if size is not None:
        sc = dataclasses.replace(sc, domain=dataclasses.replace(sc.domain, size=size))
    system = build_cf_system(discretise(sc).operators, sc.material)
    scheme = GS4FirstOrder.from_spectral_radii(0.5, 0.5)
    clear_cache()
    st = GS4Stepper(system, scheme, dt, solver="superlu")
    return st.solve.reduced, system, scheme


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("model", ["fourier", "cattaneo"])
def test_pairwise_lattice_is_recognised_and_solved_to_rounding(tiny_scene, dim, model):
    tau, F_T = (0.0, 1.0) if model == "fourier" else (0.05, 0.3)
    S, _, _ = effective(tiny_scene, dim, tau=tau, F_T=F_T)
    form = lattice_form(S)
    assert form is not None, f"{dim}D {model}: not recognised"
    b = np.random.default_rng(dim).standard_normal(S.shape[0])
    x = LatticeSolve(form)(b)
    ref = spla.spsolve(S.tocsc(), b)
    err = np.abs(x - ref).max() / np.abs(ref).max()
    assert err < 1e-12, f"{dim}D {model}: relative difference to spsolve {err:.2e}"


@pytest.mark.parametrize("dim", [2, 3])
def test_numpy_fallback_agrees_with_the_compiled_path(tiny_scene, monkeypatch, dim):
    """Without numba the entry check and the recursion run in numpy: same form, same y."""
    import cfcore.lattice_solve as ls

    S, _, _ = effective(tiny_scene, dim)
    b = np.cos(np.arange(S.shape[0]) * 0.3)
    compiled = ls.lattice_form(S)
    y = ls.LatticeSolve(compiled)(b)
    monkeypatch.setattr(ls, "AVAILABLE", False)
    plain = ls.lattice_form(S)
    assert plain is not None and plain.shape == compiled.shape
    assert np.allclose((plain.c0, *plain.c), (compiled.c0, *compiled.c), rtol=1e-14)
    y_plain = ls.LatticeSolve(plain)(b)
    assert np.abs(y_plain - y).max() <= 1e-13 * np.abs(y).max()
    broken = S.tolil()
    broken[5, 5] *= 1.0 + 1e-8
    assert ls.lattice_form(broken.tocsr()) is None


def test_unequal_axes_and_spacings_are_recognised(tiny_scene):
    S, _, _ = effective(tiny_scene, 2, size=(1.0, 0.37), resolution=40)
    form = lattice_form(S)
    assert form is not None and form.shape[0] != form.shape[1], form
    assert form.c[0] != pytest.approx(form.c[1], rel=1e-3), form.c
    b = np.linspace(-1.0, 2.0, S.shape[0])
    res = np.linalg.norm(S @ LatticeSolve(form)(b) - b) / np.linalg.norm(b)
    assert res < 1e-13, f"residual {res:.2e}"


@pytest.mark.parametrize("boundary", [Boundary("all", "temperature", 1.0),
                                      Boundary("all", "convection", h=5.0, T_inf=0.0)])
def test_walls_that_break_the_kronecker_sum_are_refused(tiny_scene, boundary):
    S, _, _ = effective(tiny_scene, 2, boundary=boundary)
    assert lattice_form(S) is None, boundary.kind


def test_a_changed_or_missing_entry_is_refused():
    form = LatticeForm((7, 9), 0.3, (1.0, 2.0))
    A = kronecker_sum(form)
    got = lattice_form(A)
    assert got is not None and got.shape == form.shape, got
    assert np.allclose((got.c0, *got.c), (form.c0, *form.c), rtol=1e-14, atol=0.0), got
    B = A.tolil()
    B[20, 21] *= 1.0 + 1e-9
    B[21, 20] *= 1.0 + 1e-9
    assert lattice_form(B.tocsr()) is None
    C = A.tolil()
    C[30, 31] = C[31, 30] = 0.0
    C = C.tocsr()
    C.eliminate_zeros()
    assert lattice_form(C) is None
    assert lattice_form(sp.identity(63, format="csr") + A * 0.0) is None


def test_cost_model_picks_the_lattice_solve_and_every_path_agrees(tiny_scene):
    S, system, scheme = effective(tiny_scene, 2, resolution=80)  # 6561 unknowns >= 5000
    assert FactorisedSolve(S).method == "lattice"
    finals = {}
    for method in ("auto", "superlu", "amg"):
        clear_cache()
        st = GS4Stepper(system, scheme, 1e-3, solver=method, steps=20)
        u0 = np.sin(np.arange(system.n) * 0.01)
        finals[st.solve.method] = integrate(system, scheme, 1e-3, 20, u0, output_steps=[20],
                                            stepper=st).states[-1]
    assert set(finals) == {"lattice", "superlu", "amg"}, finals.keys()
    ref = finals["superlu"]
    assert np.abs(finals["lattice"] - ref).max() < 1e-12 * np.abs(ref).max()
    assert np.abs(finals["amg"] - ref).max() < 1e-6 * np.abs(ref).max()


def test_subnormal_far_field_is_flushed():
    """A point load under a heavy mass term decays by ~1e-4 a cell: the far field underflows
    into subnormal numbers, which the solve returns as zeros (they slowed it 3x) while the
    near field keeps the residual at rounding."""
    form = LatticeForm((120, 120), 1e4, (1.0, 1.0))
    S = kronecker_sum(form)
    b = np.zeros(S.shape[0])
    b[0] = 1.0
    y = LatticeSolve(form)(b)
    tiny = np.finfo(float).tiny
    sub = int(np.count_nonzero((y != 0.0) & (np.abs(y) < tiny)))
    assert sub == 0, f"{sub} subnormal entries in the solution"
    assert np.count_nonzero(y == 0.0) > 0.3 * y.size, "the test's far field did not underflow"
    res = float(np.abs(S @ y - b).max())
    assert res < 1e-15, f"residual {res:.2e}"


SLOW_LENGTHS = [(174, 174), (548, 548), (9, 317), (30, 347), (12, 1095), (95, 8), (101, 101),
                (5, 3), (100, 1000), (1000, 40), (7, 1001), (5, 174, 7), (4, 9, 548),
                (6, 12, 12), (3, 95, 101), (10, 10, 10), (3, 1000, 9)]


def _against_pocketfft(shape, transform="auto", spoil=None):
    """(relative difference of the solve to pocketfft's, relative residual
    max |S y - b| / max |b|, the kind of each transformed axis) on a random b."""
    form = LatticeForm(shape, 0.3, tuple(1.0 + 0.37 * k for k in range(len(shape))))
    S = kronecker_sum(form)
    b = np.random.default_rng(len(shape)).standard_normal(S.shape[0])
    ref = LatticeSolve(form, transform="fft")(b)
    solve = LatticeSolve(form, transform=transform)
    if spoil is not None:
        spoil(solve)
    y = solve(b)
    return (float(np.abs(y - ref).max() / np.abs(ref).max()),
            float(np.abs(S @ y - b).max() / np.abs(b).max()), solve.cosines.kinds)


@pytest.mark.parametrize("shape", SLOW_LENGTHS, ids=lambda s: "x".join(map(str, s)))
def test_chosen_transforms_solve_as_pocketfft_does(shape):
    """N = m - 1 prime (173, 547, 7), 2 x prime (346, 1094), 4 x 79, 27 x 37 and smooth (100,
    9, 11, 1000), 2D and 3D, square and not: the dispatch's transforms give pocketfft's solve
    and S y = b to round-off."""
    diff, res, kinds = _against_pocketfft(shape)
    if AVAILABLE:
        assert set(kinds) - {"fft"}, f"{shape}: every axis on pocketfft"
    else:  # CFHEAT_NUMBA=0: the half and Rader passes are never chosen uncompiled
        assert not {"half", "rader"} & set(kinds), f"{shape}: {kinds}"
    assert diff < 1e-13 and res < 1e-13, f"{shape} {kinds}: diff {diff:.2e} res {res:.2e}"


@pytest.mark.parametrize("transform,shape", [
    (t, s) for t in ("split", "half") for s in ((20, 1001), (6, 317, 9))] + [
    ("rader", s) for s in ((20, 548), (6, 174, 12), (5, 12, 14), (3, 1010))],
    ids=lambda v: v if isinstance(v, str) else "x".join(map(str, v)))
def test_every_forced_transform_solves_as_pocketfft_does(shape, transform):
    diff, res, kinds = _against_pocketfft(shape, transform)
    assert set(kinds) == {transform} and diff < 1e-13 and res < 1e-13, (kinds, diff, res)


@pytest.mark.parametrize("transform,spoil", [
    ("split", lambda s: s.cosines.transforms[0].Ei.__setitem__(3, -s.cosines.transforms[0].Ei[3])),
    ("half", lambda s: s.cosines.transforms[0].w1.__setitem__(2, -s.cosines.transforms[0].w1[2])),
    ("rader", lambda s: s.cosines.transforms[0].r.__setitem__(0, s.cosines.transforms[0].r[1]))])
def test_a_wrong_sign_is_seen_by_the_solve_check(transform, spoil):
    """The check above fails on one sign of one cosine row (the split inverse's, even k), of
    one weight of the half path's X_1, or one output index of the Rader map."""
    diff, res, _ = _against_pocketfft((30, 548), transform, spoil=spoil)
    assert diff > 1e-3 and res > 1e-3, (diff, res)


def test_an_unknown_transform_is_refused():
    with pytest.raises(ValueError, match="auto, fft, half, split or rader"):
        LatticeSolve(LatticeForm((20, 11), 0.3, (1.0, 1.37)), transform="dense")
