"""A coated plate as a gmsh .geo file: physical surfaces 'substrate' [0, 1] x [0, 0.4] and
'coating' [0, 1] x [0.4, 0.5] sharing the line y = 0.4 (shared by the regions tests)."""

from __future__ import annotations

import numpy as np

GEO = """
lc = 1;
Point(1) = {0, 0, 0, lc}; Point(2) = {1, 0, 0, lc}; Point(3) = {1, 0.4, 0, lc};
Point(4) = {0, 0.4, 0, lc}; Point(5) = {1, 0.5, 0, lc}; Point(6) = {0, 0.5, 0, lc};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Line(5) = {3, 5}; Line(6) = {5, 6}; Line(7) = {6, 4};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Curve Loop(2) = {-3, 5, 6, 7}; Plane Surface(2) = {2};
Physical Curve("bottom") = {1}; Physical Curve("top") = {6};
Physical Curve("sides") = {2, 5, 7, 4};
Physical Surface("substrate") = {1}; Physical Surface("coating") = {2};
"""


def coated_plate(tmp_path, group: str = "coating", formulation: str = "pairwise") -> dict:
    """Scene table: bottom held at 1, top at 0, sides insulated, the coating's k = 0.2."""
    (tmp_path / "coated.geo").write_text(GEO)
    return {
        "id": "coated-plate",
        "material": {"k": 1.0, "rho": 1.0, "c": 1.0},
        "domain": {"shape": "gmsh", "file": "coated.geo"},
        "boundary": [{"side": "bottom", "kind": "temperature", "value": 1.0},
                     {"side": "top", "kind": "temperature", "value": 0.0},
                     {"side": "sides", "kind": "insulated"}],
        "time": {"end": 0.1, "dt": 0.01, "steady": True},
        "discretization": {"resolution": 10, "formulation": formulation},
        "regions": [{"name": "coat", "group": group, "k": 0.2, "rho": 2.0}],
    }


def steady_exact(y: np.ndarray) -> np.ndarray:
    """Series layers in y: flux 1 / (0.4 / 1 + 0.1 / 0.2)."""
    q = 1.0 / (0.4 / 1.0 + 0.1 / 0.2)
    return np.where(y <= 0.4, 1.0 - q * y, q * (0.5 - y) / 0.2)
