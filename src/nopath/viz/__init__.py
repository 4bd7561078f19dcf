"""Pictures and views, at the edge of nopath.

* 2-D pictures (matplotlib, the ``plot`` extra, imported when drawing): the workspace with the
  culprits in red, and the C-space with the traced boundary (:mod:`nopath.viz.plots`).
* 3-D views of one answer (:mod:`nopath.viz.scene3d` builds what they draw): a self-contained
  HTML report (:func:`write_report`, no extra) and a live view in the browser
  (:class:`LiveView`, the ``view`` extra: viser).
"""

from nopath.viz.live import LiveView
from nopath.viz.plots import (
    plot_cspace_2d,
    plot_cspace_projection,
    plot_cspace_slice,
    plot_workspace,
    require_matplotlib,
)
from nopath.viz.report_html import report_html, write_report
from nopath.viz.scene3d import ViewData, build_view

__all__ = [
    "LiveView",
    "ViewData",
    "build_view",
    "plot_cspace_2d",
    "plot_cspace_projection",
    "plot_cspace_slice",
    "plot_workspace",
    "report_html",
    "require_matplotlib",
    "write_report",
]
