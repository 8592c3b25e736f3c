"""The split, half and Rader DCT-I: pocketfft's transform to round-off at every length they
are chosen for; the choice at the lengths of the bench."""

import numpy as np
import pytest
import scipy.fft as fft

from cfcore.cosine_axes import HALF_MAX, bluestein, cheapest, fft_units, good_size
from cfcore.cosine_transform import HalfCosine, SplitCosine
from cfcore.rader_cosine import RaderCosine, generator, is_odd_prime
from cfcore.step_kernels import AVAILABLE

KINDS = {"split": SplitCosine, "half": HalfCosine, "rader": RaderCosine}
COMPILED_ONLY = ("half", "rader")  # chosen only with numba (their passes are compiled)
# the pick at every length to 2101 (one call each: 0.6 ms, its Bluestein sizes)
PICKS = {m: cheapest(m) for m in range(3, max(2101, HALF_MAX) + 1)}
# every length up to 1100, and every one the half path may take (up to HALF_MAX)
CHOSEN = {k: [m for m in range(3, max(1100, HALF_MAX) + 1) if PICKS[m] == k] for k in KINDS}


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
    """Measured in two sweeps (ns a point, forward and inverse, pocketfft / split / half /
    Rader): 174 124, 76 / 10.3, 7.3 / 87, 55 / 40, 24; 317 28, 34 / 16, 20 / 17, 19; 548 86, 78
    / 23, 25 / 35, 38 / 13.5, 15.1; 1000 17, 17 / 41, 42 / 11.0, 10.9; 1001 9.4, 9.4 / 43, 42 /
    6.6, 6.8; 1095 80, 81 / 50, 50 / 41, 41 (N = 173, 547 prime; 316 = 4 79; 999 = 27 37;
    1094 = 2 547, where the half path is left out for its round-off: `cheapest`)."""
    picked = {m: cheapest(m) for m in (174, 317, 548, 1000, 1001, 1095)}
    if AVAILABLE:
        assert picked == {174: "split", 317: "split", 548: "rader", 1000: "half", 1001: "half",
                          1095: "split"}, picked  # 1094 = 2 547: the half's FFT is Bluestein
    else:  # CFHEAT_NUMBA=0: the compiled half and Rader passes are never chosen
        assert picked == {174: "split", 317: "split", 548: "split", 1000: "fft", 1001: "fft",
                          1095: "split"}, picked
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
    if kind in COMPILED_ONLY and not AVAILABLE:
        assert not CHOSEN[kind], CHOSEN[kind][:5]  # the pure-Python passes are never chosen
        return
    assert len(CHOSEN[kind]) > (50 if kind == "rader" else 100), {
        k: len(v) for k, v in CHOSEN.items()}
    worst = (0.0, 0.0, 0)
    for m in CHOSEN[kind][block::6]:
        fwd, back = _errors(kind, (3, m), 1, seed=m)
        if max(fwd, back) > max(worst[:2]):
            worst = (fwd, back, m)
    assert worst[0] < 2e-14 and worst[1] < 1e-13, f"{kind} worst m {worst[2]}: {worst[:2]}"


@pytest.mark.parametrize("kind", sorted(KINDS))
@pytest.mark.parametrize("shape,axis", [((7, 3), 1), ((4, 4), 1), ((5, 174), 1),
                                        ((6, 548, 3), 1), ((3, 11, 174), 2), ((2, 1095), 1),
                                        ((3, 8, 1, 5), 1), ((4, 1000), 1), ((3, 9, 1001), 1),
                                        ((4, 4, 4), 1), ((2, 6, 7), 1), ((1010, 2), 0)])
def test_middle_and_last_axes(kind, shape, axis):
    if kind == "rader" and not is_odd_prime(shape[axis] - 1):
        with pytest.raises(ValueError, match="odd prime"):
            KINDS[kind](shape, axis)
        return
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
    ("half", lambda t: t.sines.__setitem__(7, -t.sines[7])),  # one sine's sign
    ("rader", lambda t: t.h_hat.__setitem__(9, t.h_hat[9].conjugate())),  # one spectral line
    ("rader", lambda t: t.gather.__setitem__(slice(3, 5), t.gather[4:2:-1].copy()))])
