"""Expressions of (x, y, z, t) evaluated on arrays of points: a user's source profile g.

The grammar, tokens, constants and function names are those of `cfcore.timefunc` (a small
recursive-descent parser, never Python's eval), with the variables x, y, z (the point's
offset from the source's current centre [m]) and t [s]:

    expr  := term (("+" | "-") term)*          term  := unary (("*" | "/") unary)*
    unary := ("+" | "-") unary | power          power := atom (("^" | "**") unary)?
    atom  := number | x | y | z | t | pi | e | name "(" expr ("," expr)* ")" | "(" expr ")"

Each node maps an environment {x, y, z, t} of numpy arrays to an array, so one call
evaluates the profile on every point within the source's reach. Errors are one-line
`SceneError`s naming the key.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from cfcore.scene import SceneError
from cfcore.timefunc import CONSTANTS, TokenCursor

Value = np.ndarray | float  # a node's value: per point, or one number (a constant, t)
Env = dict[str, Value]
Node = Callable[[Env], Value]
VARIABLES = ("x", "y", "z", "t")


def _step(a):
    return np.where(np.asarray(a) >= 0.0, 1.0, 0.0)


FUNCTIONS: dict[str, tuple[int, Callable]] = {
    "exp": (1, np.exp), "log": (1, np.log), "sin": (1, np.sin), "cos": (1, np.cos),
    "tanh": (1, np.tanh), "sqrt": (1, np.sqrt), "abs": (1, np.abs), "step": (1, _step),
    "min": (-2, lambda *a: np.minimum.reduce(np.broadcast_arrays(*a))),
    "max": (-2, lambda *a: np.maximum.reduce(np.broadcast_arrays(*a))),
}
BINARY = {"+": np.add, "-": np.subtract, "*": np.multiply, "/": np.divide}


class _Parser(TokenCursor):
    """Recursive descent over `cfcore.timefunc`'s tokens, building array closures."""

    def parse(self) -> Node:
        node = self.binary(("+", "-"), self.term)
        if self.peek() is not None:
            self.fail(f"unexpected {self.peek()!r}")
        return node

    def binary(self, ops, operand) -> Node:
        node = operand()
        while self.peek() in ops:
            fn, lhs, rhs = BINARY[self.take()], node, operand()
            node = (lambda f, a, b: lambda env: f(a(env), b(env)))(fn, lhs, rhs)
        return node

    def term(self) -> Node:
        return self.binary(("*", "/"), self.unary)

    def unary(self) -> Node:
        if self.peek() in ("+", "-"):
            op, arg = self.take(), self.unary()
            return arg if op == "+" else (lambda env: -arg(env))
        base = self.atom()
        if self.peek() in ("^", "**"):
            self.take()
            exponent = self.unary()
            return lambda env: np.power(base(env), exponent(env))
        return base

    def atom(self) -> Node:
        tok = self.take()
        if tok[0].isdigit() or tok[0] == ".":
            value = float(tok)
            return lambda env: value
        if tok == "(":
            node = self.binary(("+", "-"), self.term)
            self.take(")")
            return node
        if tok in VARIABLES:
            return lambda env: env[tok]
        if tok in CONSTANTS:
            value = CONSTANTS[tok]
            return lambda env: value
        if tok in FUNCTIONS:
            return self.call(tok)
        if tok[0].isalpha() or tok[0] == "_":
            self.fail(f"unknown name {tok!r} (allowed: "
                      f"{', '.join([*VARIABLES, *CONSTANTS, *FUNCTIONS])})")
        return self.fail(f"unexpected {tok!r}")

    def call(self, name: str) -> Node:
        arity, fn = FUNCTIONS[name]
        self.take("(")
        args = [self.binary(("+", "-"), self.term)]
        while self.peek() == ",":
            self.take()
            args.append(self.binary(("+", "-"), self.term))
        self.take(")")
        if (arity > 0 and len(args) != arity) or (arity < 0 and len(args) < -arity):
            want = f"{arity}" if arity > 0 else f"at least {-arity}"
            self.fail(f"{name}() takes {want} argument(s), got {len(args)}")
        return lambda env: fn(*(a(env) for a in args))


def parse(text: str, key: str) -> Node:
    """The expression as a function of an environment {x, y, z, t} (SceneError if bad)."""
    if not text.strip():
        raise SceneError(f"{key} must be a non-empty expression of x, y, z, t")
    return _Parser(text, key).parse()


def evaluate(node: Node, rel: np.ndarray, t: float) -> np.ndarray:
    """g at offsets rel (N, d) from the centre at time t, as a float array (N,)."""
    rel = np.atleast_2d(rel)
    env: Env = {"t": float(t)}
    for k, name in enumerate(("x", "y", "z")):
        env[name] = rel[:, k] if k < rel.shape[1] else np.zeros(rel.shape[0])
    with np.errstate(all="ignore"):
        g = np.broadcast_to(np.asarray(node(env), dtype=float), (rel.shape[0],))
    return np.array(g, dtype=float)


def check(text: str, key: str, rel: np.ndarray, t: float = 0.0) -> None:
    """SceneError unless g is finite and >= 0 at the offsets rel at time t."""
    g = evaluate(parse(text, key), rel, t)
    bad = ~np.isfinite(g)
    if bad.any():
        raise SceneError(f"{key}: {text!r} is not finite at {int(bad.sum())} point(s) at "
                         f"t = {t:g} (e.g. offset {list(np.round(rel[bad][0], 12))})")
    if (g < 0.0).any():
        raise SceneError(f"{key}: {text!r} is negative at {int((g < 0).sum())} point(s) at "
                         f"t = {t:g}: a source profile must be >= 0")


__all__ = ["FUNCTIONS", "VARIABLES", "check", "evaluate", "parse"]
