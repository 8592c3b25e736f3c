"""`verification all` killed with SIGKILL and restarted recomputes only the unfinished runs,
and the previous index.html stays intact until the new report is complete."""

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
STUDIES = "carey-tsai"  # 6 studies (with the CN runs: Figs. 18 a, c, e at the thesis's dt and
# the space order at dt 1.25e-4), 17 runs of about a second each: the test stays < 60 s
RUNS = 17
PREVIOUS = "<!doctype html><html><body>previous report</body></html>\n"


def _start(out: Path) -> subprocess.Popen:
    env = dict(os.environ, CF_HEAT_STUDIES=STUDIES, PYTHONUNBUFFERED="1")
    return subprocess.Popen(
        [sys.executable, "-m", "verification", "all", "--quick", "--jobs", "1", "--out",
         str(out)], cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True, start_new_session=True)


def _finished(cache: Path) -> list[Path]:
    return sorted(p for p in cache.glob("*.json") if not p.name.startswith("."))


def _wait_for(cond, timeout: float) -> bool:
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if cond():
            return True
        time.sleep(0.02)
    return False


def _kill(p: subprocess.Popen) -> None:
    os.killpg(p.pid, signal.SIGKILL)
    p.wait(timeout=30)
    assert p.returncode == -signal.SIGKILL, p.returncode


def _counts(stderr: str) -> tuple[int, int, int]:
    """(cached, total, computed) from the progress lines '[k/total] ...'."""
    first = re.search(r"\[(\d+)/(\d+)\] (\d+) cached", stderr)
    assert first, stderr
    cached, total = int(first.group(1)), int(first.group(2))
    computed = len(re.findall(r"^\[\d+/\d+\] (?!\d+ cached)", stderr, flags=re.M))
    return cached, total, computed


def test_sigkill_then_resume(tmp_path):
    out = tmp_path / "report"
    out.mkdir()
    index = out / "index.html"
    index.write_text(PREVIOUS)
    cache = out / "cache"

    # 1. killed in the middle of the runs
    p = _start(out)
    assert _wait_for(lambda: len(_finished(cache)) >= 3 or p.poll() is not None, 50)
    _kill(p)
    done = _finished(cache)
    numbers = {f.name: json.loads(f.read_text()) for f in done}  # complete JSON, never torn
    for f in done:
        assert f.with_suffix(".npz").exists(), f  # fields are stored before the numbers
    assert 3 <= len(done) < RUNS, len(done)
    assert index.read_text() == PREVIOUS

    # 2. restarted: only the missing runs are computed; killed once results.json appears
    p = _start(out)
    results = out / "results.json"
    assert _wait_for(lambda: results.exists() or p.poll() is not None, 55)
    _kill(p)
    cached, total, computed = _counts(p.stderr.read())
    assert (cached, total) == (len(done), RUNS), (cached, total, len(done))
    assert computed == total - cached, (computed, total, cached)
    for name, value in numbers.items():  # cached runs were not recomputed
        assert json.loads((cache / name).read_text()) == value, name
    text = index.read_text()
    assert text == PREVIOUS or text.rstrip().endswith("</html>"), text[-200:]

    # 3. run to the end: everything is cached, the new report replaces the previous one
    p = _start(out)
    _, err = p.communicate(timeout=55)
    assert p.returncode == 0, err[-2000:]
    cached, total, computed = _counts(err)
    assert (cached, computed) == (RUNS, 0), (cached, computed)
    new = index.read_text()
    assert new != PREVIOUS and new.rstrip().endswith("</html>") and "carey-tsai" in new
    assert not list(out.glob(".index.html*")), list(out.glob(".*"))
