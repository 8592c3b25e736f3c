"""Studies: (scene, solver, resolutions or time steps, norm, expected order) and their analysis.

Observed order = least-squares slope of log(error) against log(h) or log(dt), plus the
pairwise ratios log(e_i/e_{i+1}) / log(x_i/x_{i+1}). Where a study has no exact solution the
error of run i is its difference to run i+1 (successive refinements, Richardson), and the
grid convergence index GCI = 1.25 |e_21| / (r^p - 1) of the two finest runs is reported
(Roache 1994).

Verdict: "pass" or "fail" against the study's gates (order in [min_order, max_order], the
finest error <= max_error, energy: conservation and source errors of every run), "info"
when a study holds nothing (shown, never counted as passed).
"""

from __future__ import annotations

from dataclasses import dataclass

from cfcore.norms import observed_orders as observed_orders  # the fit lives in cfcore.norms
from verification.studies.executor import RunSpec

# a study error at or below this sits at round-off, and a slope through it measures noise:
# the MPS thin-plate d_23 (1.38e-15, 5.40e-15 at 20, 40; 1.47e-15, 5.45e-15 in the quick
# run of 2026-12-16) fitted order -1.96 (-1.89), the steady-generation exactness studies
# (4.4e-16 .. 1.0e-14) -0.79 and -2.46; no order-gated study has an error there. Such an order
# is "not applicable" (None, which fails any order gate), never a number.
ORDER_ROUND_OFF = 1e-12
ROUND_OFF_NOTE = "not applicable: differences at round-off"


def fitted_orders(x, e) -> tuple[float | None, list[float], str]:
    """(least-squares slope, pairwise orders, "") of errors e against x (`observed_orders`);
    (None, [], reason) when any error is at or below `ORDER_ROUND_OFF`."""
    floor = [float(v) for v in e if abs(v) <= ORDER_ROUND_OFF]
    if floor:
        worst = max(abs(v) for v in floor)
        return None, [], (f"{ROUND_OFF_NOTE} ({len(floor)} of {len(e)} errors <= "
                          f"{ORDER_ROUND_OFF:.0e}, largest {worst:.2e})")
    slope, pairs = observed_orders(x, e)
    return slope, pairs, ""


@dataclass(frozen=True)
class Study:
    """A convergence, energy or agreement study over a family of runs."""

    name: str
    scene: str
    solver: str
    kind: str  # space | time | energy | agreement | consistency (2D/3D thin plate)
    norm: str = "relative_l2"
    expected_order: float | None = None
    resolutions: tuple[int, ...] = ()
    dts: tuple[float, ...] = ()
    formulation: str | None = None
    integrator: str | None = None
    element: str = "P1"
    reference: str = "exact"  # exact | finest (successive differences)
    min_order: float | None = None
    max_order: float | None = None
    max_error: float | None = None  # energy studies: the conservation error
    max_source_error: float | None = None  # energy studies: |injected - nominal| / |nominal|
    quick: bool = True
    note: str = ""
    partner: str = ""  # consistency: the 2D scene the 3D `scene` must reproduce
    runner: str = "scene"  # how the executor runs `scene` (`studies.executor.RUNNERS`)

    def specs(self) -> list[RunSpec]:
        """The runs the study needs (pairs for agreement and consistency studies)."""
        base = dict(scene=self.scene, solver=self.solver, formulation=self.formulation,
                    integrator=self.integrator, element=self.element, runner=self.runner)
        if self.kind == "time":
            res = self.resolutions[0] if self.resolutions else None
            return [RunSpec(resolution=res, dt=dt, **base) for dt in self.dts]
        dt = self.dts[0] if self.dts else None
        if self.kind == "consistency":
            from verification.studies.consistency import specs  # lazy: import cycle

            return specs(self.scene, self.partner, self.solver, self.resolutions,
                         self.formulation, dt)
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
    """The study norm of one run at its final output time (energy: conservation error)."""
    if norm == "energy":
        return numbers.get("energy", {}).get("conservation_error")
    value = numbers.get("errors", {}).get(norm)
    return None if value is None else float(value)


def gated(study: Study) -> bool:
    """True when the study holds something (else its verdict is "info")."""
    return any(v is not None for v in (study.min_order, study.max_order, study.max_error,
                                        study.max_source_error))


def _check(msgs: list[str], good: bool, text: str) -> bool:
    msgs.append(text)
    return bool(good)


def gate(study: Study, observed: float | None, errors: list[float],
         runs: list[dict] | None = None, order_note: str = "") -> tuple[str, str]:
    """("pass" | "fail" | "info", message with the measured values); an order that is not
    applicable (`order_note`) fails every order gate."""
    if not gated(study):
        return "info", "no gate: " + (study.note or "shown for reference")
    msgs: list[str] = []
    ok = True
    obs = ("n/a (round-off)" if order_note else "None") if observed is None else f"{observed:.3f}"
    if study.min_order is not None:
        good = observed is not None and observed >= study.min_order
        ok &= _check(msgs, good, f"order {obs} {'>=' if good else '<'} {study.min_order}")
    if study.max_order is not None:
        good = observed is not None and observed <= study.max_order
        ok &= _check(msgs, good, f"order {obs} {'<=' if good else '>'} {study.max_order}")
    if study.kind == "energy":
        for key, bound, label in (("conservation_error", study.max_error, "conservation"),
                                  ("source_error", study.max_source_error, "source")):
            if bound is None:
                continue
            vals = [(r.get("energy") or {}).get(key) for r in runs or []]
            good = bool(vals) and all(v is not None for v in vals)
            worst = max(vals) if good else None
            good = good and worst <= bound
            ok &= _check(msgs, good, f"{label} {worst if worst is None else f'{worst:.3e}'} "
                                     f"{'<=' if good else '>'} {bound:.1e}")
    if study.kind == "consistency":
        from verification.studies.consistency import within_discretisation  # lazy: import cycle

        good, text = within_discretisation(runs or [])
        ok &= _check(msgs, good, text)
    if study.kind != "energy" and study.max_error is not None:
        worst = errors[-1] if errors else None
        good = worst is not None and worst <= study.max_error
        ok &= _check(msgs, good, f"error {worst if worst is None else f'{worst:.3e}'} "
                                 f"{'<=' if good else '>'} {study.max_error:.1e}")
    return ("pass" if ok else "fail"), "; ".join(msgs)


def space_study(name, scene, solver, resolutions, *, formulation=None, element="P1",
                norm="relative_l2", dt=None, expected=2.0, min_order=None, max_error=None,
                integrator="gear", note="", quick=True) -> Study:
    """A space-refinement study (kind 'space') with the matrix's defaults: GS4 gear, P1,
    relative L2, second order expected."""
    return Study(name=name, scene=scene, solver=solver, kind="space", norm=norm,
                 expected_order=expected, resolutions=tuple(resolutions),
                 dts=(dt,) if dt else (), formulation=formulation, element=element,
                 integrator=integrator, min_order=min_order, max_error=max_error, note=note,
                 quick=quick)
