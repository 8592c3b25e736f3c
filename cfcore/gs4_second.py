"""GS4-2 coefficients (generalized single step single solve, second-order systems).

For M a + C v + K u = F, da = a_{n+1} - a_n (thesis eqs. (34)-(37), with eq. (36)'s
lam5 dt^2 read as lam5 dt, erratum E13; Zhou & Tamma 2004):

    M (a_n + L6W1 da) + C (v_n + L4W1 dt a_n + L5W2 dt da)
      + K (u_n + L1W1 dt v_n + L2W2 dt^2 a_n + L3W3 dt^2 da) = (1 - W1) F_n + W1 F_{n+1}
    u_{n+1} = u_n + lam1 dt v_n + lam2 dt^2 a_n + lam3 dt^2 da
    v_{n+1} = v_n + lam4 dt a_n + lam5 dt da,    a_{n+1} = a_n + da

With a = 1+rho_min, b = 1+rho_max, c = 1+rho_s, p = 3+rho_min+rho_max-rho_min rho_max,
r = 2+rho_min+rho_max+rho_s-rho_min rho_max rho_s (0 <= rho_s <= rho_min <= rho_max <= 1):

    U0 family, eq. (38), `GS4SecondOrder.u0`: L1W1 = L4W1 = W1 = 1/c, L2W2 = 1/(2c),
        L3W3 = 1/(abc), L5W2 = p/(2abc), L6W1 = r/(abc), lam3 = 1/(ab), lam5 = p/(2ab)
    V0 family, eq. (40), `GS4SecondOrder.v0`: L1W1 = L4W1 = W1 = p/(2ab), L2W2 = 1/(ab),
        L3W3 = 1/(abc), L5W2 = 2/(abc), L6W1 = r/(abc), lam3 = 1/(2c), lam5 = 1/c
    derived U0-V0, `GS4SecondOrder.u0v0_derived`: eq. (40) with L5W2 = W1 lam5 = p/(2abc)

(lam1 = lam4 = 1, lam2 = 1/2 throughout). Both families have the amplification
eigenvalues {-rho_max, -rho_min, -rho_s} at Omega = omega dt -> oo; at rho_max = 1 the
derived set equals eq. (40) coefficient by coefficient. Measured (tests/cfcore/
test_gs4_thesis_sets.py, `overshoot` with damping ratio xi = 0.5, Omega = 1e6):
- eq. (40) with rho_max < 1 has first-order DISPLACEMENT overshoot under damping
  (|u_1/u_0| = 2.5e4 at (0.8, 0.5, 0.2)), as the thesis says of the V0 family; its
  characteristic polynomial differs from eq. (38)'s under damping (by 1.7e-2 at Omega = 10);
- eq. (38) with rho_max < 1 has first-order velocity overshoot (undamped and damped) and,
  damped, first-order displacement overshoot too (2.5e4);
- the derived set keeps zero-order overshoot in u AND v, damped or not (|u_1/u_0| = 0.71,
  |v_1/(omega u_0)| = 3.4e-6), with eq. (38)'s characteristic polynomial (to 3e-15) and
  spectral radius rho_max < 1 at infinity: the one set here with all three properties, so
  it stays, under its own name. Every set with rho_max = 1 keeps an eigenvalue -1.

Continuous acceleration (L6W1 = 1, Table 2's CA rows): rho_s = (1 - rho_min rho_max) /
(rho_min + rho_max + 2 rho_min rho_max) (`ca_spurious_root`; the table prints 1 rho_min
rho_max in the denominator, erratum E12); U0 at (r, r, (1-r)/(2r)) is HHT-alpha(r).

Explicit variant (eq. (42), `explicit`): L3W3 -> eta1 L3W3, L5W2 -> eta2 L5W2,
lam3 -> eta3 lam3; eta1 = eta2 = 0 leaves L6W1 M alone in the effective matrix; order 2
is kept (measured 1.99-2.01), stability is conditional (`critical_omega`: 2 for newmark
with eta3 = 0, i.e. central differences).
Adapting formula (thesis Table 4, `adapted_first_order`): M u' + K u = F runs as
M a + C v = F with C := K, K := 0, a := u', v := u and (rho_max, rho_min, rho_s) =
(1, rho_inf, rho_s) of the V0 family; it equals GS4-1 coefficient by coefficient.

Overshoot: with the consistent start dt^2 a_0 = -Omega^2 u_0 - 2 xi Omega dt v_0, U0
means u_1 bounded as Omega -> oo, V0 means v_1 / (omega u_0) bounded (`overshoot`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from cfcore.gs4 import IntegratorError, check_spectral_radii


def check_unit_interval(**values: float) -> tuple[float, ...]:
    """Validate that every named value is a finite number in [0, 1]."""
    out = []
    for key, value in values.items():
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise IntegratorError(f"{key} must be a number, got {value!r}") from None
        if not (math.isfinite(x) and 0.0 <= x <= 1.0):
            raise IntegratorError(f"{key} must lie in [0, 1], got {value!r}")
        out.append(x)
    return tuple(out)


def ca_spurious_root(rho_max: float, rho_min: float, printed: bool = False) -> float:
    """Continuous-acceleration rho_s (L6W1 = 1): (1 - m M) / (m + M + 2 m M).

    printed=True gives Table 2's formula as printed, (1 - m M) / (m + M + m M) (E12).
    """
    M, m = check_unit_interval(rho_max=rho_max, rho_min=rho_min)
    return (1.0 - m * M) / (m + M + (1.0 if printed else 2.0) * m * M)


@dataclass(frozen=True)
class GS4SecondOrder:
    """GS4-2 coefficients as data; build with `u0`, `v0`, `u0v0_derived` or
    `generalized_alpha`."""

    W1: float
    L1W1: float
    L2W2: float
    L3W3: float
    L4W1: float
    L5W2: float
    L6W1: float
    lam1: float
    lam2: float
    lam3: float
    lam4: float
    lam5: float
    family: str = ""
    rho_max: float | None = None
    rho_min: float | None = None
    rho_s: float | None = None
    eta: tuple[float, float, float] = (1.0, 1.0, 1.0)
    name: str = ""

    @classmethod
    def u0(cls, rho_max: float, rho_min: float, rho_s: float, name: str = "") -> GS4SecondOrder:
        """U0 family, thesis eq. (38)."""
        M, m, s = _check_radii(rho_max, rho_min, rho_s)
        a, b, c, p, r = _abcpr(M, m, s)
        return cls(1 / c, 1 / c, 1 / (2 * c), 1 / (a * b * c), 1 / c, p / (2 * a * b * c),
                   r / (a * b * c), 1.0, 0.5, 1 / (a * b), 1.0, p / (2 * a * b), "U0", M, m, s,
                   name=name or f"gs4-2 u0({M:g},{m:g},{s:g})")

    @classmethod
    def v0(cls, rho_max: float, rho_min: float, rho_s: float, name: str = "") -> GS4SecondOrder:
        """V0 family, thesis eq. (40) as printed."""
        M, m, s = _check_radii(rho_max, rho_min, rho_s)
        a, b, c, p, r = _abcpr(M, m, s)
        w = p / (2 * a * b)
        return cls(w, w, 1 / (a * b), 1 / (a * b * c), w, 2 / (a * b * c), r / (a * b * c),
                   1.0, 0.5, 1 / (2 * c), 1.0, 1 / c, "V0", M, m, s,
                   name=name or f"gs4-2 v0({M:g},{m:g},{s:g})")

    @classmethod
    def u0v0_derived(cls, rho_max: float, rho_min: float, rho_s: float,
                     name: str = "") -> GS4SecondOrder:
        """Eq. (40) with L5W2 = W1 lam5: zero-order u and v overshoot, damped, rho_max < 1."""
        base = cls.v0(rho_max, rho_min, rho_s)
        return replace(base, L5W2=base.W1 * base.lam5, family="U0-V0 derived",
                       name=name or f"gs4-2 u0v0-derived({base.rho_max:g},{base.rho_min:g},"
                                    f"{base.rho_s:g})")

    @classmethod
    def generalized_alpha(
        cls, alpha_m: float, alpha_f: float, beta: float, gamma: float, name: str = ""
    ) -> GS4SecondOrder:
        """Chung-Hulbert form: M a_{n+1-am} + C v_{n+1-af} + K u_{n+1-af} = F_{n+1-af}.

        alpha_m, alpha_f weight the OLD level (CH 1993 convention); Newmark updates with
        (beta, gamma). In GS4 form W1 = L1W1 = L4W1 = 1 - af, L2W2 = W1/2, L3W3 = W1 beta,
        L5W2 = W1 gamma, L6W1 = 1 - am, lam3 = beta, lam5 = gamma.
        """
        w = 1.0 - float(alpha_f)
        return cls(
            w, w, 0.5 * w, w * beta, w, w * gamma, 1.0 - float(alpha_m),
            1.0, 0.5, float(beta), 1.0, float(gamma), "generalized-alpha",
            name=name or f"generalized-alpha(am={alpha_m:g},af={alpha_f:g})",
        )

    def explicit(self, eta1: float = 0.0, eta2: float = 0.0, eta3: float = 0.0) -> GS4SecondOrder:
        """L3W3 -> eta1 L3W3, L5W2 -> eta2 L5W2, lam3 -> eta3 lam3 (eta1 = eta2 = 0: explicit)."""
        e1, e2, e3 = (float(e) for e in (eta1, eta2, eta3))
        return replace(
            self, L3W3=e1 * self.L3W3, L5W2=e2 * self.L5W2, lam3=e3 * self.lam3,
            eta=(e1, e2, e3), name=f"{self.name} eta=({e1:g},{e2:g},{e3:g})",
        )

    @property
    def is_explicit(self) -> bool:
        """True when the effective matrix is L6W1 M alone (no C or K in it)."""
        return self.L3W3 == 0.0 and self.L5W2 == 0.0

    def amplification(self, omega: float, xi: float = 0.0) -> np.ndarray:
        """3x3 amplification of (u, dt v, dt^2 a) for a + 2 xi w v + w^2 u = 0, Omega = w dt."""
        O = float(omega)
        D = self.L6W1 + 2.0 * xi * O * self.L5W2 + O * O * self.L3W3
        # dt^2 da = -(dt^2 a_n + 2 xi O (dt v_n + L4W1 dt^2 a_n)
        #            + O^2 (u_n + L1W1 dt v_n + L2W2 dt^2 a_n)) / D
        dda = -np.array([
            O * O,
            2.0 * xi * O + O * O * self.L1W1,
            1.0 + 2.0 * xi * O * self.L4W1 + O * O * self.L2W2,
        ]) / D
        base = np.array([[1.0, self.lam1, self.lam2], [0.0, 1.0, self.lam4], [0.0, 0.0, 1.0]])
        return base + np.outer([self.lam3, self.lam5, 1.0], dda)

    def eigenvalues(self, omega: float, xi: float = 0.0) -> np.ndarray:
        """Amplification eigenvalues sorted by real part."""
        ev = np.linalg.eigvals(self.amplification(omega, xi))
        return ev[np.argsort(ev.real)]

    def spectral_radius(self, omega: float, xi: float = 0.0) -> float:
        """Largest |eigenvalue| of the amplification matrix at Omega = omega dt."""
        return float(np.max(np.abs(np.linalg.eigvals(self.amplification(omega, xi)))))

    def overshoot(self, omega: float, xi: float = 0.0) -> tuple[float, float]:
        """(|u_1 / u_0|, |v_1 / (omega u_0)|) after one step from u_0 = 1, v_0 = 0, consistent a_0.

        Bounded as Omega -> oo: zero-order overshoot (U0 / V0); growing like Omega: first order.
        """
        O = float(omega)
        x1 = self.amplification(O, xi) @ np.array([1.0, 0.0, -O * O])
        return abs(float(x1[0])), abs(float(x1[1])) / O

    def characteristic_polynomial(self, omega: float, xi: float = 0.0) -> np.ndarray:
        """Coefficients [1, -A1, A2, -A3] of det(lambda I - A(Omega, xi))."""
        return np.poly(self.amplification(omega, xi))


def _abcpr(M: float, m: float, s: float) -> tuple[float, float, float, float, float]:
    return 1 + m, 1 + M, 1 + s, 3 + m + M - m * M, 2 + m + M + s - m * M * s


def _check_radii(rho_max: float, rho_min: float, rho_s: float) -> tuple[float, float, float]:
    M, m, s = check_unit_interval(rho_max=rho_max, rho_min=rho_min, rho_s=rho_s)
    if m > M:
        raise IntegratorError(f"need rho_min <= rho_max, got rho_min = {m} > rho_max = {M}")
    return M, m, s


def adapted_first_order(rho_inf: float, rho_s: float) -> GS4SecondOrder:
    """Adapting formula (thesis Table 4): GS4-2 set that runs M u' + K u = F as GS4-1.

    C := K, K := 0, a := u', v := u; V0 family (eq. (40)) at (1, rho_inf, rho_s).
    """
    r, s = check_spectral_radii(rho_inf, rho_s)
    return GS4SecondOrder.v0(1.0, r, s, name=f"gs4-2 adapted({r:g},{s:g})")


def critical_omega(scheme: GS4SecondOrder, omega_max: float = 1e8) -> float:
    """Smallest Omega = omega dt with spectral radius > 1 (undamped), inf if none below omega_max.

    Scans a logarithmic grid for a radius above 1 + 1e-6 (defective eigenvalues of the
    conservative sets scatter by ~1e-7 in double precision), then bisects the interval down
    to a radius above 1 + 1e-9.
    """
    grid = np.concatenate([[0.0], np.logspace(-3, np.log10(omega_max), 2000)])
    unstable = [scheme.spectral_radius(O) > 1.0 + 1e-6 for O in grid[1:]]
    if not any(unstable):
        return math.inf
    k = int(np.argmax(unstable)) + 1
    lo, hi = grid[k - 1], grid[k]
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if scheme.spectral_radius(mid) > 1.0 + 1e-9:
            hi = mid
        else:
            lo = mid
        if hi - lo <= 1e-14 * hi:
            break
    return float(lo)
