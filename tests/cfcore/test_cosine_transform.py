"""The split and half DCT-I: pocketfft's transform to round-off at every length they are
chosen for; the choice at the lengths of the bench."""

import numpy as np
import pytest
import scipy.fft as fft

from cfcore.cosine_axes import HALF_MAX, cheapest, fft_units, good_size
from cfcore.cosine_transform import HalfCosine, SplitCosine
from cfcore.step_kernels import AVAILABLE

KINDS = {"split": SplitCosine, "half": HalfCosine}
# every length up to 1100, and every one the half path may take (up to HALF_MAX)
CHOSEN = {k: [m for m in range(3, max(1100, HALF_MAX) + 1) if cheapest(m) == k]
          for k in KINDS}


def _errors(kind: str, shape: tuple[int, ...], axis: int, seed: int = 0, spoil=None):
    """(max |modes - pocketfft's| / max |pocketfft's|, max |x - inverse| / max |x|)."""
    x = np.random.default_rng(seed).standard_normal(shape)
    t = KINDS[kind](shape, axis)
    if spoil is not None:
        spoil(t)
    ref = np.take(fft.dct(x, type=1, axis=axis, workers=1), t.order, axis=axis)
    g = t.forward(x.copy()).copy()
    back = t.inverse(g.copy(), np.empty(shape))
    return (float(np.abs(g - ref).max() / np.abs(ref).max()),
            float(np.abs(back - x).max() / np.abs(x).max()))


def test_the_choice_at_the_lengths_of_the_bench():
    """Measured in one sweep (ns a point, pocketfft / split / half): 174 78 / 7.0 / 59.5,
    317 14.3 / 8.4 / 8.8, 548 39.8 / 12.1 / 19.4, 1000 8.8 / 19.1 / 6.3, 1001 4.9 / 19.3 /
    3.9, 1095 43.4 / 21.7 / 22.5 (N = 173, 547 prime; 316 = 4 79; 999 = 27 37)."""
    picked = {m: cheapest(m) for m in (174, 317, 548, 1000, 1001)}
    smooth = "half" if AVAILABLE else "fft"  # half only compiled (CFHEAT_NUMBA=0: pocketfft)
    assert picked == {174: "split", 317: "split", 548: "split", 1000: smooth,
                      1001: smooth}, picked
    assert cheapest(1095) in (("split", "half") if AVAILABLE else ("split",))
    assert fft_units(2 * 547) > 4 * fft_units(2 * 1000), (fft_units(1094), fft_units(2000))


def _smooth(n: int) -> bool:
    for p in (2, 3, 5, 7, 11):
        while n % p == 0:
            n //= p
    return n == 1


@pytest.mark.parametrize("n", [13, 97, 1093, 2187, 2189, 4001])
def test_bluestein_length_is_the_next_11_smooth(n):
    want = next(k for k in range(n, 2 * n + 1) if _smooth(k))  # by trial division
    assert good_size(n) == want, (n, good_size(n), want)


@pytest.mark.parametrize("kind", sorted(KINDS))
@pytest.mark.parametrize("block", range(6))
def test_every_chosen_length_agrees_with_pocketfft(kind, block):
    """Every m in 3..1100 (and to HALF_MAX) the dispatch sends to `kind` (in six blocks),
    on 3 rows (with HALF_MAX 2049, 122 half lengths in 1101..2049 failed the 1e-13)."""
    if kind == "half" and not AVAILABLE:
        assert not CHOSEN[kind], CHOSEN[kind][:5]  # the pure-Python passes are never chosen
        return
    assert len(CHOSEN[kind]) > 100, {k: len(v) for k, v in CHOSEN.items()}
    worst = (0.0, 0.0, 0)
    for m in CHOSEN[kind][block::6]:
        fwd, back = _errors(kind, (3, m), 1, seed=m)
        if max(fwd, back) > max(worst[:2]):
            worst = (fwd, back, m)
    assert worst[0] < 2e-14 and worst[1] < 1e-13, f"{kind} worst m {worst[2]}: {worst[:2]}"


@pytest.mark.parametrize("kind", sorted(KINDS))
@pytest.mark.parametrize("shape,axis", [((7, 3), 1), ((4, 4), 1), ((5, 174), 1),
                                        ((6, 548, 3), 1), ((3, 11, 174), 2), ((2, 1095), 1),
                                        ((3, 8, 1, 5), 1), ((4, 1000), 1), ((3, 9, 1001), 1)])
def test_middle_and_last_axes(kind, shape, axis):
    fwd, back = _errors(kind, shape, axis)
    assert fwd < 2e-14 and back < 1e-13, (kind, shape, axis, fwd, back)


def test_half_round_off_up_to_its_limit():
    """The half path's odd modes are a running sum (X_2k+1 = X_2k-1 - Im Y_k): its error
    grows with N (round trip 2.2e-14 at m = 1001, 2.17e-13 at 2032), so it stops at HALF_MAX;
    there, forward and back stay below 1e-13."""
    fwd, back = _errors("half", (2, HALF_MAX), 1)
    assert fwd < 1e-13 and back < 1e-13, (fwd, back)


@pytest.mark.parametrize("kind,spoil", [
    ("split", lambda t: t.O.__setitem__((slice(None), 5), -t.O[:, 5])),  # one odd-k row
    ("half", lambda t: t.sines.__setitem__(7, -t.sines[7]))])  # one sine's sign
def test_one_wrong_sign_is_seen(kind, spoil):
    """The checks above fail on one sign of one cosine row (split) or sine (half)."""
    fwd, back = _errors(kind, (3, 548), 1, spoil=spoil)
    assert fwd > 1e-3, (kind, fwd, back)


def test_half_without_numpys_fft_out(monkeypatch):
    """numpy < 2 has no `out` in rfft: scipy's result is copied in, the same transform."""
    import cfcore.cosine_transform as ct

    want = _errors("half", (4, 1000), 1)
    monkeypatch.setattr(ct, "RFFT_OUT", False)
    got = _errors("half", (4, 1000), 1)
    assert got == want and got[0] < 2e-14, (got, want)
