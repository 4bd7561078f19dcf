"""The registry of primitive kinds: one :class:`~nopath.model.kinds.spec.KindSpec` per kind.

Every plain-Python use of a kind looks it up here: scene files (:mod:`nopath.model.scene`:
fields, parsing, ``to_dict``, thickness), URDF shapes (:mod:`nopath.model.urdf`), robot solids
(:class:`nopath.model.Primitive`), enclosing boxes (:mod:`nopath.cspace.signed_distance`),
lever-arm points (:mod:`nopath.proof.bounds`) and pictures (:mod:`nopath.viz`). The compiled
distance dispatch on the kind codes is in :mod:`nopath.geometry` (see ``docs/architecture.md``,
"Adding a primitive kind"); the independent verifier keeps its own tables on purpose.
"""

from __future__ import annotations

from nopath.model.kinds import box, capsule, convex, cylinder, halfspace, sphere
from nopath.model.kinds.spec import KindSpec

#: Every kind, in the order scene files list their types (codes are ``KIND_NAMES`` order).
SPECS: tuple[KindSpec, ...] = (
    box.SPEC,
    sphere.SPEC,
    cylinder.SPEC,
    capsule.SPEC,
    halfspace.SPEC,
    convex.SPEC,
)

#: Spec by kind code.
BY_CODE: dict[int, KindSpec] = {s.code: s for s in SPECS}

#: Obstacle kinds (those with a scene entry) by scene ``type``, in :data:`SPECS` order.
SCENE_TYPES: dict[str, KindSpec] = {s.name: s for s in SPECS if s.read_scene is not None}

#: Kinds a robot link may carry, by code.
ROBOT_KINDS: dict[int, KindSpec] = {s.code: s for s in SPECS if s.on_robot}

#: URDF shapes by tag (``<mesh>`` is read by :mod:`nopath.model.meshes` into a hull).
URDF_TAGS: dict[str, KindSpec] = {s.name: s for s in SPECS if s.read_urdf is not None}


def spec(code: int) -> KindSpec:
    """The spec of kind ``code`` (KeyError for an unknown code)."""
    return BY_CODE[int(code)]


__all__ = ["BY_CODE", "ROBOT_KINDS", "SCENE_TYPES", "SPECS", "URDF_TAGS", "KindSpec", "spec"]
