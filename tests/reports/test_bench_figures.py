"""The bench's time-to-error section: envelopes and the figure per problem."""

import json

from reports.bench_figures import envelope
from reports.report import render_report
from tests.reports.test_report import synthetic_results


def test_envelope_keeps_the_lower_left_front():
    pts = [(1.0, 1e-2), (2.0, 2e-2), (3.0, 1e-3), (0.5, 5e-2), (4.0, 1e-3), (5.0, 0.0)]
    assert envelope(pts) == [(0.5, 5e-2), (1.0, 1e-2), (3.0, 1e-3)]


def test_time_to_error_rows_and_curves_rendered(tmp_path):
    runs = [{"peer": "ours", "config": "mps pairwise gear", "n": n, "steps": 10,
             "wall_s": 1e-3 * n, "error": 1.0 / n**2} for n in (10, 20, 40)]
    runs += [{"peer": "PETSc TS BDF2 (FD)", "n": n, "steps": 10, "wall_s": 2e-3 * n,
              "error": 1.0 / n**2, "error_moved": 0.5} for n in (10, 20, 40)]
    row = {"problem": "erf-bar", "target": 1e-3, "ours_s": 0.04,
           "ours_config": "mps pairwise gear n=40 steps=10", "peer": "PETSc TS BDF2 (FD)",
           "peer_s": 0.08, "speedup": 2.0}
    (tmp_path / "bench").mkdir()
    (tmp_path / "bench" / "peers.json").write_text(json.dumps(
        {"time_to_error": [row], "cases": {"erf-bar": {"norm": "l2", "targets": [1e-3],
                                                       "runs": runs}},
         "notes": ["scikit-fem skipped: test"], "single_threaded": True}))
    (tmp_path / "results.json").write_text(json.dumps(synthetic_results()))
    html = render_report(tmp_path / "results.json", tmp_path).read_text()
    assert 'alt="time to error erf-bar"' in html, html[-2000:]
    assert "mps pairwise gear n=40 steps=10" in html and "scikit-fem skipped: test" in html
    assert (tmp_path / "figures" / "tte-erf-bar.png").exists()
