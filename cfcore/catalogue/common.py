"""Shared pieces of the thesis catalogue: the scene builder, materials, and the common notes.

Thesis numbers are those of the body (its tables are numbered differently in the list of
tables: erratum E14). A source given by a peak density q_max [W/m^3] is stored as the power
through the thickness of its profile, P = q_max int g d (`peak_to_power`); the thesis's
profile is eq. (156), the Gaussian truncated at r_s, for which int g = pi r_s^2 (1 - e^-1).
"""

from __future__ import annotations

from cfcore.material import Material
from cfcore.scene import (
    DiscretizationChoice,
    Domain,
    Initial,
    IntegratorChoice,
    Scene,
    Source,
    TimeSettings,
)
from cfcore.sources import peak_to_power

STEEL_DISC = dict(k=51.9, rho=7870.0, c=486.0)  # Tables 9, 11-14, 18-23
STEEL_PLATE = dict(k=25.0, rho=7600.0, c=658.0)  # Tables 24-26, 28 (mm units converted)
TRUNC = "truncated-gaussian"
N_UNSTATED = "resolution not stated in the thesis: chosen so the smallest feature has >= 5 h"
DT_CHOSEN = ("dt not given by the thesis: 0.05 s chosen (resolves every output time; "
             "run the time-step study to show it)")
RE_DEFAULT = "r_e not stated for this scene: the 2.1 h default"
E6 = ("the source is renormalised every step so the particles receive exactly its power "
      "(the thesis sums its weight unnormalised: erratum E6; normalise=False redoes that)")
CLOUD = ("MPS default formulation pairwise (Voronoi two-point fluxes), the cheaper set-up; "
         "the collocated SBP formulation is energy-stable on gmsh clouds too and agrees with "
         "FEM as closely (docs/collocated-on-clouds.md), while the corrected D G of the first "
         "build (and the thesis's raw operators) have eigenvalues with positive real part here")
ODD_EVEN = ("MPS default formulation pairwise; the collocated SBP formulation converges on the "
            "pulse as well (relative L2 5.0e-6 at 500, as pairwise), while the first build's "
            "2h-wide D G split a one-particle pulse onto every other particle (odd-even "
            "decoupling, relative L2 1.0)")
MM_PLATE = ("plate thickness d = 1 mm as the chapter-7 code (the prose gives none); the "
            "temperature field does not depend on d, only the stated power does")
PEAK_READING = ("power reading: eq. (155) gives S = Q W_S with the weight W_S of eq. (156) "
                "dimensionless and S the volumetric source of the energy row of eq. (85) (the "
                "chapter-7 code multiplies the weight by Q per unit volume), so Q_max is the "
                "peak density [W/m^3] of the profile; P = Q_max pi r_s^2 (1 - e^-1) d")
TRUNCATED = ("profile of eq. (156): exp(-r^2/r_s^2) for r < r_s, 0 beyond (truncated); it "
             "carries (1 - e^-1) = 0.632 of the untruncated Gaussian's power for the same peak")
# MPS default formulation pairwise on every catalogue scene, chosen by the time to an exact
# error (verification.bench.peers and a per-scene run of both, 2-core machine, 2026-12): on
# the lattices pairwise and collocated give the same Fourier error at equal N (erf bar 1.87e-3
# .. 2.57e-5 over 50-400 cells, moving-Gaussian plate 1.16e-2 / 2.89e-3 at 50^2 / 100^2,
# square-case-a 2.07e-5) and pairwise a smaller one at Cattaneo/Jeffreys fronts (carey-tsai L1
# 2.05e-2 vs 3.61e-2 at 400 cells / 500 steps, jeffreys-bar-ft0 2.46e-2 vs 2.83e-2,
# glass-flux-bar 0.203 vs 0.347 after 2000 steps), while the collocated set-up costs 5-25x in
# 1D and 25-90x in 2D (1.04 s vs 0.041 s at 50^2, 7.9 s vs 0.087 s at 100^2). Collocated stays
# reachable (--formulation collocated); the thesis's raw operators (variant thesis) run
# collocated whatever this default.
FORMULATION = "pairwise"


def reading_note(name: str, text: str) -> str:
    """The note a scene carries for each other reading of the thesis (see `readings`)."""
    return f"other reading '{name}' (cfcore.catalogue.readings): {text}"


def truncated_power(q_max: float, r_s: float, thickness: float) -> float:
    """P = q_max pi r_s^2 (1 - e^-1) d of the eq. (156) profile at peak density q_max."""
    return peak_to_power(q_max, TRUNC, r_s, 2, thickness)


def scene(sid, title, chapter, ref, material: Material, domain: Domain, *, boundaries=(),
          sources: tuple[Source, ...] | list[Source] = (), end, dt, outputs=(), probes=(),
          steady=False, T0=0.0, preset="gear", resolution=100, kernel_radius=2.1, notes=(),
          references=(), formulation=FORMULATION) -> Scene:
    """One catalogue scene; the source and formulation notes are added here."""
    if any(src.shape in ("gaussian", TRUNC) for src in sources):
        notes = [*notes, E6]
    if domain.shape in ("disc", "annulus") or sid == "plane-pulse":
        formulation = "pairwise"
        notes = [*notes, CLOUD if domain.shape != "interval" else ODD_EVEN]
    return Scene(
        id=sid, title=title, material=material, domain=domain, initial=Initial(T0),
        boundaries=tuple(boundaries), sources=tuple(sources),
        time=TimeSettings(end, dt, tuple(outputs), tuple(tuple(p) for p in probes), steady),
        integrator=IntegratorChoice(preset),
        discretization=DiscretizationChoice(resolution, kernel_radius, formulation),
        chapter=chapter, thesis_ref=ref, notes=tuple(notes), references=tuple(references))


def bar(L: float) -> Domain:
    """The 1D bar [0, L]."""
    return Domain("interval", size=(L,))
