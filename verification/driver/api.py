"""The Python API: build a scene in code, discretise it, step it with a callback, read, write.

It lives in `verification` because it runs the solvers (`cfcore` never imports `mps` or
`fem_reference`); it is a thin layer over the command line's own path, so a script and
`python -m verification run` produce the same numbers:

    SceneBuilder --build--> Scene --Simulation--> Discretisation, FirstOrderSystem
        --Simulation.run(callback)--> `verification.driver.run.run_scene` (GS4-1 via
        `cfcore.march.integrate` and its `observe(k, t, u)` hook) --> Result
        --Result.write--> `verification.driver.results.write_run` (result.json, fields.npz, XDMF)

`SceneBuilder.build` validates through `cfcore.scene_file.scene_from_dict`, so a scene built
in code is refused with the same one-line `SceneError` as the same keys in a TOML file
(docs/python-api.md).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cfcore.discretisation import Discretisation
from cfcore.regions import REGION_KEYS
from cfcore.scene import Scene, SceneError
from cfcore.scene_file import KEYS, TOP_KEYS, scene_from_dict, scene_to_toml
from cfcore.scene_reader import Reader
from cfcore.system import build_cf_system
from verification.driver.results import write_run
from verification.driver.run import RunResult, configure, discretise, run_scene

__all__ = ["SceneBuilder", "Simulation", "Result", "SceneError"]

StepCallback = Callable[[int, float, np.ndarray], None]


class SceneBuilder:
    """Chainable scene construction with the TOML file's keys as keyword arguments.

    Each call checks its key names at once (an unknown key fails where it is written);
    `build()` checks the values, with the TOML reader's messages ("material.k must be > 0,
    got -1", "boundary[1].side must be one of left, right, all for a interval, got 'top'").
    """

    def __init__(self, id: str, title: str = "", **top) -> None:
        Reader(top, "", TOP_KEYS)
        self._data: dict = {"id": id, "title": title, **top}

    def _table(self, name: str, keys: dict) -> SceneBuilder:
        keys = {k: v for k, v in keys.items() if v is not None}
        Reader(keys, name, KEYS[name])
        self._data[name] = {**self._data.get(name, {}), **keys}
        return self

    def _row(self, name: str, keys: dict) -> SceneBuilder:
        keys = {k: v for k, v in keys.items() if v is not None}
        rows = self._data.setdefault(name, [])
        Reader(keys, f"{name}[{len(rows)}]", KEYS[name])
        rows.append(keys)
        return self

    def material(self, k: float, rho: float, c: float, **keys) -> SceneBuilder:
        """k [W/m/K], rho [kg/m^3], c [J/kg/K]; tau, F_T or tau_q, tau_T for C/F models."""
        return self._table("material", {"k": k, "rho": rho, "c": c, **keys})

    def domain(self, shape: str, **keys) -> SceneBuilder:
        """Any domain table; the shortcuts below cover the built-in shapes."""
        return self._table("domain", {"shape": shape, **keys})

    def interval(self, length: float) -> SceneBuilder:
        """A 1D bar [0, length]."""
        return self.domain("interval", size=[length])

    def rectangle(self, lx: float, ly: float, thickness: float | None = None) -> SceneBuilder:
        """A 2D rectangle [0, lx] x [0, ly] (plate thickness optional)."""
        return self.domain("rectangle", size=[lx, ly], thickness=thickness)

    def box(self, lx: float, ly: float, lz: float) -> SceneBuilder:
        """A 3D box [0, lx] x [0, ly] x [0, lz]."""
        return self.domain("box", size=[lx, ly, lz])

    def disc(self, radius: float, thickness: float | None = None) -> SceneBuilder:
        """A 2D disc of the given radius centred at the origin (plate thickness optional)."""
        return self.domain("disc", radius=radius, thickness=thickness)

    def initial(self, T: float = 0.0, **bump) -> SceneBuilder:
        """Uniform initial temperature, optionally with bump_amplitude/center/width."""
        return self._table("initial", {"T": T, **bump})

    def boundary(self, side: str, kind: str, **keys) -> SceneBuilder:
        """One [[boundary]] row: value, gradient (temperature, flux), h, T_inf (convection)."""
        return self._row("boundary", {"side": side, "kind": kind, **keys})

    def source(self, shape: str, power: float, position=None, **keys) -> SceneBuilder:
        """One [[source]] row: radius, path [[until, vx, vy], ...], on [start, stop]."""
        return self._row("source", {"shape": shape, "power": power, "position": position,
                                    **keys})

    def region(self, name: str, box=None, group=None, **props) -> SceneBuilder:
        """One [[regions]] row: box [[lo], [hi]] or a gmsh group, and any of k, rho, c, tau,
        F_T overriding the material there (`cfcore.regions`)."""
        keys = {k: v for k, v in {"name": name, "box": box, "group": group, **props}.items()
                if v is not None}
        rows = self._data.setdefault("regions", [])
        Reader(keys, f"regions[{len(rows)}]", REGION_KEYS)
        rows.append(keys)
        return self

    def time(self, end: float, dt: float, outputs=None, probes=None,
             steady: bool | None = None) -> SceneBuilder:
        """End time, step, output times, probe points; steady=True for a steady scene."""
        return self._table("time", {"end": end, "dt": dt, "outputs": outputs,
                                    "probes": probes, "steady": steady})

    def integrator(self, preset: str | None = None, **keys) -> SceneBuilder:
        """The GS4 preset by name, or the [integrator] keys of the scene file."""
        return self._table("integrator", {"preset": preset, **keys})

    def discretization(self, **keys) -> SceneBuilder:
        """resolution, kernel_radius, formulation, frame, weight, variant."""
        return self._table("discretization", keys)

    def to_dict(self) -> dict:
        """The scene as the table a TOML file would hold (a copy)."""
        return {k: (dict(v) if isinstance(v, dict) else list(v) if isinstance(v, list) else v)
                for k, v in self._data.items()}

    def build(self, base_dir: str | Path | None = None) -> Scene:
        """The validated Scene (gmsh files resolve against base_dir, else the cwd)."""
        return scene_from_dict(self.to_dict(), base_dir=base_dir)

    def toml(self) -> str:
        """The built scene as TOML text, to save as a scene file."""
        return scene_to_toml(self.build())


class Simulation:
    """One scene, discretised once by one solver, ready to be stepped.

    solver: "mps" or "fem"; resolution, dt, integrator, formulation override the scene as the
    command line's options do (validated the same way); element: "P1" or "P2" (FEM).
    """

    def __init__(self, scene: Scene, solver: str = "mps", resolution: int | None = None,
                 dt: float | None = None, integrator: str | None = None,
                 formulation: str | None = None, element: str = "P1") -> None:
        if solver not in ("mps", "fem"):
            raise SceneError(f"solver must be 'mps' or 'fem', got {solver!r}")
        self.scene = configure(scene, resolution, dt, integrator, formulation)
        self.solver, self.element = solver, element
        self.discretisation: Discretisation = discretise(self.scene, solver, element)
        d = self.discretisation
        self.system = d.system or build_cf_system(d.operators, self.scene.material)

    @property
    def points(self) -> np.ndarray:
        """(N, d) where the output fields live (particles or mesh vertices)."""
        return self.discretisation.points

    @property
    def weights(self) -> np.ndarray:
        """(N,) particle volumes or lumped masses (times the thickness in 2D)."""
        return self.discretisation.weights

    def temperature(self, u: np.ndarray) -> np.ndarray:
        """Temperature at `points` of a full state u (as the callback of `run` receives)."""
        return self.discretisation.point_values @ self.system.temperature(u)

    def probe_values(self, u: np.ndarray) -> np.ndarray:
        """Temperature at the scene's probe points of a full state u."""
        return self.discretisation.probe_matrix @ self.system.temperature(u)

    def run(self, callback: StepCallback | None = None, every: int = 1,
            state: bool = False) -> Result:
        """March to the end time; callback(k, t, T) at every `every`-th step k (and the last).

        T is a fresh array of the temperature at `points`; with state=True the callback gets
        the full GS4 state u instead (a buffer reused between steps: copy what you keep).
        """
        if every < 1:
            raise SceneError(f"every must be >= 1, got {every}")
        steps = self.scene.time.steps
        hook = None
        if callback is not None:
            def hook(k: int, t: float, u: np.ndarray) -> None:
                if k % every == 0 or k == steps:
                    callback(k, t, u if state else self.temperature(u))

        run = run_scene(self.scene, self.solver, element=self.element, observe=hook,
                        discretisation=self.discretisation)
        return Result(run)


