"""The first-run line: said at once when nopath's kernels are not compiled yet."""

from __future__ import annotations

import sys


def announce_first_run(args=None) -> None:
    """One line on stderr at once when nopath's kernels are not compiled yet (a first run);
    nothing under ``--json`` or ``--quiet``. Commands call it once their arguments are
    checked, before the model is built."""
    if args is not None and (getattr(args, "json", False) or getattr(args, "quiet", False)):
        return
    from nopath._compile import cold
    from nopath.cspace._kernels import sdf_kernel
    from nopath.triangulation._kernels import insert_candidates

    if cold([sdf_kernel, insert_candidates]):
        print(
            "nopath: first run: compiling nopath's kernels, about a minute on 2 cores (once: "
            "they are cached, and later runs start in seconds)",
            file=sys.stderr,
            flush=True,
        )
