"""The errata table's three columns: ours, the thesis's variant, the exact solution."""

import json

from reports.report import render_report
from tests.reports.test_report import synthetic_results


def test_errata_rows_with_values_get_the_three_column_table(tmp_path):
    res = synthetic_results()
    res["errata"] = [
        {"id": "E4", "what": "v0 = 0", "ours": "consistent", "thesis": "zero", "effect": "x",
         "scene": "erf-bar (400)", "quantity": "T at 0.05 m", "ours_value": 87.451,
         "thesis_value": 87.283, "exact_value": 87.437},
        {"id": "raw", "what": "variant raw", "ours": "corrected", "thesis": "raw", "effect": "y",
         "scene": "edge", "quantity": "T max", "ours_value": 1.5, "thesis_value": 2.5,
         "exact_value": None},
        {"id": "E7", "what": "tables", "ours": "a", "thesis": "b", "effect": "described"},
    ]
    (tmp_path / "results.json").write_text(json.dumps(res))
    render_report(tmp_path / "results.json", tmp_path)
    md = (tmp_path / "summary.md").read_text()
    assert "| erratum | scene | quantity | ours | thesis's variant | exact |" in md
    assert "| E4 | erf-bar (400) | T at 0.05 m | 87.45 | 87.28 | 87.44 |" in md, md
    assert "| raw | edge | T max | 1.5 | 2.5 | - |" in md
    assert "| E7 | edge" not in md
