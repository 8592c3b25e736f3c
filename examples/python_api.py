"""The Python API in one script: a Fourier bar whose wall is stepped to 100 K, built in code,
run with MPS and with the FEM, watched step by step, compared with the exact solution and
written as result.json + XDMF.  Run:  python examples/python_api.py [--out DIR]

The heat that has entered through the wall by time t is, for a semi-infinite body,
E(t) = 2 k T_s sqrt(t / (pi alpha)) per unit area (Carslaw & Jaeger 2.4); the bar is long
enough (erfc(L / sqrt(alpha t)) ~ 1e-10 at the end) for that to hold to the digits shown.
"""

import argparse
import math
import tempfile
from pathlib import Path

from verification.driver.api import SceneBuilder, Simulation


def build_scene():
    return (SceneBuilder("api-erf-bar", "Fourier bar, wall stepped to 100 K",
                         references=["erf-images"])
            .material(k=10.0, rho=1.0, c=1.0)
            .interval(1.0)
            .initial(T=0.0)
            .boundary("left", "temperature", value=100.0)
            .boundary("right", "insulated")
            .time(end=0.005, dt=1e-4, outputs=[0.001, 0.005], probes=[[0.1], [0.2]])
            .build())


def main(out: Path) -> dict:
    scene = build_scene()
    k, alpha, T_s = scene.material.k, scene.material.alpha, 100.0
    report = {}
    for solver in ("mps", "fem"):
        sim = Simulation(scene, solver=solver, resolution=200)
        rho_c_w = scene.material.rho * scene.material.c * sim.weights
        entered = []  # (t, heat in the bar) every 10 steps, from the callback

        def watch(k_step, t, T, rho_c_w=rho_c_w, entered=entered):
            entered.append((t, float(rho_c_w @ T)))

        result = sim.run(watch, every=10)
        t_end, E_end = entered[-1]
        E_exact = 2.0 * k * T_s * math.sqrt(t_end / (math.pi * alpha))
        times, probes = result.probes()
        summary = result.write(out / solver)
        report[solver] = {
            "relative_l2": result.errors["relative_l2"],
            "heat_error": abs(E_end - E_exact) / E_exact,
            "probe_x0.1": float(probes[-1, 0]),
            "callbacks": len(entered),
        }
        print(f"{solver}: {len(sim.points)} points, relative L2 error at t = {t_end:g}: "
              f"{result.errors['relative_l2']:.3e}")
        print(f"  heat in the bar {E_end:.5f} J/m^2, exact {E_exact:.5f} "
              f"(relative {report[solver]['heat_error']:.2e}, {len(entered)} callbacks)")
        print(f"  T at x = 0.1 at t = {times[-1]:g}: {probes[-1, 0]:.4f} K; "
              f"T(x = 0.1) from the field at t = 0.001: "
              f"{result.field(0.001)[abs(result.points[:, 0] - 0.1).argmin()]:.4f} K")
        print("  " + summary.splitlines()[-1].strip())
    return report


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="output folder (default: a "
                        "temporary one)")
    args = parser.parse_args()
    if args.out is None:
        with tempfile.TemporaryDirectory() as tmp:
            main(Path(tmp))
    else:
        main(args.out)
