"""Where a results.json came from: package and library versions, git commit, cores, date."""

from __future__ import annotations

import os
import subprocess
import time
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]  # the checkout holding the packages


def _version(dist: str) -> str:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "unknown"


def git_commit(root: Path = ROOT) -> str:
    """HEAD's hash (+ "-dirty" with uncommitted changes), or "unknown" outside a checkout."""
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], check=True,
                              capture_output=True, text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--",
                                "cfcore", "mps", "fem_reference", "verification", "reports"],
                               check=True, capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head + ("-dirty" if dirty.strip() else "") if head else "unknown"


def provenance() -> dict:
    """The `provenance` block of results.json."""
    import numpy
    import scipy

    return {
        "package": "cf-heat", "version": _version("cf-heat"), "git_commit": git_commit(),
        "numpy": numpy.__version__, "scipy": scipy.__version__,
        "scikit-fem": _version("scikit-fem"), "cores": os.cpu_count(),
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
