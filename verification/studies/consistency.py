"""2D/3D thin-plate consistency: the 3D run's mid-plane against the 2D plate run.

A source uniform through the thickness of an insulated box (`gaussian-column`) leaves T
uniform in z, so the 3D field equals the 2D plate's of thickness d = L_z. Per resolution:

    d_23 = ||T_3D(x, y, L_z / 2) - T_2D|| / ||T_2D||       (weighted L2 on the 2D points,
                                                           the 3D field interpolated there)
    e_2, e_3 = the 2D and 3D runs' relative L2 errors against the exact image sum

and the verdict holds d_23 <= max(e_2, e_3), "agrees to the discretisation error" as
measured in the same study, at every resolution (plus the study's `max_error`, set from
measured numbers). A wrong 3D load (a doubled source: d_23 ~ 1) fails it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cfcore.catalogue import SceneCatalogue
from verification.studies.executor import RunSpec, load_fields


def mid_plane(fields3d: dict, points2d: np.ndarray, thickness: float) -> np.ndarray:
    """The 3D run's final field at (x, y, L_z / 2) for each 2D point (P1 on a mesh, the
    interpolating point-cloud transfer on particles: `study_runner.field_transfer`)."""
    from verification.studies.runner import field_transfer  # lazy: import cycle

    target = np.column_stack([points2d[:, :2], np.full(len(points2d), 0.5 * thickness)])
    return field_transfer(fields3d, target) @ fields3d["T"][-1]


def plate_difference(fields3d: dict, fields2d: dict, thickness: float) -> float:
    """d_23: relative weighted L2 of the mid-plane minus the 2D field (2D weights)."""
    T2, w = fields2d["T"][-1], fields2d["weights"]
    diff = mid_plane(fields3d, fields2d["points"], thickness) - T2
    return float(np.sqrt(np.sum(w * diff**2) / max(np.sum(w * T2**2), 1e-300)))


def specs(scene3d: str, scene2d: str, solver: str, resolutions, formulation, dt) -> list:
    """The run pairs (3D, 2D) per resolution."""
    return [RunSpec(scene=sc, solver=solver, resolution=r, dt=dt, formulation=formulation)
            for r in resolutions for sc in (scene3d, scene2d)]


def rows(study, numbers: dict, cache: Path) -> list[dict]:
    """One row per resolution: d_23 as the study error, e_2 and e_3 beside it."""
    thickness = SceneCatalogue().get(study.scene).domain.size[2]
    out = []
    pairs = study.specs()
    for a, b in zip(pairs[::2], pairs[1::2], strict=True):
        na, nb = numbers[a], numbers[b]
        d = plate_difference(load_fields(cache, na["key"]), load_fields(cache, nb["key"]),
                             thickness)
        e3, e2 = na["errors"].get("relative_l2"), nb["errors"].get("relative_l2")
        out.append({"resolution": na["resolution"], "h": na["h"], "dt": na["dt"], "error": d,
                    "error_3d": e3, "error_2d": e2, "wall_time": na["wall_time"],
                    "unknowns": na["unknowns"], "wall_time_other": nb["wall_time"],
                    "unknowns_other": nb["unknowns"]})
    return out


def within_discretisation(runs: list[dict]) -> tuple[bool, str]:
    """(d_23 <= max(e_2, e_3) at every resolution, message with the measured values)."""
    ok, parts = True, []
    for r in runs:
        disc = max(v for v in (r["error_2d"], r["error_3d"], 0.0) if v is not None)
        good = r["error"] <= disc
        ok &= good
        parts.append(f"{r['resolution']}: d_23 {r['error']:.3e} {'<=' if good else '>'} "
                     f"max(e_2D {r['error_2d']:.3e}, e_3D {r['error_3d']:.3e})")
    return bool(ok and runs), "; ".join(parts) or "no runs"


__all__ = ["mid_plane", "plate_difference", "rows", "specs", "within_discretisation"]
