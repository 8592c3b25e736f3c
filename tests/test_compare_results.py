"""tools/compare_results.py reacts to a changed number, string, run or array, and to nothing
volatile (wall times, dates, cache keys)."""

import copy
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

TOOL = Path(__file__).resolve().parents[1] / "tools" / "compare_results.py"
spec = importlib.util.spec_from_file_location("compare_results", TOOL)
compare_results = importlib.util.module_from_spec(spec)
spec.loader.exec_module(compare_results)

BASE = {
    "quick": True, "generated": "2026-01-01 00:00:00", "wall_time": 10.0,
    "provenance": {"git_commit": "abc", "date": "x"},
    "studies": [{"name": "A", "observed_order": 2.01, "verdict": "pass",
                 "runs": [{"resolution": 10, "h": 0.1, "dt": 0.01, "error": 1e-3,
                           "wall_time": 1.0}]},
                {"name": "B", "observed_order": None, "verdict": "info", "runs": []}],
    "runs": [{"spec": {"scene": "s", "solver": "mps", "resolution": 10, "dt": 0.01},
              "scene": "s", "dt": 0.01, "errors": {"max": 0.5}, "key": "k1", "cached": False,
              "wall_time": 3.0},
             {"scene": "mms-x", "solver": "fem", "resolution": 8, "dt": 0.01,
              "errors": {"max": float("nan")}, "key": "k2", "wall_time": 1.0}],
}


def write(folder: Path, doc: dict, figures: dict | None = None) -> Path:
    folder.mkdir()
    (folder / "results.json").write_text(json.dumps(doc))
    if figures is not None:
        np.savez(folder / "figures.npz", **figures)
    return folder


def changed(path: list, value) -> dict:
    doc = copy.deepcopy(BASE)
    target = doc
    for p in path[:-1]:
        target = target[p]
    target[path[-1]] = value
    return doc


def test_volatile_keys_and_run_order_are_not_differences(tmp_path):
    doc = changed(["wall_time"], 99.0)
    doc["generated"], doc["provenance"] = "later", {"git_commit": "def"}
    doc["runs"] = [doc["runs"][1] | {"key": "k9", "wall_time": 7.0}, doc["runs"][0]]
    c = compare_results.compare(write(tmp_path / "a", BASE), write(tmp_path / "b", doc))
    assert c.diffs == [], c.diffs
    assert c.numbers > 5, c.numbers


@pytest.mark.parametrize("path, value, expect", [
    (["studies", 0, "observed_order"], 2.0100000000000002, "observed_order"),
    (["studies", 0, "verdict"], "fail", "verdict"),
    (["studies", 0, "runs", 0, "error"], 1.1e-3, "error"),
    (["runs", 0, "errors", "max"], 0.25, "max"),
    (["runs", 1, "errors", "max"], 0.0, "max"),
    (["runs", 0, "errors", "extra"], 1.0, "only in after"),
])
def test_a_known_difference_is_reported(tmp_path, path, value, expect):
    c = compare_results.compare(write(tmp_path / "a", BASE),
                                write(tmp_path / "b", changed(path, value)))
    assert len(c.diffs) == 1 and expect in c.diffs[0], c.diffs
    assert compare_results.main([str(tmp_path / "a"), str(tmp_path / "b")]) == 1


def test_rtol_admits_rounding_and_figures_are_compared(tmp_path):
    a = write(tmp_path / "a", BASE, {"a0": np.array([1.0, 2.0])})
    b = write(tmp_path / "b", changed(["studies", 0, "observed_order"], 2.01 * (1 + 1e-15)),
              {"a0": np.array([1.0, 2.5])})
    c = compare_results.compare(a, b, rtol=1e-12)
    assert len(c.diffs) == 1 and "figures.npz[a0]" in c.diffs[0], c.diffs
    assert c.max_rel == pytest.approx(0.2), c.max_rel
    assert compare_results.compare(a, a).diffs == []
