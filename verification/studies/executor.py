"""Run specs in parallel (process pool or dask.distributed) with a cache keyed by inputs + code.

A finished run is stored as cache/<key>.json (+ .npz fields) by an atomic rename, so a study
killed at any point and started again recomputes only the runs that had not finished.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import signal
import threading
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from cfcore.catalogue import SceneCatalogue
from verification.driver.run import run_scene
from verification.driver.safe_io import atomic_write, write_json_atomic
from verification.studies.layered_study import region_scene
from verification.studies.mms_regions import execute_region_cells, execute_region_mms
from verification.studies.mms_regions_variable import (
    execute_region_enthalpy,
    execute_region_mms_variable,
)
from verification.studies.mms_study import execute_mms
from verification.studies.variable_cf_study import execute_variable_cf
from verification.studies.variable_study import execute_variable
from verification.studies.warm_timing import timed_warm

PACKAGES = ("cfcore", "mps", "fem_reference", "verification")


@dataclass(frozen=True)
class RunSpec:
    """One solver run of a scene with overrides; `runner` names how (`RUNNERS`)."""

    scene: str
    solver: str = "mps"
    resolution: int | None = None
    dt: float | None = None
    integrator: str | None = None
    formulation: str | None = None
    element: str = "P1"
    start: str = "consistent"
    runner: str = "scene"  # a key of RUNNERS: how the run is made

    def label(self) -> str:
        """A short human label: scene, solver and the overrides that are set."""
        parts = [self.scene, self.solver]
        for name in ("formulation", "element", "integrator", "resolution", "dt"):
            value = getattr(self, name)
            mps_only = name == "formulation" and self.solver == "fem" and value != "dual"
            if value is not None and not mps_only and not (name == "element"
                                                           and self.solver != "fem"):
                parts.append(f"{value}")
        return " ".join(str(p) for p in parts)


def code_version() -> str:
    """Hash of the solver and verification sources: a code change invalidates the cache."""
    root = Path(__file__).resolve().parents[2]  # the tree holding the packages
    h = hashlib.sha256()
    for pkg in PACKAGES:
        for f in sorted((root / pkg).rglob("*.py")):
            h.update(f.relative_to(root).as_posix().encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:16]


def spec_key(spec: RunSpec, version: str) -> str:
    """The cache key of a spec under a code version."""
    text = json.dumps(asdict(spec), sort_keys=True) + version
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def execute(spec: RunSpec) -> tuple[dict, dict]:
    """Run one spec with its runner; return (numbers for results.json, fields for figures)."""
    try:
        runner = RUNNERS[spec.runner]
    except KeyError:
        raise ValueError(f"run spec {spec.label()}: unknown runner {spec.runner!r} "
                         f"(one of {', '.join(RUNNERS)})") from None
    return runner(spec)


def execute_scene(spec: RunSpec) -> tuple[dict, dict]:
    """Run one spec of a catalogue scene through `run_scene`."""
    return _run_scene_spec(spec, SceneCatalogue().get(spec.scene))


def execute_regions(spec: RunSpec) -> tuple[dict, dict]:
    """Run one spec of a several-material scene (`studies.layered_study`) through `run_scene`."""
    return _run_scene_spec(spec, region_scene(spec.scene))


def _run_scene_spec(spec: RunSpec, scene) -> tuple[dict, dict]:
    """`run_scene` of a spec's scene: (numbers for results.json, fields for figures)."""
    r = run_scene(scene, solver=spec.solver, resolution=spec.resolution, dt=spec.dt,
                  integrator=spec.integrator, formulation=spec.formulation,
                  element=spec.element, start=spec.start)
    h = scene.domain.extent / r.resolution
    numbers = {
        "spec": asdict(spec), "scene": scene.id, "solver": spec.solver,
        "resolution": r.resolution, "h": h, "dt": r.dt, "integrator": r.integrator,
        "formulation": r.formulation, "unknowns": r.unknowns, "steps": r.steps,
        "wall_time": r.wall_time, "errors": r.errors, "energy": r.energy, "mach": r.mach,
    }
    fields = {"points": r.points, "weights": r.weights, "times": r.times, "T": r.T,
              "probe_times": r.probe_times, "probes": r.probes,
              "cells": _simplex_cells(r.cells, r.points.shape[1])}
    return numbers, fields


# How a study's runs are made (`Study.runner`): the executor knows no scene names.
RUNNERS: dict[str, Callable[[RunSpec], tuple[dict, dict]]] = {
    "scene": execute_scene,  # catalogue scenes
    "regions": execute_regions,  # several materials (studies.layered_study)
    "mms": execute_mms,  # manufactured solutions (studies.mms_study)
    "regions-mms": execute_region_mms,  # material-jump MMS (studies.mms_regions)
    "regions-mms-var": execute_region_mms_variable,  # jump MMS with k(T), c(T)
    "regions-enthalpy": execute_region_enthalpy,  # bead with c(T): enthalpy defect
    "regions-cells": execute_region_cells,  # dual FEM layers at the P0 cells (mms_regions)
    "variable": execute_variable,  # k(T), c(T), radiation (studies.variable_study)
    "variable-cf": execute_variable_cf,  # C/F with k(T), c(T), tau(T) (variable_cf_study)
}


