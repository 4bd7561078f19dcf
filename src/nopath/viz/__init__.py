"""Pictures (matplotlib, the ``plot`` extra, imported when drawing): the workspace with the
culprits in red, and the C-space with the traced boundary."""

from nopath.viz.plots import (
    plot_cspace_2d,
    plot_cspace_projection,
    plot_workspace,
    require_matplotlib,
)

__all__ = ["plot_cspace_2d", "plot_cspace_projection", "plot_workspace", "require_matplotlib"]