def test_one_wrong_sign_is_seen(kind, spoil):
    """The checks above fail on one sign of one cosine row (split), sine (half), one line of
    h's spectrum conjugated or two gathered points exchanged (Rader)."""
    fwd, back = _errors(kind, (3, 548), 1, spoil=spoil)
    assert fwd > 1e-3, (kind, fwd, back)


def test_half_without_numpys_fft_out(monkeypatch):
    """numpy < 2 has no `out` in rfft: scipy's result is copied in, the same transform."""
    import cfcore.cosine_transform as ct

    want = _errors("half", (4, 1000), 1)
    monkeypatch.setattr(ct, "RFFT_OUT", False)
    got = _errors("half", (4, 1000), 1)
    assert got == want and got[0] < 2e-14, (got, want)


@pytest.mark.parametrize("N", [p for p in range(3, 2000) if is_odd_prime(p)][::7])
def test_generator_runs_over_the_group(N):
    """g^q (q < N - 1) is every residue 1 .. N-1 once, and its half-period representatives
    r(q) = min(g^q, N - g^q) every n in 1 .. (N-1)/2 once (the Rader index maps)."""
    g = generator(N)
    powers = [pow(g, q, N) for q in range(N - 1)]
    assert sorted(powers) == list(range(1, N)), (N, g)
    reps = sorted(min(p, N - p) for p in powers[:(N - 1) // 2])
    assert reps == list(range(1, (N + 1) // 2)), (N, g)


def test_primality_by_trial_division():
    """Against a sieve up to 5000 (2 is not an odd prime)."""
    sieve = np.ones(5001, dtype=bool)
    sieve[:2] = False
    for p in range(2, 71):
        sieve[p * p::p] = False
    want = [n for n in range(5001) if sieve[n] and n != 2]
    assert [n for n in range(5001) if is_odd_prime(n)] == want


def test_rader_without_numpys_fft_out(monkeypatch):
    """numpy < 2 has no `out` in fft: the product is formed in a new array, same values."""
    import cfcore.rader_cosine as rc

    want = _errors("rader", (4, 548), 1)
    monkeypatch.setattr(rc, "RFFT_OUT", False)
    got = _errors("rader", (4, 548), 1)
    assert max(got) < 2e-14 and np.allclose(got, want, rtol=0, atol=1e-15), (got, want)


def test_half_is_left_out_where_its_fft_is_bluestein():
    """Where pocketfft's FFT of N points goes the Bluestein way the half path's round trip
    reached 1.2e-13 (m = 934, N = 3 311; the sweep of chosen lengths above failed there)."""
    blue = [m for m in range(3, HALF_MAX + 1) if bluestein(m - 1)]
    assert 934 in blue and 548 in blue and 1000 not in blue, blue[:5]
    assert not [m for m in blue if cheapest(m) == "half"]


@pytest.mark.parametrize("kind", sorted(KINDS))
@pytest.mark.parametrize("shape,axis", [((7, 548), 1), ((8, 44, 5), 1)])
def test_blocks_with_a_remainder(monkeypatch, kind, shape, axis):
    """Blocks of 3 batch entries over 7 or 8 (the last block short), rows and a middle axis:
    the other checks run one block only (3 rows), the 548^2 lattice five (119 rows, 72 last)."""
    import cfcore.cosine_transform as ct
    import cfcore.rader_cosine as rc

    size = 3 * shape[axis] * int(np.prod(shape[axis + 1:]))
    monkeypatch.setattr(ct, "BLOCK", size)
    monkeypatch.setattr(rc, "BLOCK", size)
    assert KINDS[kind](shape, axis).block == 3
    fwd, back = _errors(kind, shape, axis, seed=3)
    assert fwd < 2e-14 and back < 1e-13, (kind, shape, fwd, back)


# the Rader lengths above the 3..1100 of CHOSEN (cheapest sends 133 of 1101..2101 there);
# uncompiled (CFHEAT_NUMBA=0, never chosen) every tenth: the same code, interpreted
PRIMES = [p for p in range(3, 2101) if is_odd_prime(p)]


def test_rader_at_every_prime_to_2100():
    """Every odd prime N <= 2100 (316, 0.45 s compiled): within 2e-14 of pocketfft's modes
    and 1e-13 of the round trip (worst measured 2.2e-15 and 2.8e-15)."""
    worst = (0.0, 0.0, 0)
    for N in PRIMES if AVAILABLE else PRIMES[::10]:
        fwd, back = _errors("rader", (2, N + 1), 1, seed=N)
        worst = max(worst, (fwd, back, N))
        assert fwd < 2e-14 and back < 1e-13, (N, fwd, back)
    assert worst[0] > 0.0, worst  # a comparison was made


def test_split_above_1100():
    """Every 40th length in 1101..2101 that `cheapest` sends to the split, and the last (211
    of them compiled, all within 1.8e-15 measured; each builds four cosine matrices of up to
    1051^2, 0.1 s at 2000)."""
    chosen = [m for m in range(1101, 2102) if PICKS[m] == "split"]
    assert len(chosen) > 100 and chosen[-1] > 2000, (len(chosen), chosen[-3:])
    for m in chosen[::40] + chosen[-1:]:
        fwd, back = _errors("split", (2, m), 1, seed=m)
        assert fwd < 2e-14 and back < 1e-13, (m, fwd, back)


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_a_reshape_that_copies_is_refused(kind):
    """A Fortran-order (5, 6, 548) along axis 2 cannot be seen as (30, 548, 1) without a copy:
    the writes went into it and the array came back untouched (error 1.0), now refused;
    a Fortran-order (30, 548), seen as (30, 548, 1) in place, is transformed as before."""
    x = np.asfortranarray(np.random.default_rng(5).standard_normal((5, 6, 548)))
    t = KINDS[kind](x.shape, 2)
    with pytest.raises(ValueError, match="C-order"):
        t.inverse(fft.dct(x, type=1, axis=2), np.asfortranarray(np.empty(x.shape)))
    if kind != "split":  # the split's forward writes into a buffer of its own
        with pytest.raises(ValueError, match="C-order"):
            t.forward(x)
    y = np.asfortranarray(x[0])
    s = KINDS[kind](y.shape, 1)
    back = s.inverse(s.forward(y.copy(order="F")).copy(), np.asfortranarray(np.empty(y.shape)))
    assert np.abs(back - y).max() < 1e-13 * np.abs(y).max(), np.abs(back - y).max()


@pytest.mark.parametrize("kind", ["half", "rader", "split"])
@pytest.mark.parametrize("shape,axis", [((7, 548), 1), ((3, 44, 5), 1)])
def test_inverse_in_place(kind, shape, axis):
    """`inverse(g, g)` (the lattice solve's use: the modes written back as points into the
    same array) equals the inverse into a fresh array, bit for bit."""
    g = np.random.default_rng(7).standard_normal(shape)
    t = KINDS[kind](shape, axis)
    want = t.inverse(g, np.empty(shape)).copy()
    got = t.inverse(g, g)
    assert got is not want and np.shares_memory(got, g) and np.array_equal(got, want), (
        np.abs(got - want).max())


@pytest.mark.parametrize("shape,axis", [((7, 109), 1), ((3, 44, 5), 1), ((9, 8, 12), 2)])
def test_split_forward_in_place_equals_its_buffered_forward(monkeypatch, shape, axis):
    """The split's forward writes the modes into x (IN_PLACE: 8.5 against 11.0 ns a point on
    a 109^3 box's rows), the same values bit for bit as into a buffer of its own."""
    import cfcore.cosine_transform as ct

    x = np.random.default_rng(3).standard_normal(shape)
    monkeypatch.setattr(ct, "IN_PLACE", False)
    buffered = SplitCosine(shape, axis)
    want = buffered.forward(x).copy()
    assert not np.shares_memory(want, x)
    monkeypatch.setattr(ct, "IN_PLACE", True)
    y = x.copy()
    got = SplitCosine(shape, axis).forward(y)
    assert np.shares_memory(got, y) and np.array_equal(got, want), np.abs(got - want).max()
