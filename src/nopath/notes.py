"""Structured remarks attached to answers: a stable code for tools and tests, a message for people.

Codes are part of the public API (tests and tools check codes, never the English). The report
renders :attr:`Note.message`. :data:`CODES` lists every code with what it means.
"""

from __future__ import annotations

from dataclasses import dataclass

#: Every note code, with its meaning.
CODES: dict[str, str] = {
    "resolution_above_lambda_max": "the resolution exceeds the heuristic lambda_max",
    "witness_before_trace": "the witness planner found a path before tracing",
    "no_segment_crossing": "the sampled start-goal segment never enters C_obs",
    "trace_incomplete": "the trace was cut short, but a verified path decides (feasible)",
    "separated_but_path_exists": "a separation at this resolution, but a verified path exists",
    "endpoint_near_obstacle": "start or goal within one lattice cell of C_obs",
    "endpoint_anchor": "parity taken at a free lattice vertex joined to the endpoint",
    "anchor_sampled_only": "the free anchor segment was sampled, not verified",
    "parity_settled": "tracing stopped once parity could no longer change",
    "separation_settled": "tracing stopped once a whole component separated start from goal",
    "unattributed_crossings": "segment crossings in simplices without traced crossing edges",
    "sampled_parity_unconfirmed": "the paper's sampled parity disagrees with the PL parity",
    "continuous_joint_wrap": "a separating component reaches a cut face or winds round",
    "continuous_joint_loops": "loops around continuous joints were counted",
    "inert_joint_limits": "a separating surface meets the limits of a joint nothing depends on",
    "continuous_joint_bounded": "a continuous joint is bounded by the scenario's joint_limits",
    "attached_solid": "the scenario attached a solid (a held object) to a robot link",
    "scene_replaced": "the scenario's obstacles were replaced by a scene file (--scene)",
    "moveit_scene": "the obstacles came from a MoveIt planning scene (what was ignored)",
    "planning_group": "an SRDF planning group picks the coordinates; other joints are locked",
    "self_collision_off": "self-collision was not checked",
    "witness_unavailable": "no witness search could run",
    "dimension_cost": "tracing in this many dimensions is expensive",
    "nothing_to_remove": "the certificate is not infeasible: no removal set is searched",
    "self_collision_culprit": "a self-collision culprit cannot be removed",
    "removal_budget": "the removal-set search ran out of time",
    "proven": "infeasible for the collision model itself, at every resolution (a proof)",
    "not_proven": "the resolution-free proof search did not close",
    "refined": "the resolution was refined (--resolution auto)",
}


@dataclass(frozen=True)
class Note:
    """One remark on an answer."""

    code: str
    """Stable identifier (a key of :data:`CODES`)."""
    message: str
    """Human-readable text."""

    def __post_init__(self) -> None:
        if self.code not in CODES:
            raise ValueError(f"unknown note code {self.code!r}")

    def to_dict(self) -> dict:
        return {"code": self.code, "message": self.message}

    def __str__(self) -> str:
        return self.message


def codes(notes) -> list[str]:
    """The codes of a list of notes, in order."""
    return [n.code for n in notes]
