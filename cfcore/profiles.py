"""Three more source profiles g (per unit power): a through-thickness column, a laser, a user's.

With rho = sqrt((x - c_x)^2 + (y - c_y)^2) and zeta = c_z - z the depth below the centre:

    gaussian-column  g = exp(-rho^2 / r^2) / (pi r^2 L_z)              uniform in z over the
                     box's thickness L_z: the 3D twin of a 2D plate's Gaussian of thickness d
    laser            g = 2 / (pi w^2) exp(-2 rho^2 / w^2) alpha exp(-alpha zeta), zeta >= 0
                     (a surface Gaussian of 1/e^2 radius w = `radius`, Beer-Lambert
                     absorption alpha = `absorption` [1/m] below the centre)
    expression       g = the user's `profile` of (x - c_x, y - c_y, z - c_z, t)
                     (`cfcore.space_expr`), zero beyond `radius` when it is > 0; t changes
                     its shape (a spot spreading or moving within it), `power` its amount

Energy (issue 8's rule): `power` is the free-space power of the first two, so the body
receives the share of the profile inside it, computed from the geometry alone
(`box_share`: erf products laterally, 1 through the thickness for the column and
e^{-alpha max(0, c_z - L_z)} - e^{-alpha c_z} in depth for the laser: a thin film transmits
the rest). The expression has no free-space integral: the body receives `power`, the
normalising integral int_D g taken numerically by the points' own quadrature (the
renormalisation of `cfcore.sources.SourceEvaluator`). Without renormalisation (the thesis
variant, erratum E6 left in) each point receives P g w: the column and the laser then carry
their discrete integral of the exact density, the expression is read as a density per watt.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from cfcore.scene import Domain, SceneError, Source

COLUMN, LASER, EXPRESSION = "gaussian-column", "laser", "expression"
CYLINDRICAL = (COLUMN, LASER)  # reach is a lateral distance; every depth is evaluated
SQRT2 = math.sqrt(2.0)


def reach(s: Source) -> float:
    """Lateral reach (column, laser: 4 Gaussian radii, e^-16 of the peak) or the support
    ball's radius (expression; inf when no `radius` is given: every point)."""
    if s.shape == COLUMN:
        return 4.0 * s.radius
    if s.shape == LASER:
        return 4.0 * s.radius / SQRT2
    return s.radius if s.radius > 0.0 else math.inf


def check(s: Source, key: str) -> None:
    """One-line SceneError for a bad column / laser / expression source."""
    if s.shape in CYLINDRICAL:
        if len(s.position) != 3:
            raise SceneError(f"{key}: a {s.shape} source needs a 3D domain (box), got "
                             f"{len(s.position)}D")
        if not s.radius > 0.0:
            raise SceneError(f"{key}.radius must be > 0 for a {s.shape} source, "
                             f"got {s.radius:g}")
    if s.shape == LASER and not s.absorption > 0.0:
        raise SceneError(f"{key}.absorption must be > 0 for a laser source, got "
                         f"{s.absorption:g}")
    if s.shape == EXPRESSION:
        from cfcore.space_expr import parse

        parse(s.profile, f"{key}.profile")


def profile(s: Source, rel: np.ndarray, t: float, thickness: float) -> np.ndarray:
    """g [1/m^3] at offsets rel (N, d) from the centre (`thickness` L_z: the column's)."""
    rel = np.atleast_2d(rel)
    if s.shape == EXPRESSION:
        from cfcore.space_expr import evaluate

        return evaluate(_parsed(s.profile), rel, t)
    rho2 = rel[:, 0] ** 2 + rel[:, 1] ** 2
    if s.shape == COLUMN:
        return np.exp(-rho2 / s.radius**2) / (math.pi * s.radius**2 * thickness)
    w, alpha = s.radius, s.absorption
    zeta = -rel[:, 2]
    lateral = 2.0 / (math.pi * w**2) * np.exp(-2.0 * rho2 / w**2)
    return np.where(zeta >= 0.0, lateral * alpha * np.exp(-alpha * np.maximum(zeta, 0.0)),
                    0.0)


@functools.lru_cache(maxsize=64)
def _parsed(text: str):
    from cfcore.space_expr import parse

    return parse(text, "source.profile")


def varies_in_time(s: Source) -> bool:
    """True for an expression that names t (its sampled profile cannot be cached)."""
    from cfcore.timefunc import _tokens

    return s.shape == EXPRESSION and "t" in _tokens(s.profile, "source.profile")


def _lateral(r_s: float, centre, size) -> float:
    """int over [0, L_x] x [0, L_y] of exp(-rho^2 / r_s^2) / (pi r_s^2)."""
    out = 1.0
    for k in range(2):
        c, L = float(centre[k]), float(size[k])
        out *= 0.5 * (math.erf((L - c) / r_s) - math.erf(-c / r_s))
    return out


def box_share(s: Source, centre, domain: Domain | None) -> float | None:
    """The in-body share int_D g of a column or laser source (None outside a box)."""
    if domain is None or domain.shape != "box":
        return None
    size = domain.size
    if s.shape == COLUMN:
        return _lateral(s.radius, centre, size)
    if s.shape == LASER:
        c_z, alpha = float(centre[2]), s.absorption
        top = math.exp(-alpha * max(0.0, c_z - float(size[2])))
        depth = top - math.exp(-alpha * max(c_z, 0.0))
        return _lateral(s.radius / SQRT2, centre, size) * depth
    return None


__all__ = ["COLUMN", "CYLINDRICAL", "EXPRESSION", "LASER", "box_share", "check", "profile",
           "reach", "varies_in_time"]
