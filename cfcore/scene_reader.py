"""Typed reading of one TOML table: every error names its key (used by cfcore.scene_file)."""

from __future__ import annotations

import builtins
import math
from difflib import get_close_matches

from cfcore.scene import SceneError

_REQUIRED = object()


def fmt(x: float) -> str:
    """A number as a message shows it: -1 rather than -1.0."""
    return f"{x:g}"


class Reader:
    """One TOML table: typed getters whose errors name the key; unknown keys rejected at once."""

    def __init__(self, data, where: str, known) -> None:
        if not isinstance(data, dict):
            raise SceneError(f"{where or 'scene'} must be a table, got {_kind(data)}")
        self.data, self.where = data, where
        for k in sorted(data, key=str):
            if k not in known:
                close = get_close_matches(str(k), known, n=1)
                hint = f" (did you mean '{self.key(close[0])}'?)" if close else ""
                raise SceneError(f"unknown key '{self.key(k)}'{hint}")

    def key(self, k: str) -> str:
        """The dotted key as messages name it (table path included)."""
        return f"{self.where}.{k}" if self.where else str(k)

    def has(self, k: str) -> bool:
        """True when the table gives key `k`."""
        return k in self.data

    def expect(self, applicable, why: str) -> None:
        """Keys known to the table but not applicable here (e.g. radius of a rectangle)."""
        for k in sorted(self.data):
            if k not in applicable:
                raise SceneError(f"{self.key(k)} does not apply to {why}")

    def _get(self, k: str, default):
        if k in self.data:
            return self.data[k]
        if default is _REQUIRED:
            raise SceneError(f"{self.key(k)} is required")
        return default

    def coerce(self, v, key: str, positive=False, minimum=None, maximum=None) -> float:
        """A float checked for type, finiteness and the given limits; errors name `key`."""
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise SceneError(f"{key} must be a number, got {_kind(v)}")
        x = float(v)
        if not math.isfinite(x):
            raise SceneError(f"{key} must be finite, got {v}")
        if positive and x <= 0.0:
            raise SceneError(f"{key} must be > 0, got {fmt(x)}")
        if minimum is not None and x < minimum:
            raise SceneError(f"{key} must be >= {fmt(minimum)}, got {fmt(x)}")
        if maximum is not None and x > maximum:
            raise SceneError(f"{key} must be <= {fmt(maximum)}, got {fmt(x)}")
        return x

    def number(self, k: str, default=_REQUIRED, **limits) -> float:
        """A number; absent: `default` (required when none), checked against `limits`."""
        if k not in self.data and default is not _REQUIRED:
            return default
        return self.coerce(self._get(k, default), self.key(k), **limits)

    def time_value(self, k: str, default=_REQUIRED, rate: bool = False):
        """A number, an expression string of t or a table {t = [...], values = [...]}
        (`cfcore.timefunc.TimeFunction`); rate: its d/dt must be finite at t = 0 too."""
        from cfcore.timefunc import TimeFunction

        v = self._get(k, default)
        if isinstance(v, str):
            return TimeFunction.parse(v, self.key(k), rate)
        if isinstance(v, dict):
            table = self.table(k, ("t", "values"))
            return TimeFunction.table(table.numbers("t"), table.numbers("values"), self.key(k))
        return self.coerce(v, self.key(k))

    def integer(self, k: str, default=_REQUIRED, minimum: int = 0) -> int:
        """An integer >= `minimum` (booleans rejected)."""
        v = self._get(k, default)
        if isinstance(v, bool) or not isinstance(v, int):
            raise SceneError(f"{self.key(k)} must be an integer, got {_kind(v)}")
        if v < minimum:
            raise SceneError(f"{self.key(k)} must be >= {minimum}, got {v}")
        return v

    def string(self, k: str, default=_REQUIRED) -> str:
        """A string."""
        v = self._get(k, default)
        if not isinstance(v, str):
            raise SceneError(f"{self.key(k)} must be a string, got {_kind(v)}")
        return v

    def boolean(self, k: str, default=_REQUIRED) -> bool:
        """A boolean (true or false)."""
        v = self._get(k, default)
        if not isinstance(v, bool):
            raise SceneError(f"{self.key(k)} must be true or false, got {_kind(v)}")
        return v

    def choice(self, k: str, options, default=_REQUIRED) -> str:
        """A string among `options`."""
        v = self.string(k, default)
        if v not in options:
            raise SceneError(f"{self.key(k)} must be one of {', '.join(options)}, got {v!r}")
        return v

    def list(self, k: str, default=_REQUIRED) -> list:
        """An array, as a list."""
        v = self._get(k, default)
        if not isinstance(v, list | tuple):
            raise SceneError(f"{self.key(k)} must be an array, got {_kind(v)}")
        return list(v)

    def strings(self, k: str, default=_REQUIRED) -> tuple[str, ...]:
        """An array of strings."""
        v = self.list(k, default)
        for i, x in enumerate(v):
            if not isinstance(x, str):
                raise SceneError(f"{self.key(k)}[{i}] must be a string, got {_kind(x)}")
        return tuple(v)

    def numbers(self, k: str, default=_REQUIRED, **limits) -> tuple[float, ...]:
        """An array of numbers, each checked against `limits`."""
        v = self.list(k, default)
        return tuple(self.coerce(x, f"{self.key(k)}[{i}]", **limits) for i, x in enumerate(v))

    def vector(self, k: str, n: int, default=_REQUIRED, **limits) -> tuple[float, ...]:
        """An array of exactly `n` numbers; absent: `default`."""
        if k not in self.data and default is not _REQUIRED:
            return default
        v = self.numbers(k, default, **limits)
        if len(v) != n:
            raise SceneError(f"{self.key(k)} must have {n} component(s), got {len(v)}")
        return v

    def table(self, k: str, known, default=_REQUIRED) -> Reader:
        """A sub-table read with its own known keys."""
        return Reader(self._get(k, default), self.key(k), known)

    def array(self, k: str, known) -> builtins.list[Reader]:
        """An array of tables ([[k]]), one Reader each (absent: empty)."""
        v = self._get(k, [])
        if not isinstance(v, list):
            raise SceneError(f"{self.key(k)} must be an array of tables ([[{k}]]), got "
                             f"{_kind(v)}")
        return [Reader(x, f"{self.key(k)}[{i}]", known) for i, x in enumerate(v)]


def _kind(v) -> str:
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return repr(v)
    if isinstance(v, list | tuple):
        return "an array"
    return repr(v)
