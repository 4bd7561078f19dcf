"""Robot scenarios: files, built-ins, and the :class:`~nopath.cspace.Problem` they describe."""

from __future__ import annotations

from pathlib import Path

from nopath.cspace.problem import Problem
from nopath.scenarios.files import (
    SCENARIO_DIR,
    builtin_names,
    load_scenario,
    read_configuration,
    read_scene_file,
    scenario_from_file,
    wrap_angles,
)
from nopath.scenarios.scenario import Scenario

__all__ = [
    "SCENARIO_DIR",
    "Scenario",
    "as_problem",
    "builtin_names",
    "load_scenario",
    "read_configuration",
    "read_scene_file",
    "scenario_from_file",
    "wrap_angles",
]


def as_problem(x: Problem | Scenario | str | Path) -> Problem:
    """A :class:`Problem` from a problem, a scenario, a built-in name or a scenario file path."""
    if isinstance(x, Problem):
        return x
    return load_scenario(x).problem()