@dataclass
class Result:
    """The fields, probes, errors and energy of one run (`verification.driver.run.RunResult`)."""

    run: RunResult

    @property
    def times(self) -> np.ndarray:
        """The output times [s]."""
        return self.run.times

    @property
    def points(self) -> np.ndarray:
        """The output points (n, d) [m]."""
        return self.run.points

    def field(self, t: float | None = None) -> np.ndarray:
        """Temperature at `points` at output time t (default: the end time)."""
        k = len(self.times) - 1 if t is None else self._output_index(t)
        return self.run.T[k]

    def flux(self, t: float | None = None) -> np.ndarray | None:
        """Total heat flux (N, d) at `points` at output time t, where the solver gives it."""
        if self.run.q is None:
            return None
        return self.run.q[len(self.times) - 1 if t is None else self._output_index(t)]

    def _output_index(self, t: float) -> int:
        k = int(np.argmin(np.abs(self.times - t)))
        if abs(self.times[k] - t) > 1e-9 * max(abs(t), self.run.dt):
            kept = ", ".join(f"{x:g}" for x in self.times)
            raise SceneError(f"t = {t:g} is not an output time (kept: {kept})")
        return k

    def probes(self) -> tuple[np.ndarray, np.ndarray]:
        """(times (S,), T (S, n_probes)): the probe histories, every step."""
        return self.run.probe_times, self.run.probes

    @property
    def errors(self) -> dict:
        """Errors against the scene's analytic reference (empty without one)."""
        return self.run.errors

    @property
    def energy(self) -> dict:
        """stored, injected and their relative difference (null for open boundaries)."""
        return self.run.energy

    def write(self, out: str | Path) -> str:
        """result.json, fields.npz and fields.xdmf (+ .h5) into `out`; a short summary."""
        return write_run(self.run, Path(out))
