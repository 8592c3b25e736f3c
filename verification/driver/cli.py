"""Command-line interface: list, show, run, all, stability, bench (docs/output-contract.md#cli).

Bad input exits 1 with a one-line message, never a traceback; Ctrl-C exits 130 with one line.
Each command imports what it needs when it runs (the `# lazy` imports): the solvers, the
study matrix and the reports cost seconds to import and `--help` or `list` need none of them.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import asdict
from pathlib import Path

# not from cfcore.march or cfcore.newton: numba slows --help
from cfcore.divergence import DivergenceError, NewtonError
from cfcore.gs4 import IntegratorError
from cfcore.material import MaterialError
from cfcore.scene import SceneError
from verification.driver.safe_io import FolderBusy, dumps, folder_lock


class UserError(Exception):
    """Bad command-line input: reported in one line, exit 1."""


USER_ERRORS = (UserError, SceneError, MaterialError, IntegratorError, DivergenceError,
               NewtonError, FolderBusy)
STUDIES_ENV = "CF_HEAT_STUDIES"  # `all`: keep only studies whose name contains this text


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse would exit 2 with usage text
        raise UserError(message)


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"expected a number >= 1, got {n}")
    return n


def _positive_float(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (x > 0.0 and x < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a finite number > 0, got {text}")
    return x


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every command (bad input raises UserError, not exit 2)."""
    prog = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else ""
    if prog in ("", "__main__.py", "-c") or prog.endswith(".py"):
        prog = "python -m verification"
    p = _Parser(prog=prog, description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    s = sub.add_parser("list", help="the scene catalogue")
    s.add_argument("--json", action="store_true")
    s = sub.add_parser("show", help="all parameters and notes of a scene")
    s.add_argument("scene", help="catalogue id or path to a TOML scene file")
    s = sub.add_parser("run", help="run one scene with one solver")
    s.add_argument("scene")
    s.add_argument("--solver", choices=("mps", "fem", "exact"), default="mps")
    s.add_argument("--resolution", type=_positive_int)
    s.add_argument("--dt", type=_positive_float)
    s.add_argument("--rtol", type=_positive_float, help="adaptive steps (cfcore.adaptive) to "
                   "this relative local error, from --dt or the scene's dt")
    s.add_argument("--atol", type=_positive_float, help="adaptive steps: absolute local error [K]")
    s.add_argument("--integrator")
    s.add_argument("--formulation")
    s.add_argument("--element", choices=("P1", "P2"), default="P1", help="FEM temperature element")
    s.add_argument("--variant", help="ours (default), thesis, or errata flags e.g. E1,E6 "
                   "(cfcore.variant)")
    s.add_argument("--out", type=Path)
    s = sub.add_parser("all", help="the verification study matrix and its report")
    s.add_argument("--quick", action="store_true")
    s.add_argument("--out", type=Path, default=Path("build/report"))
    s.add_argument("--jobs", type=_positive_int, default=2)
    s.add_argument("--executor", choices=("local", "dask"), default="local")
    s.add_argument("--scheduler")
    s.add_argument("--studies", default=os.environ.get(STUDIES_ENV),
                   help=f"keep only studies whose name contains this text (env {STUDIES_ENV})")
    s = sub.add_parser("stability", help="GS4 preset spectral radii and orders")
    s.add_argument("--json", action="store_true")
    s.add_argument("--stress", action="store_true")
    s = sub.add_parser("bench", help="work-precision and cost benchmarks")
    s.add_argument("--quick", action="store_true")
    s.add_argument("--json", action="store_true")
    s.add_argument("--out", type=Path, default=Path("build/bench"))
    s.add_argument("--only", metavar="NAME[,NAME]",
                   help="run only these benchmarks (comma-separated; e.g. ivp,thesis)")
    return p


def resolve_scene(name: str):
    """A catalogue id, or a path to a TOML scene file."""
    path = Path(name)
    try:
        is_path = name.endswith(".toml") or path.exists()
        if is_path and path.is_dir():
            raise UserError(f"scene file {name} is a folder, not a file")
        if is_path and not path.is_file():
            raise UserError(f"scene file {name} does not exist")
    except OSError as exc:  # e.g. a name too long for the file system
        raise UserError(f"scene {name!r}: {exc.strerror}") from None
    if is_path:
        from cfcore.scene_file import load_scene  # lazy: start-up time

        try:
            return load_scene(path)
        except OSError as exc:
            raise UserError(f"scene file {name}: {exc.strerror}") from None
        except UnicodeDecodeError:
            raise UserError(f"scene file {name} is not UTF-8 text") from None
    from cfcore.catalogue import SceneCatalogue  # lazy: start-up time

    return SceneCatalogue().get(name)


def check_out_dir(out: Path | None) -> None:
    """Fail before any work when `--out` cannot become a folder we write in."""
    if out is None:
        return
    try:
        if out.exists() and not out.is_dir():
            raise UserError(f"--out {out} is a file, not a folder")
        base = Path(os.path.abspath(out))
        while not base.exists():
            base = base.parent
        if not base.is_dir():
            raise UserError(f"--out {out}: {base} is a file, not a folder")
        if not os.access(base, os.W_OK | os.X_OK):
            raise UserError(f"--out {out}: cannot write in {base}")
    except OSError as exc:  # e.g. a name too long for the file system
        raise UserError(f"--out {out}: {exc.strerror}") from None


def _cannot_write(out: Path, exc: OSError) -> UserError:
    where = f" ({exc.filename})" if exc.filename else ""
    return UserError(f"cannot write --out {out}: {exc.strerror or exc}{where}")


def cmd_list(args) -> int:
    """`list`: the scene catalogue as a table or JSON."""
    from cfcore.catalogue import SceneCatalogue, catalogue_entry_json  # lazy: start-up time

    entries = [catalogue_entry_json(s) for s in SceneCatalogue()]
    if args.json:
        print(dumps(entries))
        return 0
    from reports.tables import text_table  # lazy: start-up time

    rows = [[e["id"], e["chapter"], e["model"], e["dim"], ", ".join(e["references"])]
            for e in entries]
    print(text_table(["id", "ch", "model", "dim", "references"], rows))
    return 0


def cmd_show(args) -> int:
    """`show`: a scene's parameters and notes as TOML."""
    from cfcore.scene_file import scene_to_toml  # lazy: start-up time

    scene = resolve_scene(args.scene)
    print(scene_to_toml(scene))
    return 0


def cmd_stability(args) -> int:
    """`stability`: the GS4 preset table (and the stress battery with --stress)."""
    from verification.diagnostics.stability import stability_table  # lazy: start-up time

    rows = stability_table()
    if args.stress:
        from verification.diagnostics.stress import stress_summary  # lazy: start-up time

        stress = stress_summary()
    else:
        stress = None
    if args.json:
        out = [asdict(r) for r in rows]
        print(dumps(out if stress is None else {"presets": out, "stress": stress}))
        return 0
    from reports.tables import text_table  # lazy: start-up time

    print(text_table(
        ["preset", "order", "rho_inf", "rho_s", "rho(Ω=1e8)", "observed order"],
        [[r.preset, r.system_order, r.rho_inf, r.rho_s, r.spectral_radius_inf,
          r.observed_order] for r in rows],
    ))
    if stress is not None:  # the battery's results were computed and never printed
        from reports.stress_text import stress_text  # lazy: start-up time

        print("\n" + stress_text(stress))
    return 0


def cmd_run(args) -> int:
    """`run`: one scene with one solver, written to --out."""
    from verification.driver.results import write_run  # lazy: start-up time
    from verification.driver.run import run_scene  # lazy: start-up time

    check_out_dir(args.out)
    scene = resolve_scene(args.scene)
    result = run_scene(
        scene, solver=args.solver, resolution=args.resolution, dt=args.dt,
        integrator=args.integrator, formulation=args.formulation, element=args.element,
        progress=sys.stderr.isatty(), variant=args.variant, rtol=args.rtol, atol=args.atol,
    )
    out = args.out or Path("build") / "runs" / f"{scene.id}-{args.solver}"
    try:
        summary = write_run(result, out)
    except OSError as exc:
        raise _cannot_write(out, exc) from None
    print(summary)
    return 0


def cmd_all(args) -> int:
    """`all`: the study matrix and its report, with the output folder locked."""
    check_out_dir(args.out)
    if args.executor == "dask" and args.scheduler is None and args.jobs < 1:
        raise UserError("--jobs must be >= 1")
    try:
        with folder_lock(args.out):  # a second `all` on this folder stops here, at once
            _check_selection(args.studies, args.quick)
            from verification.studies.runner import run_all  # lazy: after the lock (start-up)

            report = run_all(out=args.out, quick=args.quick, jobs=args.jobs,
                             executor=args.executor, scheduler=args.scheduler, progress=True,
                             select=args.studies)
    except OSError as exc:
        raise _cannot_write(args.out, exc) from None
    print(f"report written: {report}")
    return 0


def _check_selection(studies: str | None, quick: bool) -> None:
    """`--studies` must name at least one study of the matrix."""
    if studies:
        from verification.studies.matrix import study_matrix  # lazy: start-up time

        if not any(studies in st.name for st in study_matrix(quick)):
            raise UserError(f"--studies {studies!r} matches no study name")


def cmd_bench(args) -> int:
    """`bench`: every benchmark (or those of --only), printed as tables or JSON."""
    from verification.bench.registry import check_names, run_bench  # lazy: start-up time

    only = None
    if args.only is not None:
        try:
            only = check_names([n.strip() for n in args.only.split(",") if n.strip()])
        except ValueError as exc:
            raise UserError(f"--only: {exc}") from None
    check_out_dir(args.out)
    try:
        summary = run_bench(quick=args.quick, out=args.out, only=only)
    except OSError as exc:
        raise _cannot_write(args.out, exc) from None
    print(dumps(summary) if args.json else summary["text"])
    return 0


COMMANDS = {"list": cmd_list, "show": cmd_show, "run": cmd_run, "all": cmd_all,
            "stability": cmd_stability, "bench": cmd_bench}


def interrupted(exc: BaseException) -> bool:
    """Whether `exc` was raised because of a Ctrl-C: a KeyboardInterrupt in its cause chain.

    A Ctrl-C that lands inside a C extension's module initialisation (measured: matplotlib's
    ft2font, imported lazily by `all`) surfaces as `ImportError: initialization failed` with the
    KeyboardInterrupt as its __cause__, not as a KeyboardInterrupt."""
    seen: set[int] = set()
    node: BaseException | None = exc
    while node is not None and id(node) not in seen:
        if isinstance(node, KeyboardInterrupt):
            return True
        seen.add(id(node))
        node = node.__cause__ or node.__context__
    return False


def main(argv: list[str] | None = None) -> int:
    """Run one command; exit status 0, 1 for bad input, 130 for Ctrl-C."""
    try:
        args = build_parser().parse_args(argv)
        return COMMANDS[args.command](args)
    except USER_ERRORS as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `show SCENE | head`: the reader left, not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except Exception as exc:  # noqa: BLE001 - re-raised unless a Ctrl-C caused it
        if not interrupted(exc):
            raise
        print("interrupted", file=sys.stderr)
        return 130
