"""``python -m robopath`` and the ``robopath`` command.

Ctrl-C while the command is still starting (importing NumPy, Pinocchio...; about half a second)
exits 130 with robopath's one line, as it does later, instead of Python's traceback; SIGTERM
exits 143 once robopath's handler is installed (before it, the signal's default action ends the
process). A reader that closes the pipe early (``robopath info ... --json | head``) ends the
command quietly with exit 141 (128 + SIGPIPE), as a shell tool does.
"""

import os
import sys

#: The exit code when stdout's reader has gone (128 + SIGPIPE).
EXIT_BROKEN_PIPE = 141


def entry() -> None:
    """The command line's entry point (``[project.scripts]``)."""
    try:
        from .cli import main

        code = main()
        sys.stdout.flush()   # here, not in the interpreter's exit: a reader gone is caught
        from . import executor

        if executor.STOPPED_LOCAL_CLUSTER:   # an interrupted run on robopath's own Dask cluster:
            sys.stderr.flush()               # its workers and fork server are stopped, every
            os._exit(code)                   # file written; distributed's exit hooks would
                                             # spin for as long again (0.2-2 s of CPU, measured)
    except KeyboardInterrupt as err:
        from .interrupt import exit_code, stop_line

        sys.stderr.write(stop_line(err) + "\n")
        code = exit_code(err)
    except BrokenPipeError:
        code = _broken_pipe()
    sys.exit(code)


def _broken_pipe() -> int:
    """stdout's reader is gone: point stdout at /dev/null (the interpreter's final flush would
    fail again and print a warning) and return 141."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    finally:
        os.close(devnull)
    return EXIT_BROKEN_PIPE


if __name__ == "__main__":
    entry()
