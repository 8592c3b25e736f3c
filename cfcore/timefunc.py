"""Scene data as functions of time: expression strings of t and piecewise-linear tables.

A boundary `value` or a source `power` may be a number, an expression string such as
"100*min(t/0.1, 1)", or a table {t = [t_0, ...], values = [f_0, ...]} (linear between the
knots, constant beyond the ends). Expressions are parsed by a small recursive-descent
grammar, never by Python's eval:

    expr  := term (("+" | "-") term)*          term  := unary (("*" | "/") unary)*
    unary := ("+" | "-") unary | power          power := atom (("^" | "**") unary)?
    atom  := number | "t" | "pi" | "e" | name "(" expr ("," expr)* ")" | "(" expr ")"

with the functions in `FUNCTIONS` (step(x) = 1 for x >= 0, else 0). Every node also gives
its exact derivative in t, so a time-dependent temperature has exact rates g'(t) (the
constraint rates of `cfcore.march`). Errors are one-line `SceneError`s naming the key.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NoReturn

import numpy as np

from cfcore.scene import SceneError

Node = Callable[[float], tuple[float, float]]  # t -> (f(t), f'(t))


def _d1(f, df):  # a function of one argument (value, rate) with its derivative (chain rule)
    return lambda p: (f(p[0]), _safe(df, p[0]) * p[1] if p[1] else 0.0)


def _safe(df, x: float) -> float:
    """A derivative that is infinite at x (sqrt at 0): inf, so only a rate that is used fails."""
    try:
        return df(x)
    except ZeroDivisionError:
        return math.inf


FUNCTIONS: dict[str, tuple[int, Callable]] = {
    "exp": (1, _d1(math.exp, math.exp)),
    "log": (1, _d1(math.log, lambda x: 1.0 / x)),
    "sin": (1, _d1(math.sin, math.cos)),
    "cos": (1, _d1(math.cos, lambda x: -math.sin(x))),
    "tanh": (1, _d1(math.tanh, lambda x: 1.0 - math.tanh(x) ** 2)),
    "sqrt": (1, _d1(math.sqrt, lambda x: 0.5 / math.sqrt(x))),
    "abs": (1, _d1(abs, lambda x: math.copysign(1.0, x))),
    "step": (1, lambda p: (1.0 if p[0] >= 0.0 else 0.0, 0.0)),
    "min": (-2, lambda *a: _extreme(min, a)),
    "max": (-2, lambda *a: _extreme(max, a)),
}


def _extreme(pick, args):
    """min/max with, at a tie (a kink), the mean of the tied rates: the same rate a table
    gives at its knots, the mean of the two slopes."""
    f = pick(p[0] for p in args)
    rates = [p[1] for p in args if p[0] == f]
    return f, sum(rates) / len(rates)
CONSTANTS = {"pi": math.pi, "e": math.e}
TOKEN = re.compile(r"\s*(?:(\d+\.?\d*(?:[eE][+-]?\d+)?|\.\d+(?:[eE][+-]?\d+)?)|"
                   r"([A-Za-z_]\w*)|(\*\*|[-+*/^(),]))")


def _tokens(text: str, key: str) -> list[str]:
    out, pos = [], 0
    while pos < len(text):
        m = TOKEN.match(text, pos)
        if m is None:
            if text[pos:].strip() == "":
                break
            raise SceneError(f"{key}: unexpected {text[pos:].strip()[0]!r} in {text!r}")
        out.append(m.group(m.lastindex or 0))
        pos = m.end()
    return out


class TokenCursor:
    """A cursor over an expression's tokens with the one-line errors every parser here
    raises (`_Parser` below, `cfcore.space_expr`)."""

    def __init__(self, text: str, key: str) -> None:
        self.text, self.key = text, key
        self.toks, self.i = _tokens(text, key), 0

    def fail(self, what: str) -> NoReturn:
        """A one-line SceneError naming the key and the text."""
        raise SceneError(f"{self.key}: {what} in {self.text!r}")

    def peek(self) -> str | None:
        """The next token, or None at the end."""
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self, expected: str | None = None) -> str:
        """Consume the next token (which must be `expected` when given)."""
        tok = self.peek()
        if tok is None:
            return self.fail("unexpected end" + (f" (expected {expected!r})" if expected else ""))
        if expected is not None and tok != expected:
            self.fail(f"expected {expected!r}, got {tok!r}")
        self.i += 1
        return tok


class _Parser(TokenCursor):
    """The grammar above in one variable (`var`, t by default) over a function table
    (`functions`) and power node (`power`): `cfcore.properties` parses expressions of T
    with numpy versions of both."""

    def __init__(self, text: str, key: str, var: str = "t", functions=None,
                 power=None) -> None:
        super().__init__(text, key)
        self.var, self.functions = var, FUNCTIONS if functions is None else functions
        self.pow = _pow if power is None else power

    def parse(self) -> Node:
        node = self.expr()
        if self.peek() is not None:
            self.fail(f"unexpected {self.peek()!r}")
        return node

    def expr(self) -> Node:
        node = self.term()
        while self.peek() in ("+", "-"):
            op, rhs, lhs = self.take(), self.term(), node
            node = _add(lhs, rhs) if op == "+" else _sub(lhs, rhs)
        return node

    def term(self) -> Node:
        node = self.unary()
        while self.peek() in ("*", "/"):
            op, rhs, lhs = self.take(), self.unary(), node
            node = _mul(lhs, rhs) if op == "*" else _div(lhs, rhs)
        return node

    def unary(self) -> Node:
        if self.peek() in ("+", "-"):
            op, arg = self.take(), self.unary()
            return arg if op == "+" else _neg(arg)
        return self.power()

    def power(self) -> Node:
        base = self.atom()
        if self.peek() in ("^", "**"):
            self.take()
            return self.pow(base, self.unary())
        return base

    def atom(self) -> Node:
        tok = self.take()
        if tok[0].isdigit() or tok[0] == ".":
            x = float(tok)
            return lambda t: (x, 0.0)
        if tok == "(":
            node = self.expr()
            self.take(")")
            return node
        if tok == self.var:
            return lambda t: (t, 1.0)
        if tok in CONSTANTS:
            x = CONSTANTS[tok]
            return lambda t: (x, 0.0)
        if tok in self.functions:
            return self.call(tok)
        if tok[0].isalpha() or tok[0] == "_":
            names = ", ".join([self.var, *CONSTANTS, *self.functions])
            self.fail(f"unknown name {tok!r} (allowed: {names})")
        return self.fail(f"unexpected {tok!r}")

    def call(self, name: str) -> Node:
        arity, fn = self.functions[name]
        self.take("(")
        args = [self.expr()]
        while self.peek() == ",":
            self.take()
            args.append(self.expr())
        self.take(")")
        if (arity > 0 and len(args) != arity) or (arity < 0 and len(args) < -arity):
            want = f"{arity}" if arity > 0 else f"at least {-arity}"
            self.fail(f"{name}() takes {want} argument(s), got {len(args)}")
        if arity == 1:
            return lambda t: fn(args[0](t))
        return lambda t: fn(*(a(t) for a in args))


def _neg(a: Node) -> Node:
    def node(t):
        u, du = a(t)
        return -u, -du
    return node


def _add(a: Node, b: Node) -> Node:
    def node(t):
        (u, du), (v, dv) = a(t), b(t)
        return u + v, du + dv
    return node


def _sub(a: Node, b: Node) -> Node:
    def node(t):
        (u, du), (v, dv) = a(t), b(t)
        return u - v, du - dv
    return node


def _mul(a: Node, b: Node) -> Node:
    def node(t):
        (u, du), (v, dv) = a(t), b(t)
        return u * v, du * v + u * dv
    return node


def _div(a: Node, b: Node) -> Node:
    def node(t):
        (u, du), (v, dv) = a(t), b(t)
        return u / v, (du * v - u * dv) / (v * v)
    return node


def _pow(a: Node, b: Node) -> Node:
    def node(t):
        (u, du), (v, dv) = a(t), b(t)
        f = u**v
        if isinstance(f, complex):
            raise ValueError("a negative number to a fractional power")
        dlog = dv * math.log(u) if dv != 0.0 else 0.0  # d/dt u^v = u^v (v' ln u + v u'/u)
        if du == 0.0 and dlog == 0.0:
            return f, 0.0
        try:
            df = v * u ** (v - 1.0) * du if dlog == 0.0 else f * (dlog + v * du / u)
        except ZeroDivisionError:  # t^0.5 at t = 0
            df = math.inf
        return f, df
    return node


@dataclass(frozen=True)
class TimeFunction:
    """f(t) from an expression `text`, or from a table (`times`, `values`); `at` and `rate`.

    Equality is by the definition (the text or the table), so scenes compare as data.
    """

    text: str = ""
    times: tuple[float, ...] = ()
    values: tuple[float, ...] = ()
    _node: Node | None = field(default=None, compare=False, repr=False)

    @classmethod
    def parse(cls, text: str, key: str, rate: bool = False) -> TimeFunction:
        """Parse an expression of t and check it (and with rate=True its rate: a prescribed
        temperature's g'(t) enters the load) is finite at t = 0."""
        f = cls(text=text, _node=_Parser(text, key).parse())
        f.check(0.0, key, rate)
        return f

    @classmethod
    def table(cls, times, values, key: str) -> TimeFunction:
        """A piecewise-linear table; times strictly increasing, as many values as times."""
        if len(times) == 0 or len(times) != len(values):
            raise SceneError(f"{key} needs as many values as times (at least one), got "
                             f"{len(times)} times and {len(values)} values")
        if any(b <= a for a, b in zip(times[:-1], times[1:], strict=True)):
            raise SceneError(f"{key}.t must be strictly increasing, got {list(times)}")
        return cls(times=tuple(float(x) for x in times), values=tuple(float(x) for x in values))

    def check(self, t: float, key: str, rate: bool = False) -> None:
        """Raise SceneError naming `key` unless f(t) (and f'(t) if `rate`) is finite."""
        try:
            f, df = self.evaluate(t)
        except (ZeroDivisionError, ValueError, OverflowError) as err:
            raise SceneError(f"{key}: {self.text!r} cannot be evaluated at t = {t:g} "
                             f"({_reason(err)})") from None
        if not math.isfinite(f):
            raise SceneError(f"{key}: {self.text!r} is not finite at t = {t:g}")
        if rate and not math.isfinite(df):
            raise SceneError(f"{key}: the rate of {self.text!r} is not finite at t = {t:g} "
                             "(a prescribed temperature needs a finite d/dt)")

    def evaluate(self, t: float) -> tuple[float, float]:
        """(f(t), f'(t)); tables: the segment's slope (0 beyond the ends; at a knot t > 0 the
        mean of the slopes either side, as a central difference gives; at t = 0 the right one,
        the data starting there)."""
        t = float(t)
        if self._node is not None:
            f, df = self._node(t)
            return float(f), float(df)
        if self.text:  # built without parsing (e.g. by dataclasses.replace): parse now
            object.__setattr__(self, "_node", _Parser(self.text, "value").parse())
            return self.evaluate(t)
        ts, vs = self.times, self.values
        slopes = np.concatenate([[0.0], np.diff(vs) / np.diff(ts), [0.0]])
        j = int(np.searchsorted(ts, t, side="right"))  # slopes[j]: the segment holding t
        rate = slopes[j]
        if j and ts[j - 1] == t and t > 0.0:  # a knot after the start: the mean slope
            rate = 0.5 * (slopes[j - 1] + slopes[j])
        return float(np.interp(t, ts, vs)), float(rate)

    def at(self, t: float) -> float:
        """f(t); NaN where an expression cannot be evaluated (the stepper then stops)."""
        try:
            return self.evaluate(t)[0]
        except (ZeroDivisionError, ValueError, OverflowError):
            return math.nan

    def rate(self, t: float) -> float:
        """f'(t) (exact: symbolic for expressions, the segment slope for tables)."""
        try:
            return self.evaluate(t)[1]
        except (ZeroDivisionError, ValueError, OverflowError):
            return math.nan

    def integral(self, a: float, b: float) -> float:
        """int_a^b f dt: exact for a table (linear pieces, constant ends), adaptive quadrature
        (scipy quad, breaks at nothing known) for an expression."""
        if b <= a:
            return 0.0
        if self.text:
            from scipy.integrate import quad

            value, _ = quad(self.at, a, b, limit=400, epsabs=1e-13 * (b - a), epsrel=1e-11)
            return float(value)
        knots = [a] + [x for x in self.times if a < x < b] + [b]
        vals = [self.at(x) for x in knots]
        return float(sum(0.5 * (v0 + v1) * (t1 - t0) for t0, t1, v0, v1
                         in zip(knots[:-1], knots[1:], vals[:-1], vals[1:], strict=True)))

    def __float__(self) -> float:
        raise TypeError("a value varying in time has no single number: use at(t)")

    def to_data(self) -> str | dict:
        """The scene-file form: the expression text or {t = [...], values = [...]}."""
        return self.text if self.text else {"t": list(self.times), "values": list(self.values)}


def _reason(err: Exception) -> str:
    if isinstance(err, ZeroDivisionError):
        return "division by zero"
    return str(err) or type(err).__name__


Scalar = float | TimeFunction


def value_at(x: Scalar, t: float) -> float:
    """A scene number or time function at time t."""
    return x.at(t) if isinstance(x, TimeFunction) else float(x)


def rate_at(x: Scalar, t: float) -> float:
    """The rate d/dt of a scene number (0) or time function at time t."""
    return x.rate(t) if isinstance(x, TimeFunction) else 0.0


def integral(x: Scalar, a: float, b: float) -> float:
    """int_a^b x dt of a scene number or time function (0 for b <= a)."""
    if b <= a:
        return 0.0
    return x.integral(a, b) if isinstance(x, TimeFunction) else float(x) * (b - a)
