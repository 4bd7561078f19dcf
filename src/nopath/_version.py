"""Version of the nopath package (one place: read by hatch and by the package)."""

__version__ = "0.1.0"