def _simplex_cells(cells: list, dim: int) -> np.ndarray:
    """The (n_cells, dim + 1) simplices of a mesh's cell blocks; (0, dim + 1) for particles."""
    blocks = [np.asarray(c) for _, c in cells if np.ndim(c) == 2 and np.shape(c)[1] == dim + 1]
    return np.concatenate(blocks) if blocks else np.zeros((0, dim + 1), dtype=np.int64)


def _cached_execute(spec: RunSpec, cache: str, key: str) -> dict:
    """Worker: run (again when the first run paid numba's compilation, `timed_warm`), then
    store fields and numbers (numbers last: their presence = done)."""
    numbers, fields = timed_warm(lambda: execute(spec))
    cache_dir = Path(cache)
    atomic_write(cache_dir / f"{key}.npz", lambda p: np.savez_compressed(p, **fields))
    write_json_atomic(cache_dir / f"{key}.json", numbers, indent=None)
    return numbers


def load_fields(cache: Path, key: str) -> dict:
    """The cached fields of a run (points, weights, times, T, probes, cells)."""
    with np.load(cache / f"{key}.npz") as data:
        return {k: data[k] for k in data.files}


def run_specs(specs: Iterable[RunSpec], cache: Path, jobs: int = 2, executor: str = "local",
              scheduler: str | None = None,
              progress: Callable[[int, int, str], None] | None = None) -> dict[RunSpec, dict]:
    """Every spec's numbers (with 'key' for its fields), computing only uncached ones."""
    cache.mkdir(parents=True, exist_ok=True)
    version = code_version()
    specs = list(dict.fromkeys(specs))
    out: dict[RunSpec, dict] = {}
    todo = []
    for spec in specs:
        key = spec_key(spec, version)
        path = cache / f"{key}.json"
        if path.exists():
            out[spec] = json.loads(path.read_text()) | {"key": key, "cached": True}
        else:
            todo.append((spec, key))
    done = len(out)
    total = len(specs)
    if progress:
        progress(done, total, f"{done} cached")
    if not todo:
        return out

    def finish(spec: RunSpec, key: str, numbers: dict) -> None:
        nonlocal done
        out[spec] = numbers | {"key": key, "cached": False}
        done += 1
        if progress:
            progress(done, total, spec.label())

    if executor == "dask":
        _run_dask(todo, str(cache), jobs, scheduler, finish)
    elif jobs <= 1:
        for s, k in todo:
            finish(s, k, _cached_execute(s, str(cache), k))
    else:
        _run_pool(todo, str(cache), jobs, finish)
    return out


Finish = Callable[[RunSpec, str, dict], None]


def _run_dask(todo: list[tuple[RunSpec, str]], cache: str, jobs: int, scheduler: str | None,
              finish: Finish) -> None:
    """The uncached runs on a dask.distributed cluster (a local one unless `scheduler`)."""
    from distributed import Client  # lazy: optional dependency (dask)
    from distributed import as_completed as dask_completed  # lazy: optional (dask)

    client = Client(scheduler) if scheduler else Client(n_workers=jobs, threads_per_worker=1,
                                                         processes=True)
    try:
        futures = {client.submit(_cached_execute, s, cache, k, pure=False): (s, k)
                   for s, k in todo}
        for fut in dask_completed(futures):
            finish(*futures[fut], fut.result())
    finally:
        client.close()


def _run_pool(todo: list[tuple[RunSpec, str]], cache: str, jobs: int, finish: Finish) -> None:
    """The uncached runs on `jobs` spawned worker processes."""
    # spawned, not forked: a child forked after the parent has used CHOLMOD (OpenMP) or
    # threaded BLAS hung in its first factorisation (quick matrix under pytest, measured)
    pool = ProcessPoolExecutor(max_workers=jobs, initializer=_ignore_sigint,
                               mp_context=multiprocessing.get_context("spawn"))
    try:
        # the workers are spawned by these submits; started with SIGINT ignored they keep it
        # ignored from their first instruction (Python installs its Ctrl-C handler only over
        # SIG_DFL). The initializer alone left a window: a Ctrl-C while a worker was still
        # importing the study modules printed that worker's traceback (measured, `all`).
        # A Ctrl-C in the few milliseconds of submitting is ignored; the next one counts.
        main = threading.current_thread() is threading.main_thread()  # signal's own rule
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
        try:
            futures = {pool.submit(_cached_execute, s, cache, k): (s, k) for s, k in todo}
        finally:
            if main:
                signal.signal(signal.SIGINT, previous)
        for fut in as_completed(futures):
            finish(*futures[fut], fut.result())
    except KeyboardInterrupt:  # Ctrl-C: stop the other runs now
        _stop(pool)
        raise
    finally:  # a failed run: the others still finish (and are cached), as before
        pool.shutdown()


def _ignore_sigint() -> None:
    """Pool workers: Ctrl-C reaches the whole process group; only the parent reacts to it
    (a worker would print its own traceback). The parent stops the workers."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel queued runs and end running ones: their unfinished cache entries are never
    written (numbers are stored last), so nothing half-done remains."""
    processes = list((pool._processes or {}).values())  # no public handle on the workers
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        p.terminate()
    for p in processes:
        p.join(timeout=5)
