"""Command line: ``lbcl-mj run | reproduce | compare | sweep | regress | check-truth``.

``args.py`` parses and validates the arguments, ``commands.py`` runs them; :func:`main` maps
every error a user can cause to one line and exit status 2 (README, "Exit status and errors").
"""

from __future__ import annotations

import atexit
import contextlib
import os
import signal
import sys
import traceback

from lbcl_mj.cli.args import parser
from lbcl_mj.cli.commands import command_of
from lbcl_mj.errors import LbclError
from lbcl_mj.studies.pool import JobError

INTERNAL = 1  # a bug, or a worker process that died: not something the input caused


STOPPED = {"signal": None}  # the signal that stopped the command, if one did
EXIT_FOR = {signal.SIGTERM: 143, signal.SIGHUP: 129}  # 128 + the signal's number


def _stop(signum, frame) -> None:
    """SIGTERM and SIGHUP stop the command as Ctrl-C does (every finished result kept, the
    workers stopped); the exit status then says which signal it was."""
    STOPPED["signal"] = signum
    raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    try:
        handlers = {s: signal.signal(s, _stop) for s in EXIT_FOR}
    except ValueError:  # not the main thread (an embedding program): its own handlers stay
        handlers = {}
    try:
        code = _main(argv)
    finally:
        for s, h in handlers.items():
            signal.signal(s, h)
    stopped, STOPPED["signal"] = STOPPED["signal"], None
    return EXIT_FOR[stopped] if stopped is not None and code == 130 else code


def command() -> None:
    """The ``lbcl-mj`` executable (and ``python -m lbcl_mj``): :func:`main`, then the process
    ends at once — the atexit handlers run and the streams flushed, Python's own teardown of
    the native modules skipped (numba's LLVM, MuJoCo, Pinocchio, Rerun: most of a second), since
    every file is already written, atomically, and closed. Callers in Python use :func:`main`."""
    code = main()
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(BrokenPipeError, ValueError):  # a reader left; stream closed
            stream.flush()
    os._exit(code)


def _main(argv: list[str] | None = None) -> int:
    try:
        args = parser().parse_args(argv)
    except SystemExit as exc:  # a bad argument (one line, status 2) or --help (0)
        return int(exc.code or 0)
    try:
        return command_of(args.command)(args)
    except JobError as exc:
        if exc.cause is None or not isinstance(exc.cause, LbclError):
            if exc.cause is not None:
                traceback.print_exception(exc.cause)
            print(f"lbcl-mj: internal error: {exc}", file=sys.stderr)
            return INTERNAL
        print(f"lbcl-mj: error: {exc}", file=sys.stderr)
        return 2
    except LbclError as exc:
        print(f"lbcl-mj: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        how = "interrupted" if STOPPED["signal"] is None else "stopped by a signal"
        print(f"lbcl-mj: {how}; files written so far are complete", file=sys.stderr)
        store = getattr(args, "store", None)
        kept = len(list(store.glob("*.pkl"))) if store is not None and store.is_dir() else 0
        if kept:
            print(
                f"lbcl-mj: {kept} finished runs are kept in {store}: rerun the same command "
                "to resume",
                file=sys.stderr,
            )
        return 130
    except BrokenPipeError:  # stdout closed by its reader (`| head`): the files are complete
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":
    command()
