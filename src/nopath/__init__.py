"""nopath: certify that a robot arm cannot reach a goal, and name the obstacles that cause it.

The method traces the configuration-space obstacle boundary (zero set of a signed distance
function) with a Coxeter triangulation, decides separation by crossing parity and attributes
the separating boundary to named obstacles. See ``docs/`` and the README.
"""

from nopath.errors import InputError

__version__ = "0.1.0"

__all__ = ["InputError", "__version__"]
