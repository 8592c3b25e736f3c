"""The one JSON sanitiser, the atomic writers and the folder lock."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from verification.driver.safe_io import (
    LOCK_NAME,
    FolderBusy,
    dumps,
    folder_lock,
    jsonable,
    write_json_atomic,
    write_set,
)

NAMES = ("a.txt", "b.txt")


@pytest.mark.parametrize("value,expected", [
    (np.float64(np.nan), None), (float("inf"), None), (-np.inf, None), (np.float32(0.5), 0.5),
    (np.int64(7), 7), (np.bool_(True), True), (True, True), (np.array([1.0, np.nan]), [1.0, None]),
    ((1, np.int32(2)), [1, 2]), ({3: np.array([[1]])}, {"3": [[1]]}), (Path("x/y"), "x/y"),
    ("é", "é"), (None, None),
])
def test_jsonable(value, expected):
    got = jsonable(value)
    assert got == expected and type(got) is type(expected), (value, got)


def test_drop_keys_at_every_level_and_strict_json():
    data = {"points": [1], "run": {"points": [2], "error": np.nan, "T": np.ones(2)}}
    assert jsonable(data, frozenset({"points"})) == {"run": {"error": None, "T": [1.0, 1.0]}}
    assert json.loads(dumps(data)) == {"points": [1], "run": {"points": [2], "error": None,
                                                              "T": [1.0, 1.0]}}


def test_json_write_replaces_whole_file(tmp_path):
    path = tmp_path / "sub" / "r.json"
    write_json_atomic(path, {"x": 1})
    write_json_atomic(path, {"x": np.float64(2.5)})
    assert json.loads(path.read_text()) == {"x": 2.5}
    assert sorted(p.name for p in path.parent.iterdir()) == ["r.json"]


def _writer(tag: str):
    def write(folder: Path) -> None:
        for n in NAMES:
            (folder / n).write_text(f"{tag} {n}")
    return write


def _contents(out: Path) -> dict[str, str]:
    return {p.name: p.read_text() for p in sorted(out.iterdir())}


@pytest.mark.parametrize("foreign", [False, True], ids=["own-folder", "shared-folder"])
def test_write_set_replaces_the_set(tmp_path, foreign):
    out = tmp_path / "out"
    write_set(out, NAMES, _writer("old"))
    if foreign:  # someone else's file: the set is renamed in file by file, theirs stays
        (out / "notes.md").write_text("mine")
    write_set(out, NAMES, _writer("new"))
    expected = {n: f"new {n}" for n in NAMES} | ({"notes.md": "mine"} if foreign else {})
    assert _contents(out) == expected
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no staging folder left


def test_write_set_into_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write_set(Path("."), NAMES, _writer("old"))
    write_set(Path("."), NAMES, _writer("new"))
    assert _contents(tmp_path) == {n: f"new {n}" for n in NAMES}


def test_failed_write_keeps_the_previous_set(tmp_path):
    out = tmp_path / "out"
    write_set(out, NAMES, _writer("old"))

    def half(folder: Path) -> None:
        (folder / NAMES[0]).write_text("new")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_set(out, NAMES, half)
    assert _contents(out) == {n: f"old {n}" for n in NAMES}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    with pytest.raises(RuntimeError, match="not written"):
        write_set(out, NAMES, lambda folder: None)
    assert _contents(out) == {n: f"old {n}" for n in NAMES}


def test_lock_is_exclusive_and_names_the_owner(tmp_path):
    with folder_lock(tmp_path) as lock:
        assert lock.read_text().strip() == str(os.getpid())
        with pytest.raises(FolderBusy, match=f"{tmp_path}.*pid {os.getpid()}"):
            with folder_lock(tmp_path):
                pass
    assert not (tmp_path / LOCK_NAME).exists()


def test_stale_lock_of_a_dead_process_is_taken_over(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True).stdout.strip()
    (tmp_path / LOCK_NAME).write_text(f"{dead}\n")
    with folder_lock(tmp_path) as lock:
        assert lock.read_text().strip() == str(os.getpid())
