"""The 3D block of the matrix carries the issue's gates (the quick matrix test runs them)."""

import pytest

from verification.studies.matrix import study_matrix
from verification.studies.matrix3d import studies_3d


@pytest.mark.parametrize("quick", [True, False])
def test_block_is_in_the_matrix_with_gates_at_the_claims(quick):
    names = {s.name for s in study_matrix(quick)}
    block = studies_3d(quick)
    assert block and {s.name for s in block} <= names
    by = {s.name: s for s in block}
    for name in ("MMS cube F_T=1, MPS pairwise", "MMS cube F_T=1, MPS collocated",
                 "MMS cube F_T=1, FEM P1", "MMS cube F_T=0, MPS pairwise"):
        assert by[name].min_order >= 1.9 and len(by[name].resolutions) >= 2, name
    for solver in ("MPS", "FEM"):
        s = by[f"goldak-check {solver} vs the image sum, space"]
        assert s.min_order >= 1.8 and s.max_error <= (2.5e-2 if quick else 2e-2)
    energy = [s for s in block if s.kind == "energy"]
    assert len(energy) == 10 and all(s.max_error <= 1e-9 for s in energy)
    laser = [s for s in energy if s.scene.startswith("laser-film")]
    assert len(laser) == 4 and all(s.max_error <= 1e-10 and s.max_source_error <= 1e-10
                                   for s in laser)
    for solver in ("MPS", "FEM"):
        s = by[f"thin plate 2D vs 3D mid-plane, {solver}"]
        assert s.kind == "consistency" and s.partner == "thin-plate-2d" and s.max_error
    for m in ("fourier", "cattaneo", "jeffreys"):
        s = by[f"goldak-weld-{m} MPS vs FEM, space"]
        assert s.kind == "agreement" and s.min_order >= 1.8 and s.max_error <= 4e-2
        assert max(s.resolutions) >= 40, s.resolutions
