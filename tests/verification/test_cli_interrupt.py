"""Interrupted commands: `run --out DIR` killed at any moment leaves the previous complete set
of result.json, fields.npz and fields.xdmf + .h5 or the new one; Ctrl-C exits 130 with one
line for every subcommand; a second `all` on a folder in use stops at once."""

import contextlib
import io
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import meshio
import numpy as np
import pytest

from verification.driver.cli import main
from verification.driver.safe_io import LOCK_NAME, folder_lock

ROOT = Path(__file__).resolve().parents[2]
SET = ["fields.h5", "fields.npz", "fields.xdmf", "result.json"]
OLD, NEW = 20, 40  # resolutions of the previous and the new set: 21 and 41 particles
# The CLI with a pause injected at one point, announced on stderr, so a signal can be aimed
# at that point: "write" = after fields.npz is in the staging folder, "swap" = after the new
# set replaced the old one but before the old one is removed, "start" = the command began.
HARNESS = """
import signal, sys, time
# a terminal's Ctrl-C meets Python's default handling: undo a SIGINT disposition or mask the
# child may inherit from the pytest process (after a full run it arrived ignored or blocked)
signal.signal(signal.SIGINT, signal.default_int_handler)
signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
import verification.driver.cli as cli, verification.driver.results as results
import verification.driver.safe_io as io
where = sys.argv.pop(1)
def pause(f):
    def wrapped(*a, **k):
        out = f(*a, **k)
        print("PAUSE", file=sys.stderr, flush=True)
        time.sleep(60)
        return out
    return wrapped
if where == "write":
    results.write_fields_npz = pause(results.write_fields_npz)
elif where == "swap":
    io._commit_swap = pause(io._commit_swap)
elif where == "start":
    command = sys.argv[1]
    original = cli.COMMANDS[command]
    def started(args):
        print("PAUSE", file=sys.stderr, flush=True)
        return original(args)
    cli.COMMANDS[command] = started
from verification.__main__ import run
sys.exit(run())
"""


def _cli(argv: list[str]) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(argv)
    return rc, err.getvalue()


def _start(where: str, argv: list[str], **env) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", HARNESS, where, *argv], cwd=ROOT,
                            env=dict(os.environ, PYTHONUNBUFFERED="1", **env),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def _wait_line(p: subprocess.Popen, text: str, timeout: float = 60) -> list[str]:
    """Read stderr until a line containing `text`; return the lines read."""
    lines, t_end = [], time.monotonic() + timeout
    while time.monotonic() < t_end:
        line = p.stderr.readline()
        if not line:
            break
        lines.append(line.rstrip("\n"))
        if text in line:
            return lines
    raise AssertionError(f"no {text!r} on stderr: {lines}")


def _signal(p: subprocess.Popen, sig: int) -> str:
    os.killpg(p.pid, sig)  # the whole process group, as a terminal's Ctrl-C does
    _, rest = p.communicate(timeout=60)
    return rest


def _the_set(out: Path) -> int:
    """Check that `out` holds one complete, self-consistent set; return its resolution."""
    assert sorted(p.name for p in out.iterdir()) == SET, sorted(p.name for p in out.iterdir())
    res = json.loads((out / "result.json").read_text())
    with np.load(out / "fields.npz") as f:
        points, T = f["points"], f["T"]
    assert points.shape == (res["resolution"] + 1, 1), (points.shape, res["resolution"])
    with meshio.xdmf.TimeSeriesReader(str(out / "fields.xdmf")) as reader:
        reader.read_points_cells()
        assert reader.num_steps == len(T), (reader.num_steps, len(T))
        _, point_data, _ = reader.read_data(reader.num_steps - 1)
    assert np.array_equal(point_data["T"], T[-1]), "fields.h5 and fields.npz disagree"
    return res["resolution"]


def _stages(out: Path, pid: int | str = "") -> list[Path]:
    return sorted(out.parent.glob(f".{out.name}.stage.{pid}*"))


@pytest.fixture
def previous(tmp_path) -> Path:
    out = tmp_path / "erf"
    assert _cli(["run", "erf-bar", "--resolution", str(OLD), "--out", str(out)])[0] == 0
    assert _the_set(out) == OLD
    return out


def _run(where: str, out: Path) -> subprocess.Popen:
    return _start(where, ["run", "erf-bar", "--resolution", str(NEW), "--out", str(out)])


