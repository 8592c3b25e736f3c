"""Temperature-dependent material properties: a number, an expression of T, or a table.

A property p(T) (k, c or tau in the scene file, docs/output-contract.md#scene-file) is

    k = 45.0                                  a constant
    k = "1 + 0.01*T"                          an expression of T (the grammar of
                                              `cfcore.timefunc` in the variable T)
    k = { T = [300, 800], values = [50, 30] } piecewise linear, constant beyond the ends

evaluated on arrays of nodal or quadrature temperatures with its exact derivative dp/dT
(the Newton step's tangent, `cfcore.newton`). The enthalpy H(T) = int_{T_ref}^T c(s) ds
gives the stored energy int rho H(T) dV of a body with c(T) (the enthalpy form): exact for
a table (piecewise quadratic), composite Gauss-Legendre (8 panels of 8 points on
[T_ref, T]) for an expression.
No Python eval: the parser is `cfcore.timefunc._Parser` with numpy functions.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from cfcore.material import Material
from cfcore.scene import SceneError
from cfcore.timefunc import _Parser, _reason


def _np1(f, df):
    """A numpy function of one node (value, rate) with its chain-rule derivative."""
    return lambda p: (f(p[0]), df(p[0]) * p[1])


def _extreme(pick, args):
    """min/max of nodes; the derivative of the picked one (the mean of both at a tie)."""
    f = args[0][0]
    for a in args[1:]:
        f = pick(f, a[0])
    d = np.zeros(np.broadcast(*[a[0] for a in args]).shape)
    count = np.zeros_like(d)
    for a in args:
        hit = np.asarray(a[0] == f, dtype=float)
        d = d + hit * a[1]
        count = count + hit
    return f, d / count


FUNCTIONS = {
    "exp": (1, _np1(np.exp, np.exp)),
    "log": (1, _np1(np.log, lambda x: 1.0 / x)),
    "sin": (1, _np1(np.sin, np.cos)),
    "cos": (1, _np1(np.cos, lambda x: -np.sin(x))),
    "tanh": (1, _np1(np.tanh, lambda x: 1.0 - np.tanh(x) ** 2)),
    "sqrt": (1, _np1(np.sqrt, lambda x: 0.5 / np.sqrt(x))),
    "abs": (1, _np1(np.abs, np.sign)),
    "step": (1, lambda p: (np.where(p[0] >= 0.0, 1.0, 0.0), 0.0 * p[0])),
    "min": (-2, lambda *a: _extreme(np.minimum, a)),
    "max": (-2, lambda *a: _extreme(np.maximum, a)),
}


def _pow(a, b):
    """u^v with d(u^v) = u^v (v' ln u + v u' / u); a constant exponent needs no log."""
    def node(T):
        (u, du), (v, dv) = a(T), b(T)
        f = np.power(u, v)
        if np.all(np.asarray(dv) == 0.0):
            return f, v * np.power(u, v - 1.0) * du
        return f, f * (dv * np.log(u) + v * du / u)
    return node


class PropertyRangeError(SceneError):
    """A T-dependent property not > 0 at the temperatures of a run (one line: a scene error
    wherever it surfaces; inside a step `cfcore.newton` adds the step and time)."""


GAUSS = np.polynomial.legendre.leggauss(8)
PANELS = 8  # 64 points: smooth c to round-off; a kink (min, max) inside: 1.3e-5 measured


@dataclass(frozen=True)
class Property:
    """p(T) from a constant, an expression `text` or a table (`temperatures`, `values`)."""

    constant: float | None = None
    text: str = ""
    temperatures: tuple[float, ...] = ()
    values: tuple[float, ...] = ()
    _node: Callable | None = field(default=None, compare=False, repr=False)

    @classmethod
    def parse(cls, data, key: str) -> Property:
        """A scene-file value: number, expression string of T or {T = [...], values = [...]}."""
        if isinstance(data, bool):
            raise SceneError(f"{key} must be a number, an expression of T or a table, "
                             f"got {data!r}")
        if isinstance(data, int | float):
            return cls(constant=float(data))
        if isinstance(data, str):
            node = _Parser(data, key, var="T", functions=FUNCTIONS, power=_pow).parse()
            return cls(text=data, _node=node)
        if isinstance(data, dict):
            extra = sorted(set(data) - {"T", "values"})
            if extra:
                raise SceneError(f"unknown key '{key}.{extra[0]}' (a table has T and values)")
            T, v = data.get("T"), data.get("values")
            if not isinstance(T, list) or not isinstance(v, list) or not T or len(T) != len(v):
                raise SceneError(f"{key} needs T = [...] and as many values (at least one)")
            if not all(isinstance(x, int | float) and not isinstance(x, bool) and
                       math.isfinite(x) for x in T + v):
                raise SceneError(f"{key}: table entries must be finite numbers")
            if any(b <= a for a, b in zip(T[:-1], T[1:], strict=True)):
                raise SceneError(f"{key}.T must be strictly increasing, got {T}")
            return cls(temperatures=tuple(map(float, T)), values=tuple(map(float, v)))
        raise SceneError(f"{key} must be a number, an expression of T or a table, got "
                         f"{type(data).__name__}")

    @property
    def is_constant(self) -> bool:
        """True for a plain number."""
        return self.constant is not None

    def evaluate(self, T) -> tuple[np.ndarray, np.ndarray]:
        """(p(T), dp/dT(T)) on an array of temperatures (floating-point errors raise)."""
        T = np.asarray(T, dtype=float)
        if self.constant is not None:
            return np.full(T.shape, self.constant), np.zeros(T.shape)
        if self.text:
            node = self._node or _Parser(self.text, "property", "T", FUNCTIONS, _pow).parse()
            object.__setattr__(self, "_node", node)
            with np.errstate(all="raise"):
                f, df = node(T)
            return np.broadcast_to(f, T.shape).astype(float), \
                np.broadcast_to(df, T.shape).astype(float)
        ts, vs = np.asarray(self.temperatures), np.asarray(self.values)
        slopes = np.concatenate([[0.0], np.diff(vs) / np.diff(ts), [0.0]]) if len(ts) > 1 \
            else np.zeros(2)
        return np.interp(T, ts, vs), slopes[np.searchsorted(ts, T, side="right")]

    def __call__(self, T) -> np.ndarray:
        """p(T); a varying property that is not > 0 there raises `PropertyRangeError` (k, c
        and tau are checked at the initial state only, and a run may leave that range: a
        tau(T) at -0.36 s ran on without a word before, review of issue 16)."""
        p = self.evaluate(T)[0]
        if self.constant is None and p.size and not np.all(p > 0.0):  # NaN too
            i = int(np.argmin(np.where(np.isnan(p), -np.inf, p)))
            raise PropertyRangeError(f"{self.text or 'the table'!r} = {p.flat[i]:g} at T = "
                                     f"{np.asarray(T, float).flat[i]:g}, must stay > 0")
        return p

    def check(self, T, key: str) -> None:
        """p finite and > 0 at the temperatures T (the initial state): else a one-line error."""
        what = self.text or "the table"
        try:
            p, dp = self.evaluate(T)
        except (FloatingPointError, ZeroDivisionError, ValueError, OverflowError) as err:
            why = "division by zero" if "divide by zero" in str(err) else _reason(err)
            raise SceneError(f"{key}: {what!r} cannot be evaluated at the initial "
                             f"temperature ({why})") from None
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(dp))):
            raise SceneError(f"{key}: {what!r} is not finite at the initial temperature")
        if np.any(p <= 0.0):
            i = int(np.argmin(p))
            raise SceneError(f"{key} must be > 0, got {p.flat[i]:g} at T = "
                             f"{np.asarray(T, float).flat[i]:g}")

    def integral(self, T_ref: float, T) -> np.ndarray:
        """int_{T_ref}^T p(s) ds (the enthalpy for p = c)."""
        T = np.asarray(T, dtype=float)
        if self.constant is not None:
            return self.constant * (T - T_ref)
        if not self.text:
            return _table_integral(np.asarray(self.temperatures), np.asarray(self.values),
                                   T_ref, T)
        x, w = GAUSS  # on PANELS equal panels of [T_ref, T]
        width = (T - T_ref) / PANELS
        s = T_ref + width[..., None] * (np.arange(PANELS)[:, None] + 0.5 * (1.0 + x)).ravel()
        return 0.5 * width * (self.evaluate(s)[0] @ np.tile(w, PANELS))

    def to_data(self):
        """The scene-file form."""
        if self.constant is not None:
            return self.constant
        if self.text:
            return self.text
        return {"T": list(self.temperatures), "values": list(self.values)}


def _table_integral(ts, vs, a: float, T: np.ndarray) -> np.ndarray:
    """Exact integral of the piecewise-linear table (constant ends) from a to T."""
    def prim(x):  # primitive from ts[0]: linear pieces, constant tails
        x = np.asarray(x, dtype=float)
        out = np.where(x < ts[0], vs[0] * (x - ts[0]), 0.0)
        for j in range(len(ts) - 1):
            lo, hi = ts[j], ts[j + 1]
            y = np.clip(x, lo, hi)
            slope = (vs[j + 1] - vs[j]) / (hi - lo)
            out = out + vs[j] * (y - lo) + 0.5 * slope * (y - lo) ** 2
        return out + np.where(x > ts[-1], vs[-1] * (x - ts[-1]), 0.0)

    return prim(T) - prim(a)


@dataclass(frozen=True)
class VariableMaterial(Material):
    """A `Material` whose k, c and/or tau depend on T; k, c, tau hold their values at `T_ref`
    (the initial temperature), so every constant-property quantity (alpha, Mach) is defined."""

    k_of_T: Property | None = None
    c_of_T: Property | None = None
    T_ref: float = 0.0
    tau_of_T: Property | None = None

    def conductivity(self) -> Property:
        """k(T) (a constant property when only c varies)."""
        return self.k_of_T or Property(constant=self.k)

    def capacity(self) -> Property:
        """c(T) (a constant property when only k varies)."""
        return self.c_of_T or Property(constant=self.c)

    def relaxation(self) -> Property:
        """tau(T) (a constant property when tau is a number)."""
        return self.tau_of_T or Property(constant=self.tau)


@dataclass(frozen=True)
class StepProperties:
    """k(T), c(T), tau(T) and the reference temperature a nonlinear step evaluates: those of a
    `VariableMaterial`, constant properties of any other material (T_ref its initial T)."""

    k: Property
    c: Property
    tau: Property
    T_ref: float

    @classmethod
    def of(cls, mat: Material, T_initial: float) -> StepProperties:
        """The properties of `mat` (see the class docstring)."""
        if isinstance(mat, VariableMaterial):
            return cls(mat.conductivity(), mat.capacity(), mat.relaxation(), mat.T_ref)
        return cls(Property(constant=mat.k), Property(constant=mat.c),
                   Property(constant=mat.tau), float(T_initial))


def variable(material: Material) -> bool:
    """True when a material has a T-dependent k, c or tau."""
    return isinstance(material, VariableMaterial) and (
        material.k_of_T is not None or material.c_of_T is not None
        or material.tau_of_T is not None)


def _varying(p) -> Property | None:
    return p if isinstance(p, Property) and not p.is_constant else None


def _at(p, T_ref: float) -> float:
    return float(p(T_ref)[()]) if isinstance(p, Property) else float(p)


def make_material(k, c, rho: float, tau, F_T: float, T_ref: float) -> Material:
    """A `Material` for constants, else a `VariableMaterial` (k, c, tau: float or `Property`).

    tau(T) needs the relaxing flux (F_T < 1); it is checked > 0 at T_ref like k and c."""
    k_p, c_p, tau_p = _varying(k), _varying(c), _varying(tau)
    for key, p in (("material.k", k_p), ("material.c", c_p), ("material.tau", tau_p)):
        if p is not None:
            p.check(np.array([T_ref]), key)
    k0, c0, tau0 = _at(k, T_ref), _at(c, T_ref), _at(tau, T_ref)
    if k_p is None and c_p is None and tau_p is None:
        return Material(k0, rho, c0, tau0, F_T)
    if tau_p is not None and F_T >= 1.0:
        raise SceneError("material.tau: a T-dependent tau needs the relaxing flux (F_T < 1); "
                         "with F_T = 1 the model is Fourier and tau has no effect")
    return VariableMaterial(k0, rho, c0, tau0, F_T, k_p, c_p, float(T_ref), tau_p)
