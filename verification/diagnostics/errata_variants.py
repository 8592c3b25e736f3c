"""Each thesis variant flag on one scene: ours, the thesis's variant and the exact solution.

Every row runs the same scene twice through `verification.driver.run.run_scene` (variant "ours"
and the single flag of `cfcore.variant`, or "thesis" for all of them) and reads one
quantity from both runs and from the scene's analytic reference: the columns `ours_value`,
`thesis_value`, `exact_value` of the errata table; `effect` adds the relative L2 errors.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from cfcore.catalogue import SceneCatalogue


def _at(points: np.ndarray, x) -> int:
    return int(np.argmin(np.sum((points - np.asarray(x, dtype=float)) ** 2, axis=1)))


def _compare(scene_id: str, variant: str, x, resolution=None, solver="mps") -> dict:
    """T at the particle nearest x at the end time: ours, variant, exact; relative L2 errors."""
    from verification.driver.run import run_scene
    from verification.exact.references import reference_for

    scene = SceneCatalogue().get(scene_id) if isinstance(scene_id, str) else scene_id
    scene_id = scene.id
    runs = {name: run_scene(scene, solver, resolution=resolution, variant=v)
            for name, v in (("ours", "ours"), ("thesis", variant))}
    r = runs["ours"]
    i = _at(r.points, x)
    t = float(r.times[-1])
    ref = reference_for(scene)
    exact = None if ref is None else float(ref(r.points[i:i + 1], t)[0])
    where = ", ".join(f"{c:.4g}" for c in r.points[i])
    errs = {k: v.errors.get("relative_l2", float("nan")) for k, v in runs.items()}
    return {"scene": f"{scene_id} ({r.resolution} per extent, mps)",
            "quantity": f"T at ({where}) m, t = {t:g} s",
            "ours_value": float(runs["ours"].T[-1][i]),
            "thesis_value": float(runs["thesis"].T[-1][i]), "exact_value": exact,
            "variant": variant, "measured": errs,
            "l2": f"relative L2 vs exact: ours {errs['ours']:.3e}, variant {variant} "
                  f"{errs['thesis']:.3e}"}


def first_leg(scene_id: str = "square-path-fourier"):
    """The square path's first leg alone (one velocity until t = 1 s; exact: moving gaussian)."""
    scene = SceneCatalogue().get(scene_id)
    src = scene.sources[0]
    leg = src.path[0]
    return replace(scene, id=f"{scene_id}-leg1", sources=(replace(src, path=(leg,)),),
                   time=replace(scene.time, end=leg.until, outputs=(leg.until,)))


# erratum id -> (scene, variant, point, resolution) for the three-column comparison
CASES = {
    "E3": (first_leg, "E3", (0.0125, 0.0125), 50),
    "E4": ("erf-bar", "E4", (0.05,), None),
    "E6": ("disc-source-fourier", "E6", (0.0, 0.0), 50),
    "raw": ("steady-square", "raw", (0.5, 0.9), None),
    "explicit": ("carey-tsai", "explicit", (0.1,), None),
    "thesis": ("carey-tsai", "thesis", (0.1,), None),
}
DESCRIPTION = {
    "raw": ("collocated operators: corrected MPS gradient/divergence",
            "uncorrected eqs. (6), (13) with n0 = max n_i"),
    "explicit": ("implicit GS4-1 (the scene's preset)",
                 "explicit GS4-2 U0 (1, 0, 0), eta = (0, 0, 1), adapted (ch. 7 code)"),
    "thesis": ("ours", "every flag of cfcore.variant that applies to the scene"),
}


def variant_columns(key: str) -> dict:
    """The three-column fields of one erratum row (see CASES)."""
    scene_id, variant, x, res = CASES[key]
    return _compare(scene_id() if callable(scene_id) else scene_id, variant, x, res)


def variant_rows() -> list[dict]:
    """Rows for the variant flags that are not numbered errata (raw, explicit, thesis)."""
    rows = []
    for key, (ours, thesis) in DESCRIPTION.items():
        cols = variant_columns(key)
        rows.append({"id": key, "what": f"variant {key}", "ours": ours, "thesis": thesis,
                     "effect": cols.pop("l2"), **cols})
    return rows
