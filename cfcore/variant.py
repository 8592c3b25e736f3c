"""The thesis's way as data: one flag per erratum that its own runs carry (default: ours).

A `Variant` is read by the discretisers (`mps.discretise`, `fem_reference.discretise`) and by
the runner (`verification.driver.run`); the scene names it by `[discretization] variant`, the
command line by `run --variant`. Names: "ours" (no flag), "thesis" (every flag that applies
to the scene, `Variant.for_scene`), or a comma list of flag ids, e.g. "E1,E6":

    raw       collocated arrangement with the uncorrected MPS gradient and divergence,
              eqs. (6) and (13), d/n0 with n0 = max_i n_i (the appendix codes' n0 = max(n));
              our wall treatment (total normal flux essential, E10) is kept, qF eliminated
    E1        energy-row load S + (1 - F_T) tau dS/dt as eq. (85) prints it, dS/dt by the
              forward difference over dt of the chapter-7 code. That code adds the term to
              F_n only, and GS4 weights F_n by 1 - W1: for its W1 = 1 (Gear, the explicit
              U0 (1, 0, 0)) the term drops out exactly, so "thesis" keeps E1 only for a
              scheme with W1 < 1 (where the flag applies eq. (85), not the level-n weighting)
    E3        the chapter-7 code's moving source: the source moves AND its K rows carry the
              frame terms, +v.G on the energy row (the code's sign and no rho c; eq. (84)
              prints -v.grad) and tau v.G in place of the identity on the qC row (E2 as that
              code has it); one source velocity for the run (the code's one velHeat), so
              the square paths (4 legs) and the two-source scenes are refused
    E4        start from u'_0 = 0 instead of the consistent rate
    E6        source weight q_max exp(-r^2/r_s^2) w_i summed without renormalisation
    explicit  the chapter-7 code's explicit GS4-2: U0 family at (rho_max, rho_min, rho_s) =
              (1, 0, 0), eta = (0, 0, 1) (eq. (42)), through the adapting formula (Table 4),
              i.e. GS4-1 with L5W2 = 0; under "thesis" only for the edge-approach scenes
              (the prose of the chapter says Gear, eq. (171); the code is explicit)
    pointwise hard-edged sources (eq. (156)'s truncated Gaussian, the uniform disc) sampled at
              the particles, as the thesis's codes do, instead of averaged over the lattice
              cells (`cfcore.cell_sampling`)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from cfcore.cell_sampling import HARD_EDGED
from cfcore.gs4 import GS4FirstOrder
from cfcore.gs4_second import GS4SecondOrder
from cfcore.scene import Scene, SceneError

FLAGS = ("raw", "E1", "E3", "E4", "E6", "explicit", "pointwise")
# scene ids marching with the chapter-7 appendix code's explicit GS4-2: the edge approach
# (Table 27) and its Fourier counterpart (Fig. 50)
EXPLICIT_CODE_SCENES = "edge-approach"
MPS_ONLY = ("raw", "E3", "pointwise")


@dataclass(frozen=True)
class Variant:
    """Flags per erratum; all False is our formulation."""

    name: str = "ours"
    raw: bool = False
    E1: bool = False
    E3: bool = False
    E4: bool = False
    E6: bool = False
    explicit: bool = False
    pointwise: bool = False

    @property
    def flags(self) -> tuple[str, ...]:
        """The flags set, in the order of FLAGS."""
        return tuple(f for f in FLAGS if getattr(self, f))

    @property
    def is_ours(self) -> bool:
        """No flag set: our formulation."""
        return not self.flags

    @classmethod
    def parse(cls, text: str | None) -> Variant:
        """'ours', 'thesis' (all flags; resolve with `for_scene`) or a comma list of FLAGS."""
        key = "ours" if text is None else str(text).strip()
        if key in ("", "ours"):
            return cls()
        if key == "thesis":
            return cls("thesis", *(True,) * len(FLAGS))
        parts = [p.strip() for p in key.split(",") if p.strip()]
        bad = [p for p in parts if p not in FLAGS]
        if bad or not parts:
            raise SceneError(f"variant {text!r}: expected 'ours', 'thesis' or a comma list of "
                             f"{', '.join(FLAGS)}")
        return cls(",".join(p for p in FLAGS if p in parts), **{p: True for p in parts})

    def for_scene(self, scene: Scene) -> Variant:
        """'thesis' keeps only the flags that act on this scene (E3 needs a moving source,
        explicit the chapter-7 code's scenes, pointwise a hard-edged source); explicit flag
        lists are kept as given."""
        if self.name != "thesis":
            return self
        from cfcore.presets import first_order_scheme

        moving = any(s.moving for s in scene.sources)
        explicit = EXPLICIT_CODE_SCENES in scene.id
        W1 = 1.0 if explicit or scene.time.steady else first_order_scheme(scene.integrator).W1
        hard = any(s.shape in HARD_EDGED and s.radius > 0.0 for s in scene.sources)
        return Variant("thesis", True, W1 < 1.0, moving, True, True, explicit, hard)

    def check(self, scene: Scene, solver: str) -> None:
        """Raise SceneError (one line) where the variant cannot run as the thesis did."""
        if self.is_ours:
            return
        mps_only = [f for f in self.flags if f in MPS_ONLY]
        if solver != "mps" and mps_only:
            raise SceneError(f"variant {self.name!r} ({', '.join(mps_only)}) is the thesis's "
                             f"MPS code: run it with --solver mps")
        if self.E3:
            moving_source_velocity(scene)
        if self.explicit and scene.time.steady:
            raise SceneError(f"variant {self.name!r}: explicit GS4-2 needs a transient scene")

    def formulation(self, scene: Scene) -> str:
        """The arrangement the discretiser builds: collocated under `raw`."""
        form = scene.discretization.formulation
        if self.raw and form != "collocated":
            return "collocated"
        return form


def moving_source_velocity(scene: Scene) -> np.ndarray:
    """The one source velocity of E3 (chapter-7 code: one constant velHeat for the run)."""
    moving = [s for s in scene.sources if s.moving]
    if not moving:
        raise SceneError(f"variant E3 (moving source with frame advection): scene {scene.id} "
                         f"has no moving source")
    vel = {tuple(leg.velocity) for s in moving for leg in s.path}
    if len(vel) != 1 or any(s.path[-1].until < scene.time.end for s in moving):
        raise SceneError(f"variant E3: the chapter-7 code's frame advection needs one source "
                         f"velocity for the whole run; scene {scene.id} has {len(vel)} "
                         f"(drop E3: e.g. --variant raw,E1,E4,E6)")
    return np.asarray(next(iter(vel)), dtype=float)[: scene.dim]


def rate_load(load_T: Callable[[float], np.ndarray], scene: Scene) -> Callable:
    """E1: S(t) + (1 - F_T) tau (S(t + dt) - S(t)) / dt on the energy rows."""
    mat, dt = scene.material, scene.time.dt
    factor = (1.0 - mat.F_T) * mat.tau
    if factor == 0.0:
        return load_T

    def load(t: float) -> np.ndarray:
        S = load_T(t)
        return S + factor * (load_T(t + dt) - S) / dt

    return load


def explicit_scheme() -> GS4FirstOrder:
    """Chapter-7 code: U0 (1, 0, 0) with eta = (0, 0, 1), adapted to first order (Table 4)."""
    s = GS4SecondOrder.u0(1.0, 0.0, 0.0).explicit(0.0, 0.0, 1.0)
    return GS4FirstOrder(W1=s.W1, L4W1=s.L4W1, L5W2=s.L5W2, L6W1=s.L6W1, lam4=s.lam4,
                         lam5=s.lam5, rho_inf=0.0, rho_s=0.0,
                         name="thesis explicit gs4-2 u0(1,0,0) eta=(0,0,1)")
