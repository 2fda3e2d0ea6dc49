"""``python -m robopath`` and the ``robopath`` command.

Ctrl-C while the command is still starting (importing NumPy, Pinocchio...; about half a second)
exits 130 with robopath's one line, as it does later, instead of Python's traceback.
"""

import sys


def entry() -> None:
    """The command line's entry point (``[project.scripts]``)."""
    try:
        from .cli import main

        code = main()
    except KeyboardInterrupt:
        sys.stderr.write("robopath: interrupted\n")
        code = 130
    sys.exit(code)


if __name__ == "__main__":
    entry()
