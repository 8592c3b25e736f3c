"""Shared fixtures for new tests: the catalogue, tiny scenes and the observed-order fit.

Existing test modules keep their own helpers; new ones should use these.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import pytest

from cfcore.catalogue import SceneCatalogue
from cfcore.material import Material
from cfcore.norms import observed_order
from cfcore.scene import Boundary, Domain, Scene, TimeSettings

HOT_WALLS = Boundary("all", "temperature", 1.0)
_SHAPES = {
    "interval": Domain("interval", (1.0,)),
    "rectangle": Domain("rectangle", (1.0, 1.0)),
    "box": Domain("box", (1.0, 1.0, 1.0)),
    "disc": Domain("disc", radius=0.5),
}


@pytest.fixture(scope="session")
def catalogue() -> SceneCatalogue:
    """The thesis scene catalogue, built once per session."""
    return SceneCatalogue()


@pytest.fixture
def tiny_scene() -> Callable[..., Scene]:
    """Factory of small unit scenes: tiny_scene(shape, tau, F_T, boundary, end, dt).

    k = rho = c = 1, T0 = 0, one boundary kind on every side (temperature 1 by default),
    no source; end = 10 dt. Small enough for a default-run test at resolution <= 20.
    """

    def make(shape: str = "interval", tau: float = 0.0, F_T: float = 1.0,
             boundary: Boundary = HOT_WALLS,
             end: float = 0.01, dt: float = 0.001) -> Scene:
        mat = Material(k=1.0, rho=1.0, c=1.0, tau=tau, F_T=F_T)
        outputs = (end,)
        return Scene(f"tiny-{shape}", f"tiny {shape}", mat, _SHAPES[shape],
                     boundaries=(boundary,), time=TimeSettings(end=end, dt=dt, outputs=outputs))

    return make


@pytest.fixture
def order() -> Callable[[Sequence[float], Sequence[float]], float]:
    """Observed order: least-squares slope of log(error) against log(h or dt)."""
    return observed_order
