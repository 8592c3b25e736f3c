"""The split DCT-I: pocketfft's transform to round-off at every length it is chosen for."""

import numpy as np
import pytest
import scipy.fft as fft

from cfcore.cosine_transform import SplitCosine, _fft_units, _good_size, split_is_faster

CHOSEN = [m for m in range(3, 1101) if split_is_faster(m)]


def _errors(shape: tuple[int, ...], axis: int, seed: int = 0) -> tuple[float, float]:
    """(max |split - pocketfft| / max |pocketfft| on the modes, max |x - inverse| / max |x|)."""
    x = np.random.default_rng(seed).standard_normal(shape)
    t = SplitCosine(shape, axis)
    ref = np.take(fft.dct(x, type=1, axis=axis, workers=1), t.order, axis=axis)
    g = t.forward(x)
    back = t.inverse(g, np.empty(shape))
    return (float(np.abs(g - ref).max() / np.abs(ref).max()),
            float(np.abs(back - x).max() / np.abs(x).max()))


def test_the_dispatch_takes_the_split_at_slow_lengths():
    """The lengths of the issue: N = m - 1 prime (173, 547: Bluestein) and 2 x 79 x 2 go to
    the split, smooth 2N (316: 2 x 315 = 2 3^2 5 7; 1001: 2000) stay with pocketfft."""
    picked = {m: split_is_faster(m) for m in (174, 317, 548, 1095, 316, 1000, 1001)}
    assert picked == {174: True, 317: True, 548: True, 1095: True, 316: False, 1000: False,
                      1001: False}, picked
    assert 100 < len(CHOSEN) < 1098, len(CHOSEN)
    assert _fft_units(548) > 4 * _fft_units(1001), (_fft_units(548), _fft_units(1001))


def _smooth(n: int) -> bool:
    for p in (2, 3, 5, 7, 11):
        while n % p == 0:
            n //= p
    return n == 1


@pytest.mark.parametrize("n", [13, 97, 1093, 2187, 2189, 4001])
def test_bluestein_length_is_the_next_11_smooth(n):
    want = next(k for k in range(n, 2 * n + 1) if _smooth(k))  # by trial division
    assert _good_size(n) == want, (n, _good_size(n), want)


@pytest.mark.parametrize("block", range(8))
def test_every_chosen_length_agrees_with_pocketfft(block):
    """Every m in 3..1100 the dispatch sends to the split (in eight blocks), on 3 rows."""
    worst = (0.0, 0.0, 0)
    for m in CHOSEN[block::8]:
        fwd, back = _errors((3, m), 1, seed=m)
        if max(fwd, back) > max(worst[:2]):
            worst = (fwd, back, m)
    assert worst[0] < 1e-14 and worst[1] < 1e-14, f"worst m {worst[2]}: {worst[:2]}"


@pytest.mark.parametrize("shape,axis", [((7, 3), 1), ((4, 4), 1), ((5, 174), 1),
                                        ((6, 548, 3), 1), ((3, 11, 174), 2), ((2, 1095), 1),
                                        ((3, 8, 1, 5), 1)])
def test_middle_and_last_axes(shape, axis):
    fwd, back = _errors(shape, axis)
    assert fwd < 1e-14 and back < 1e-14, (shape, axis, fwd, back)


def test_a_wrong_cosine_row_is_seen():
    """The check above fails on one sign: a flipped row of the odd-k matrix."""
    shape = (3, 548)
    x = np.random.default_rng(1).standard_normal(shape)
    t = SplitCosine(shape, 1)
    t.O[:, 5] *= -1.0  # x @ O.T on the last axis: column 5 is the sixth odd k
    ref = np.take(fft.dct(x, type=1, axis=1, workers=1), t.order, axis=1)
    err = float(np.abs(t.forward(x) - ref).max() / np.abs(ref).max())
    assert err > 1e-3, err
