"""Console entry point ``fem-rodmatrix``: one subcommand per module in ``fem_rodmatrix.commands``.

Each command module defines ``register(subparsers)``, which adds its parser and sets ``func``. Command
modules import dolfinx/gmsh/PETSc only inside their ``run`` so ``--help`` stays fast.
Invalid input (``ParameterError``) prints one line and exits with status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from .errors import ParameterError

COMMAND_MODULES = ("winkler", "winkler_plot", "mesh", "buckle", "sweep", "report")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: one line, status 2, no traceback
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="fem-rodmatrix", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for name in COMMAND_MODULES:
        importlib.import_module(f"fem_rodmatrix.commands.{name}").register(sub)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ParameterError as exc:
        print(f"fem-rodmatrix {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into e.g. `head`, which closed early: not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        return 0


if __name__ == "__main__":
    sys.exit(main())
