"""The ``powderbreak`` command line: ``run``, ``rerun``, ``plan``, ``check``, ``scenes``,
``mesh``, ``convergence``, ``sweep``, ``compression`` and ``fit``.

``main(argv=None) -> int`` never raises on bad input: it prints a one-paragraph message to
stderr and returns a non-zero exit code (2 for bad input, 1 for a failed run).
"""

from __future__ import annotations

import time

#: when the command line was loaded: the time a command reports includes its imports
STARTED = time.perf_counter()

import argparse  # noqa: E402  (after the clock, so that the imports count)
import contextlib
import sys

from ..errors import PowderbreakError
from . import check, compression, convergence, fit, mesh, plan, rerun, run, scenes, sweep

COMMANDS = {"run": run, "rerun": rerun, "plan": plan, "check": check, "scenes": scenes, "mesh": mesh,
            "convergence": convergence, "sweep": sweep, "compression": compression, "fit": fit}


class UsageError(PowderbreakError):
    """A command line argparse refuses; ``prog`` names the (sub)command it belongs to."""

    def __init__(self, message, prog):
        super().__init__(message)
        self.prog = prog


class _Parser(argparse.ArgumentParser):
    def error(self, message):     # argparse's own errors become PowderbreakError
        raise UsageError(f"{message} (see '{self.prog} --help')", self.prog)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="powderbreak", description="Breakage of spray-dried powder in "
                     "pneumatic conveying: run a scene and write its report.",
                     epilog="examples: powderbreak run (the default scene); powderbreak scenes; "
                     "powderbreak run plant_air_speed; powderbreak COMMAND -h",
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    from .._version import __version__
    parser.add_argument("--version", action="version", version=f"powderbreak {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="show the Python traceback of an error (for bug reports)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name, module in COMMANDS.items():
        module.add_parser(sub)
    helps = {a.dest: a.help for a in sub._choices_actions}
    for name, p in sub.choices.items():     # a description and examples in every -h
        p.description = p.description or helps[name][0].upper() + helps[name][1:] + "."
        p.epilog = "examples:\n" + COMMANDS[name].EXAMPLES
        p.formatter_class = argparse.RawDescriptionHelpFormatter
    parser.commands = sub.choices           # the subcommands' parsers, for their own errors
    for p in sub.choices.values():          # options every subcommand takes
        if not any(a.dest == "quiet" for a in p._actions):
            p.add_argument("--quiet", action="store_true", help="no progress bars")
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show the Python traceback of an error")
    return parser


@contextlib.contextmanager
def _watch_interrupts():
    """Within the block, record SIGINT (and raise KeyboardInterrupt as Python does); yields
    a function that says whether one arrived. Only where Python's own handler is in place
    (the main thread); the previous handler is restored after."""
    import signal
    import threading
    seen = []
    if threading.current_thread() is not threading.main_thread() or \
            signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
        yield lambda: False
        return

    def handler(signum, frame):
        seen.append(signum)
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, handler)
    try:
        yield lambda: bool(seen)
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)


def main(argv=None) -> int:
    """Entry point of the console script; returns the exit code: 0 done, 1 a failed run,
    2 bad input, 130 interrupted. Every error is one or two lines; ``--debug`` shows the
    traceback."""
    argv = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in argv
    from .._memory import small_pages
    from .._files import recording_writes
    with _watch_interrupts() as interrupted, small_pages(), recording_writes() as written:
        return _main(argv, debug, interrupted, written)


def _interrupted(written, exc=None) -> int:
    """The interrupt's message: whether a report of this command (``written``: the folders
    it put in place) was already in place."""
    from ..errors import InterruptedAfterWriting
    written = written[-1] if written else None
    if isinstance(exc, InterruptedAfterWriting):
        written = exc.target
    if written is not None:
        print(f"powderbreak: interrupted after the report was written; {written} holds the "
              "new report, complete", file=sys.stderr)
    else:
        print("powderbreak: interrupted; the previous report is left as it was",
              file=sys.stderr)
    return 130


def _main(argv, debug, interrupted, written) -> int:
    try:
        parser = build_parser()
        args, extra = parser.parse_known_args(argv)
        if extra:       # named by the subcommand whose options they are not
            (parser.commands.get(args.command) or parser).error(
                f"unrecognized arguments: {' '.join(extra)}")
        if args.command is None:
            parser.print_help()
            return 0
        args.started = STARTED        # the time a command reports includes its imports
        return COMMANDS[args.command].execute(args)
    except PowderbreakError as exc:
        if debug:
            raise
        print(f"{getattr(exc, 'prog', None) or 'powderbreak'}: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except BrokenPipeError:
        # the reader went away (``| head``): what it wanted it has; say nothing more, and
        # keep Python's flush at exit from failing on the closed pipe
        import os
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except SystemExit as exc:        # --help and --version
        return int(exc.code or 0)
    except KeyboardInterrupt as exc:
        return _interrupted(written, exc)
    except Exception as exc:         # a failed computation: one line, the traceback on --debug
        if interrupted():
            # Ctrl-C inside a C extension's import or a callback surfaces as another error
            # (ImportError "initialization failed"): it is still the interrupt
            return _interrupted(written)
        if debug:
            raise
        first = str(exc).splitlines()[0] if str(exc) else ""
        print(f"powderbreak: failed: {type(exc).__name__}: {first} (run again with --debug "
              "for the traceback)", file=sys.stderr)
        return 1
