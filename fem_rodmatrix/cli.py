"""Console entry point ``fem-rodmatrix``: one subcommand per module in ``fem_rodmatrix.commands``.

Each command module defines ``register(subparsers)``, which adds its parser and sets ``func``. Command
modules import dolfinx/gmsh/PETSc only inside their ``run`` so ``--help`` stays fast.
Invalid input (``ParameterError``) prints one line and exits with status 2, without a traceback; an
output that cannot be written (a full disk, stdout on ``/dev/full``) one line and status 1.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import sys
import textwrap

from . import __version__, console, lifecycle
from .atomic import OutputError
from .errors import ParameterError

PROG = "fem-rodmatrix"
DESCRIPTION = (
    "Linear buckling of a slender rod embedded on the axis of a soft elastic cylinder (matrix): "
    "critical forces, mode shapes and the separation Delta f/f_cr of the two lowest critical forces "
    "over the dimensionless matrix stiffness eta = E_m L^4 / (E_r I_r), for pinned and clamped rod "
    "ends, by Winkler theory, an exact semi-analytic reference and finite elements (harmonic "
    "meridian model or full 3D; gmsh + dolfinx + SLEPc).\n\n"
    "Forces f are in units of pi^2 E_r I_r / L^2 (the Euler load of the pinned bare rod); lengths "
    "in metres, moduli in pascals. Run 'fem-rodmatrix COMMAND --help' for a command's options."
)
EPILOG = ("Under mpirun the FE commands run in parallel (only rank 0 prints). Invalid input: exit 2; an "
          "output that cannot be written: exit 1.")
COMMAND_MODULES = ("winkler", "winkler_plot", "mesh", "buckle", "postbuckle", "sweep", "report")


class HelpFormatter(argparse.HelpFormatter):
    """Appends ``(default: X)`` to option help (not for unset, empty or flag defaults) and keeps
    paragraph breaks and indented lines of descriptions and epilogs."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if ("%(default)" in text or not action.option_strings or default is argparse.SUPPRESS
                or default is None or default is False or default == [] or action.nargs == 0):
            return text
        return text + (" (default: %(default)g)" if isinstance(default, float) else " (default: %(default)s)")

    def _fill_text(self, text, width, indent):
        blocks = []
        for block in text.split("\n\n"):
            if any(line.startswith(" ") for line in block.splitlines()):  # a list: wrap each item
                blocks.append("\n".join(textwrap.fill(line, width, initial_indent=indent,
                                                       subsequent_indent=indent + " " * 6)
                                         for line in block.splitlines()))
            else:
                blocks.append(super()._fill_text(block, width, indent))
        return "\n\n".join(blocks)


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)  # --et is not --eta
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message):  # argparse's own errors: one line, status 2, no traceback
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _add_verbosity(parser, top: bool) -> None:
    """``-q``/``-v`` on the top parser and (without defaults, so the top one's value survives) on
    every command."""
    group = parser.add_mutually_exclusive_group()
    quiet_default, verbose_default = (False, 0) if top else (argparse.SUPPRESS, argparse.SUPPRESS)
    group.add_argument("-q", "--quiet", action="store_true", default=quiet_default,
                       help="show warnings and errors only (no progress or stage times on stderr)")
    group.add_argument("-v", "--verbose", action="count", default=verbose_default,
                       help="also show details on stderr")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, description=DESCRIPTION, epilog=EPILOG)
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    _add_verbosity(parser, top=True)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"fem_rodmatrix.commands.{name}").register(sub)
    for command in sub.choices.values():
        _add_verbosity(command, top=False)
    if "sweep" in sub.choices:
        from .commands.common import study_keys_help

        sub.choices["sweep"].epilog = study_keys_help()
    return parser


def _verbosity(args) -> int:
    if args.quiet and args.verbose:
        raise ParameterError("quiet", True, "either -q/--quiet or -v/--verbose, not both")
    if lifecycle.launched_rank() != 0:
        return -1  # under mpirun only rank 0 talks (errors excepted)
    return 0 if args.quiet else (2 if args.verbose else 1)


def _configure_linear_solver(args) -> None:
    """--linear-solver / --threads of the commands that factorise (commands.common.add_linear_solver_options)."""
    options = vars(args)
    if options.get("linear_solver") is not None or options.get("threads") is not None:
        from .solve.factorize import configure

        configure(options.get("linear_solver"), options.get("threads"))


def main(argv=None) -> int:
    program = PROG
    try:
        args = build_parser().parse_args(argv)  # --help and --version print (and exit) here
        program = f"{PROG} {args.command}"
        console.set_program(program)
        console.reset_warnings()
        console.set_verbosity(_verbosity(args))
        _configure_linear_solver(args)
        status = int(args.func(args) or 0)
        sys.stdout.flush()  # a full stdout fails here, inside the handlers below, not at exit
        return status
    except ParameterError as exc:
        if lifecycle.launched_rank() == 0:
            _error(program, str(exc))
        return 2
    except OutputError as exc:  # the input was fine, an output could not be written (names the file)
        if lifecycle.launched_rank() == 0:
            _error(program, str(exc))
        return 1
    except BrokenPipeError:  # output piped into e.g. `head`, which closed early: not an error of ours
        _silence_stdout()
        return 0
    except OSError as exc:  # a full disk, an unwritable file or stdout
        _error(program, _describe_os_error(exc))
        if exc.filename is None:
            _silence_stdout()
        return 1
    except SystemExit:  # argparse: --help, --version, a malformed option (its message is out already)
        raise
    except BaseException:
        lifecycle.abort_other_ranks()  # under mpirun the other ranks would wait for ever
        raise
    finally:
        lifecycle.finish()


_WRITE_ERRNOS = {getattr(errno, name) for name in ("ENOSPC", "EDQUOT", "EFBIG", "EROFS", "EIO", "EACCES", "EPERM")
                 if hasattr(errno, name)}


def _describe_os_error(exc: OSError) -> str:
    import traceback

    console.debug("".join(traceback.format_exception(exc)).rstrip())
    reason = exc.strerror or str(exc)
    if exc.filename is None:
        return f"cannot write the output (stdout): {reason}"
    verb = "cannot write" if exc.errno in _WRITE_ERRNOS else "cannot access"
    return f"{verb} {exc.filename}: {reason}"


def _error(program: str, message: str) -> None:
    try:
        print(f"{program}: error: {message}", file=sys.stderr, flush=True)
    except (OSError, ValueError):
        pass


def _silence_stdout() -> None:
    """Point stdout at /dev/null so the interpreter's final flush of what is left cannot fail again."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):
        pass


if __name__ == "__main__":
    sys.exit(main())
