"""`python -m verification` and the `cf-heat` console script: the command-line entry point.

`python -m` puts the working directory first on sys.path before this module runs. A folder
there named like one of the project's packages (say ./mps, holding a run's outputs) then
wins over the installed package: with setuptools' editable finder a plain folder is taken as
a namespace package, and a module such as ./mps.py wins with any install. So before anything
else is imported, `run` takes the working directory off sys.path (unless it is the tree this
package lives in, as in a development checkout) and forgets any stand-in already imported,
which `python -m` does for ./verification itself.

Not fixable from here: a ./verification.py in the working directory is what `python -m
verification` runs (our code never starts); `cf-heat` is not affected by it.
"""

import os
import sys

PACKAGES = ("cfcore", "mps", "fem_reference", "reports", "verification")
HOME = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))  # the tree holding us


def _ours(module) -> bool:
    origin = getattr(module, "__file__", None)
    return origin is not None and os.path.realpath(origin).startswith(HOME + os.sep)


def isolate() -> None:
    """Import the project's packages from HOME only, whatever the working directory holds."""
    try:
        cwd = os.path.realpath(os.getcwd())
    except OSError:  # the working directory was removed: nothing can be found there
        cwd = None
    if cwd is not None and cwd != HOME:
        sys.path[:] = [p for p in sys.path if os.path.realpath(p or os.curdir) != cwd]
    for name, module in list(sys.modules.items()):
        if name.partition(".")[0] in PACKAGES and module is not None and not _ours(module):
            del sys.modules[name]


def run() -> int:
    """The console script `cf-heat` and `python -m verification`."""
    try:
        isolate()
        from verification.driver.cli import main  # lazy: Ctrl-C during start-up is caught
    except KeyboardInterrupt:  # Ctrl-C while starting up
        print("interrupted", file=sys.stderr)
        return 130
    return main()


if __name__ == "__main__":
    sys.exit(run())