def test_sigkill_while_writing_keeps_the_previous_set(previous):
    p = _run("write", previous)
    _wait_line(p, "PAUSE")
    _signal(p, signal.SIGKILL)
    assert p.returncode == -signal.SIGKILL
    assert _the_set(previous) == OLD
    assert len(_stages(previous)) == 1  # the half-written new set, beside the folder
    assert _cli(["run", "erf-bar", "--resolution", str(NEW), "--out", str(previous)])[0] == 0
    assert _the_set(previous) == NEW
    assert _stages(previous) == []  # the killed writer's leftovers are swept


def test_sigkill_after_the_swap_leaves_the_new_set(previous):
    p = _run("swap", previous)
    _wait_line(p, "PAUSE")
    _signal(p, signal.SIGKILL)
    assert _the_set(previous) == NEW
    [stage] = _stages(previous)  # now holding the previous set, removed by the next writer
    assert json.loads((stage / "result.json").read_text())["resolution"] == OLD


def test_sigkill_at_random_moments_of_the_write(previous):
    """Kills aimed at the write phase: a random delay after the staging folder appears (the
    folder lives about 0.4 s: meshio and h5py are imported, then the four files written)."""
    rng = random.Random(17)
    seen = set()
    for _ in range(4):
        p = _run("none", previous)
        t_end = time.monotonic() + 60
        while not _stages(previous, f"{p.pid}.") and p.poll() is None \
                and time.monotonic() < t_end:
            time.sleep(0.0005)
        time.sleep(rng.uniform(0.0, 0.6))
        try:
            _signal(p, signal.SIGKILL)
        except ProcessLookupError:  # the run had already finished (and been reaped by poll):
            assert p.returncode == 0, p.returncode  # a kill after the end is no kill at all
        seen.add(_the_set(previous))
        assert seen <= {OLD, NEW}, seen
        if _the_set(previous) == NEW:  # start each round from the previous set again
            assert _cli(["run", "erf-bar", "--resolution", str(OLD),
                         "--out", str(previous)])[0] == 0


def test_sigint_while_writing(previous):
    p = _run("write", previous)
    _wait_line(p, "PAUSE")
    err = _signal(p, signal.SIGINT)
    assert p.returncode == 130 and err == "interrupted\n", (p.returncode, err)
    assert _the_set(previous) == OLD
    assert _stages(previous) == []  # Ctrl-C cleans up after itself


COMMANDS = {
    "run": ["run", "carey-tsai", "--resolution", "20000"],  # about 30 s uninterrupted
    "all": ["all", "--quick", "--jobs", "2"],
    "bench": ["bench", "--quick"],
    "stability": ["stability", "--stress"],
}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_ctrl_c_prints_one_line_and_exits_130(command, tmp_path):
    argv = COMMANDS[command] + (["--out", str(tmp_path / "out")] if command != "stability"
                                else [])
    p = _start("start", argv, CF_HEAT_STUDIES="carey-tsai")
    _wait_line(p, "PAUSE")
    time.sleep(1.5)  # inside the work (a pool of two workers for `all`)
    err = _signal(p, signal.SIGINT)
    lines = [ln for ln in err.splitlines() if not ln.startswith("[")]  # `all`'s progress
    assert p.returncode == 130 and lines == ["interrupted"], (p.returncode, err[-3000:])
    # no worker outlives the command: spawned pool workers and multiprocessing's resource
    # tracker leave within moments of the parent (polled for up to 5 s)
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline:
        try:
            os.killpg(p.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.05)
    with pytest.raises(ProcessLookupError):
        os.killpg(p.pid, 0)
    assert not (tmp_path / "out" / LOCK_NAME).exists()


def test_second_all_on_a_folder_in_use_stops_at_once(tmp_path):
    out = tmp_path / "report"
    first = _start("start", ["all", "--quick", "--jobs", "1", "--out", str(out)],
                   CF_HEAT_STUDIES="carey-tsai")
    try:
        _wait_line(first, "[0/")  # the lock is taken before the runs start
        assert (out / LOCK_NAME).read_text().strip() == str(first.pid)
        t0 = time.perf_counter()
        rc, err = _cli(["all", "--quick", "--studies", "carey-tsai", "--out", str(out)])
        elapsed = time.perf_counter() - t0
    finally:
        _signal(first, signal.SIGKILL)
    assert rc == 1 and len(err.strip().splitlines()) == 1, (rc, err)
    assert str(out) in err and f"pid {first.pid}" in err, err
    assert elapsed < 1.0, elapsed
    # the killed owner's lock file stays behind, naming a dead pid: it is stale and taken over
    assert (out / LOCK_NAME).read_text().strip() == str(first.pid)
    with folder_lock(out) as lock:
        assert lock.read_text().strip() == str(os.getpid())
    assert not (out / LOCK_NAME).exists()
