"""cfcore.transfer: interpolating field transfer (identity, injection, linear exactness)."""

import numpy as np
import pytest

from cfcore.transfer import transfer_matrix

RNG = np.random.default_rng(7)


def lattice(n, dim):
    axes = np.meshgrid(*[np.linspace(0.0, 1.0, n + 1)] * dim, indexing="ij")
    return np.stack([a.ravel() for a in axes], axis=1)


def disc_cloud(n_ring=12):
    """An unstructured disc cloud: the centre plus rings with staggered angles."""
    pts = [np.zeros((1, 2))]
    for i in range(1, n_ring + 1):
        m = 6 * i
        a = 2 * np.pi * (np.arange(m) + 0.37 * i) / m
        pts.append(i / n_ring * np.stack([np.cos(a), np.sin(a)], axis=1))
    return np.concatenate(pts)


CLOUDS = {
    "1d-lattice": lattice(40, 1),
    "1d-random": np.sort(RNG.random(50))[:, None],
    "2d-lattice": lattice(20, 2),
    "2d-disc-cloud": disc_cloud(),
    "2d-random": RNG.random((300, 2)),
}


@pytest.mark.parametrize("name", list(CLOUDS))
def test_self_map_is_identity(name):
    x = CLOUDS[name]
    f = np.sin(7 * x).sum(axis=1) + 1.5
    err = np.abs(transfer_matrix(x, x) @ f - f).max()
    assert err < 1e-12, f"{name}: self-map changed the field by {err:.3e}"


@pytest.mark.parametrize("name", list(CLOUDS))
def test_linear_fields_exact(name):
    """Targets inside the domain, including ones outside the cloud's hull (the fit)."""
    x = CLOUDS[name]
    d = x.shape[1]
    if name == "2d-disc-cloud":
        r, a = np.sqrt(RNG.random(400)), 2 * np.pi * RNG.random(400)
        y = np.stack([r * np.cos(a), r * np.sin(a)], axis=1)
    else:
        y = RNG.random((400, d))
    g = np.array([0.3, -1.7][:d])
    W = transfer_matrix(x, y)
    err = np.abs(W @ (x @ g + 2.0) - (y @ g + 2.0)).max()
    assert err < 1e-12, f"{name}: linear field off by {err:.3e}"


@pytest.mark.parametrize("dim", [1, 2])
def test_fine_to_coarse_is_injection(dim):
    fine, coarse = lattice(40, dim), lattice(20, dim)
    W = transfer_matrix(fine, coarse)
    assert W.nnz == len(coarse) and np.all(W.data == 1.0)
    f = RNG.random(len(fine))
    assert np.array_equal(W @ f, f[[int(np.argmin(np.abs(fine - c).sum(1))) for c in coarse]])


def test_interpolates_not_fits():
    """A quadratic is interpolated to O(h^2) between points, and a jump stays sharp at the
    points on either side of it (a smoothing fit spreads it)."""
    x = lattice(20, 2)
    y = RNG.random((200, 2))
    err = np.abs(transfer_matrix(x, y) @ (x**2).sum(1) - (y**2).sum(1)).max()
    assert err <= 2 * (1 / 20) ** 2 / 4 + 1e-12, f"quadratic: {err:.3e}"
    jump = (x[:, 0] > 0.5).astype(float)
    assert np.array_equal(transfer_matrix(x, x[::7]) @ jump, jump[::7])


def test_given_simplices_are_used():
    """With given cells the transfer is linear on those cells, not on Delaunay's."""
    x = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    f = np.array([0.0, 0.0, 1.0, 0.0])
    y = np.array([[0.25, 0.75]])  # above the 0-2 diagonal
    across = transfer_matrix(x, y, simplices=np.array([[0, 1, 3], [1, 2, 3]])) @ f
    along = transfer_matrix(x, y, simplices=np.array([[0, 1, 2], [0, 2, 3]])) @ f
    assert abs(across[0] - 0.0) < 1e-14 and abs(along[0] - 0.25) < 1e-14, (across, along)


def test_stretched_cells_are_located():
    """A 200 x 2 lattice of 1000:1 cells: targets inside get barycentric rows (a quadratic in
    x is interpolated, not fitted: exact at the nodes' x, O(h^2) between)."""
    x = np.stack(np.meshgrid(np.linspace(0, 1, 201), [0.0, 1e-3], indexing="ij"), -1)
    x = x.reshape(-1, 2)
    y = np.stack([RNG.random(300), 1e-3 * RNG.random(300)], axis=1)
    W = transfer_matrix(x, y)
    assert W.getnnz(axis=1).max() <= 3 and W.min() >= -1e-12, "not all rows are barycentric"
    err = np.abs(W @ x[:, 0] ** 2 - y[:, 0] ** 2).max()
    assert err <= (1 / 200) ** 2 / 4 + 1e-12, f"quadratic: {err:.3e}"
