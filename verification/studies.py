"""Studies: (scene, solver, resolutions or time steps, norm, expected order) and their analysis.

Observed order = least-squares slope of log(error) against log(h) or log(dt), plus the
pairwise ratios log(e_i/e_{i+1}) / log(x_i/x_{i+1}). Where a study has no exact solution the
error of run i is its difference to run i+1 (successive refinements, Richardson), and the
grid convergence index GCI = 1.25 |e_21| / (r^p - 1) of the two finest runs is reported
(Roache 1994).
"""

from __future__ import annotations

from dataclasses import dataclass

from cfcore.norms import observed_orders as observed_orders  # the fit lives in cfcore.norms
from verification.executor import RunSpec


@dataclass(frozen=True)
class Study:
    """A convergence, energy or agreement study over a family of runs."""

    name: str
    scene: str
    solver: str
    kind: str  # space | time | energy | agreement
    norm: str = "relative_l2"
    expected_order: float | None = None
    resolutions: tuple[int, ...] = ()
    dts: tuple[float, ...] = ()
    formulation: str | None = None
    integrator: str | None = None
    element: str = "P1"
    reference: str = "exact"  # exact | finest (successive differences)
    min_order: float | None = None
    max_error: float | None = None
    quick: bool = True
    note: str = ""

    def specs(self) -> list[RunSpec]:
        base = dict(scene=self.scene, solver=self.solver, formulation=self.formulation,
                    integrator=self.integrator, element=self.element)
        if self.kind == "time":
            res = self.resolutions[0] if self.resolutions else None
            return [RunSpec(resolution=res, dt=dt, **base) for dt in self.dts]
        dt = self.dts[0] if self.dts else None
        if self.kind == "agreement":
            other = "fem" if self.solver == "mps" else "mps"
            return [RunSpec(resolution=r, dt=dt, **(base | {"solver": s}))
                    for r in self.resolutions for s in (self.solver, other)]
        return [RunSpec(resolution=r, dt=dt, **base) for r in self.resolutions or (None,)]


def gci(e_fine_pair: float, ratio: float, order: float) -> float | None:
    """Grid convergence index of the finest pair (safety factor 1.25)."""
    if order is None or order <= 0 or ratio <= 1:
        return None
    return 1.25 * abs(e_fine_pair) / (ratio**order - 1.0)


def run_error(numbers: dict, norm: str) -> float | None:
    """The study norm of one run at its final output time."""
    if norm == "energy":
        return numbers.get("energy", {}).get("relative_error")
    value = numbers.get("errors", {}).get(norm)
    return None if value is None else float(value)


def gate(study: Study, observed: float | None, errors: list[float]) -> tuple[bool, str]:
    """Pass/fail of the study's gates with the measured values in the message."""
    msgs, ok = [], True
    if study.min_order is not None:
        good = observed is not None and observed >= study.min_order
        ok &= good
        msgs.append(f"order {observed if observed is None else round(observed, 3)} "
                    f"{'>=' if good else '<'} {study.min_order}")
    if study.max_error is not None and errors:
        worst = max(errors) if study.kind == "energy" else errors[-1]
        good = worst <= study.max_error
        ok &= good
        msgs.append(f"error {worst:.3e} {'<=' if good else '>'} {study.max_error:.1e}")
    return bool(ok), "; ".join(msgs)
