"""Command-line face of granhydro: ``granhydro <command> ...``.

Each sub-command lives in :mod:`granhydro.commands` as a module that defines
``add_parser(subparsers)`` and ``run(args) -> int``; this module only dispatches, and
imports a command's module only when it is used (so ``granhydro align`` does not pay for
numba compilation of the moment solvers).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from . import __version__
from .errors import GranhydroError

#: sub-command name -> module under granhydro.commands
COMMANDS: dict[str, str] = {
    "shear": "shear",
    "run": "run",
    "inspect": "inspect",
    "align": "align",
    "sweep": "sweep",
}


def _available() -> dict[str, object]:
    return {name: importlib.import_module(f"granhydro.commands.{mod}")
            for name, mod in COMMANDS.items()}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="granhydro",
        description="Nonlinear 14-moment hydrodynamics of sheared dilute gas-solid suspensions.",
    )
    parser.add_argument("--version", action="version", version=f"granhydro {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for mod in _available().values():
        mod.add_parser(sub)
    return parser


def _format_warnings(name: str) -> None:
    """Warnings on the command line as ``granhydro run: warning (RuntimeWarning): ...``:
    the message is written for the user, the source line it was raised on is not."""
    import warnings

    def fmt(message, category, filename, lineno, line=None):
        return f"{name}: warning ({category.__name__}): {message}\n"

    warnings.formatwarning = fmt


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``granhydro`` console script."""
    from .results import RunInterrupted

    parser = build_parser()
    args = parser.parse_args(argv)
    name = f"granhydro {args.command}"
    _format_warnings(name)
    try:
        return int(args.func(args) or 0)
    except RunInterrupted as exc:  # a clean stop on SIGINT/SIGTERM: 128 + signal number
        print(f"{name}: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print(f"{name}: interrupted", file=sys.stderr)
        return 130
    except GranhydroError as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 2
    except (FileNotFoundError, IsADirectoryError, NotADirectoryError) as exc:
        print(f"{name}: error: {exc}", file=sys.stderr)
        return 2
    except PermissionError as exc:
        print(f"{name}: error: {exc.filename or ''}: permission denied", file=sys.stderr)
        return 2
    except MemoryError:
        print(f"{name}: error: out of memory; use a smaller problem (fewer cells or "
              "particles)", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
