"""The ``railride`` command line: parses options, calls the API, formats the answer.

Every command prints a table, or with ``--json`` one JSON object on stdout. Bad input gets
one message naming the option or field and the value, exit status 1 (2 for click's own
usage errors), no traceback, and no file written.

The commands are registered when :data:`main` is first asked for (``from railride.cli
import main``, the ``railride`` script), so that importing one module of this package,
such as :mod:`railride.cli.options` for the page of ``railride app``, does not load them.
"""

from __future__ import annotations

from typing import Any

__all__ = ["main"]


#: OpenBLAS's idle threads spin for ``2**THREAD_TIMEOUT`` processor cycles before they
#: sleep, after they start and after every call (``THREAD_TIMEOUT`` 28 by default,
#: about a tenth of a second; OpenBLAS, ``driver/others/blas_server.c``, and its
#: ``OPENBLAS_THREAD_TIMEOUT`` environment variable, read when the library loads).
#: NumPy and SciPy each load an OpenBLAS, whose spinning threads cost every command
#: 0.2-0.25 s of processor time at start-up on two cores, and take the processors from
#: the drawing processes of ``railride paper`` and from the other work of a busy
#: machine. The commands set it to 4 (2**4 cycles, OpenBLAS's least) unless it is set:
#: their matrices are small, and where a product is large enough for threads to pay
#: (a sweep's blocks), waking them costs microseconds against milliseconds.
BLAS_THREAD_TIMEOUT = "4"


def _main() -> Any:
    import os
    import sys

    # before a command loads NumPy (nothing above imports it); where NumPy is loaded
    # already (the command line called from a program), the program's environment, and
    # that of its children, are left as they are
    if "numpy" not in sys.modules:
        os.environ.setdefault("OPENBLAS_THREAD_TIMEOUT", BLAS_THREAD_TIMEOUT)
    from . import app as _app  # noqa: F401  (each module registers its commands)
    from . import comfort as _comfort  # noqa: F401
    from . import control as _control  # noqa: F401
    from . import core as _core  # noqa: F401
    from . import design as _design  # noqa: F401
    from . import fit as _fit  # noqa: F401
    from . import measure as _measure  # noqa: F401
    from . import plot as _plot  # noqa: F401
    from . import schema as _schema  # noqa: F401
    from . import simulate as _simulate  # noqa: F401
    from . import studies as _studies  # noqa: F401
    from . import sweep as _sweep  # noqa: F401
    from . import track as _track_cli  # noqa: F401
    from ._common import main

    return main


def __getattr__(name: str) -> Any:
    if name == "main":
        main = _main()
        globals()["main"] = main
        return main
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
