"""How much to change: the smallest move of an obstacle, or widening of a joint limit, that
opens a path, as a bracket with evidence on both sides (:func:`adjust`).

For an obstacle of a scenario, each direction of a set (away from its removal's path, and its
own axes both ways) is searched: the obstacle is moved by ``s`` along it and the scenario
certified again (witness planner included). Steps double from ``AdjustConfig.first_step``
tolerances until a verified path appears (``b``), then steps go down from ``b`` by 1, 2, 4, ...
tolerances until one finds no path, and the interval is halved until it is narrower than the
tolerance; ``a`` is the largest move still certified ``infeasible``. For a
joint-limit face (``limit:<joint>:lower|upper``) the limit is widened by ``s`` the same way.
Each answer:

* ``bracket`` — ``[a, b]`` with ``b - a <=`` the tolerance: at ``a`` a certificate says
  infeasible (resolution-dependent, its culprits kept), at ``b`` a path was verified (a proof);
* ``undecided`` — an answer in between was neither (``not_separated`` without a path, or a
  budget): ``[a, b]`` is the best bracket found, wider than the tolerance;
* ``none`` — no path up to the cap (``AdjustConfig.max_move`` / ``max_widening``; for a
  move, also the best move another direction found: the directions double together first,
  and one that cannot beat the best is not searched further; only the best is halved to the
  tolerance, and the others while they could still beat it).

Paths are reused where they hold: each step first re-checks the verified paths found so far
(the removal's path first) in the changed scenario, and after a path the same path is re-checked
at smaller changes to lower ``b`` (a re-check takes milliseconds, a certification a second).
When a step's trace separates nothing, its guided path search samples along the known paths
too (``CertifyConfig.witness_hints``): a path of a larger change passes next to where the
narrower passage opens. The steps trace with a short path search before the trace only; the
lower end ``a`` that is reported gets the full search after its certificate, as
``nopath.certify`` runs it (a path found there wins, and the search goes on below). A uniform
shrink and a widening are monotone (a path at ``s`` holds at every larger change), so their cap
is certified first: infeasible there, no smaller change opens a path.

The true smallest change lies in ``[a, b]`` as far as the evidence goes: below ``b`` no path was
found, and ``a`` is infeasible at the certificate's resolution (a passage narrower than the
lattice could open a little before ``a``).
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from nopath.certificate import CertifyConfig, certify
from nopath.cspace.limits import parse_limit
from nopath.errors import InputError
from nopath.evidence.paths import check_path, resample_path
from nopath.model.scene import Obstacle, Scene
from nopath.scenarios import Scenario, load_scenario


@dataclass(frozen=True)
class AdjustConfig:
    """Budgets and tolerances of :func:`adjust`."""

    tolerance_m: float = 0.01
    """Bracket width for moves (m)."""
    tolerance_rad: float = 0.02
    """Bracket width for widenings of revolute limits (rad; prismatic limits use tolerance_m)."""
    tolerance_shrink: float = 0.02
    """Bracket width for a uniform shrink (a fraction of the obstacle's size)."""
    max_shrink: float = 0.95
    """Largest shrink tried (a fraction: 0.95 leaves 5 % of each dimension)."""
    max_move: float = 2.0
    """Largest move tried (m)."""
    max_widening: float = math.pi
    """Largest widening tried (rad or m)."""
    witness_time: float = 0.25
    """Path-search seconds at the lower end ``a`` of each direction's answer, after its
    certificate: ``a`` is then checked as ``nopath.certify`` checks an ``infeasible`` answer
    (a path found there wins, and the search goes on below it). The steps in between trace with
    only the short search before the trace (``witness_first``): their certificates steer the
    search, and only the one that ends as ``a`` is reported. On 4dof-link2 the search after an
    infeasible trace was half of a step's 1.3-1.9 s. (0.5 s before the planner's motion checks
    were compiled, which check about 3x as many configurations a second: 0.25 s searches
    further than 0.5 s did.)"""
    witness_first: float = 0.1
    """Path-search seconds before each step's trace (an opened passage usually gives a path at
    once, and the trace is skipped)."""
    first_step: float = 8.0
    """First doubling step, in tolerances (8: 8 cm for moves, 0.16 rad, 16 % of a size).
    Steps below the answer are infeasible and cost a certification each; a first step too
    large costs only the halving back down."""
    guided_time: float = 15.0
    """Seconds of the certificate-guided witness after a step that separates nothing (near
    the opening the passage is narrow; ``CertifyConfig.witness_unresolved``)."""

    def __post_init__(self) -> None:
        for name in (
            "tolerance_m",
            "tolerance_rad",
            "tolerance_shrink",
            "max_move",
            "max_widening",
        ):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise InputError(f"{name} must be a number > 0, got {v!r}")
        if not 0 < self.max_shrink < 1:
            raise InputError(f"max_shrink must be a fraction in (0, 1), got {self.max_shrink!r}")
        if not (math.isfinite(self.first_step) and self.first_step >= 1):
            raise InputError(f"first_step must be >= 1 (tolerances), got {self.first_step!r}")
        if not (math.isfinite(self.witness_time) and self.witness_time > 0):
            raise InputError(f"witness_time must be > 0, got {self.witness_time!r}")
        if not (math.isfinite(self.witness_first) and self.witness_first >= 0):
            raise InputError(f"witness_first must be >= 0, got {self.witness_first!r}")
        if not (math.isfinite(self.guided_time) and self.guided_time >= 0):
            raise InputError(f"guided_time must be >= 0, got {self.guided_time!r}")


@dataclass(frozen=True)
class Bracket:
    """The search along one direction."""

    member: str
    change: str
    """``"move"``, ``"shrink"`` or ``"widen"``."""
    direction: str
    """``"+x"`` ... ``"-z"`` (the obstacle's own axes), ``"away"`` (from the robot along its
    removal's path: :func:`away_direction`, the vector in ``evidence["direction_vector"]``),
    ``"shrink"`` (about its centre) or ``"lower"`` / ``"upper"``."""
    status: str
    """``"bracket"``, ``"undecided"`` or ``"none"``."""
    a: float
    """Largest change certified still infeasible (0: the original problem)."""
    b: float | None
    """Smallest change with a verified path, or None."""
    unit: str
    """``"m"``, ``"rad"`` or ``"fraction"`` (of the obstacle's size, for a shrink)."""
    evidence: dict = field(default_factory=dict)
    """``culprits_at_a``, ``clearance_at_b``, ``certifications``, ``reason``."""
    path: np.ndarray | None = field(default=None, repr=False, compare=False)
    """(K, d) the verified path at ``b`` (None without one)."""

    def to_dict(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "path"}
        d["evidence"] = dict(self.evidence)
        d["path_at_b"] = None if self.path is None else np.asarray(self.path).tolist()
        return d

    @classmethod
    def from_dict(cls, d: dict) -> Bracket:
        """The bracket of :meth:`to_dict` (its ``path_at_b`` as the path)."""
        path = d.get("path_at_b")
        return cls(
            **{k: d[k] for k in ("member", "change", "direction", "status", "a")},
            b=d.get("b"),
            unit=d.get("unit", "m"),
            evidence=dict(d.get("evidence") or {}),
            path=None if path is None else np.asarray(path, dtype=np.float64),
        )

    def changed(self, scenario: Scenario) -> Obstacle | None:
        """The obstacle as it is at ``b`` (moved or shrunk), or None (a limit, or no ``b``)."""
        if self.b is None or self.change == "widen":
            return None
        ob = next(o for o in scenario.scene.obstacles if o.name == self.member)
        if self.change == "shrink":
            return Obstacle(ob.name, ob.kind, ob.params * (1.0 - self.b), ob.R, ob.t)
        if "direction_vector" in self.evidence:
            u = np.asarray(self.evidence["direction_vector"], dtype=np.float64)
        else:
            axis = {"x": 0, "y": 1, "z": 2}[self.direction[1]]
            u = (1.0 if self.direction[0] == "+" else -1.0) * ob.R[:, axis]
        return Obstacle(ob.name, ob.kind, ob.params, ob.R, ob.t + self.b * u)

    @property
    def way(self) -> str:
        """Where a move goes, in words: ``along +y``, or ``away from its removal's path``."""
        return (
            "away from its removal's path"
            if self.direction == "away"
            else (f"along {self.direction}")
        )

    def scaled(self) -> tuple[float, float, str]:
        """``(a, b, unit)`` in the unit people read: cm, %, or rad (``b`` nan when None)."""
        scale, u = {"m": (100.0, "cm"), "fraction": (100.0, "%")}.get(self.unit, (1.0, "rad"))
        return self.a * scale, math.nan if self.b is None else self.b * scale, u

    def words(self) -> str:
        """``box_back: move >= 3.2 cm along +y (infeasible at 3.2, path at 3.6)``."""
        scale, u = {"m": (100.0, "cm"), "fraction": (100.0, "%")}.get(self.unit, (1.0, "rad"))
        if self.b is None:
            how = {"move": f"moving it {self.way}", "shrink": "shrinking it"}.get(
                self.change, f"widening the {self.direction} limit"
            )
            return f"{self.member}: no path found by {how} ({self.status})"
        what = self.change
        where = {"move": self.way, "shrink": "about its centre"}.get(
            self.change, f"({self.direction} limit)"
        )
        tail = "" if self.status == "bracket" else ", undecided in between"
        return (
            f"{self.member}: {what} >= {self.a * scale:.3g} {u} {where} (infeasible at "
            f"{self.a * scale:.3g}, path at {self.b * scale:.3g}{tail})"
        )


@dataclass(frozen=True)
class Adjustment:
    """The answer of :func:`adjust` for one member."""

    member: str
    brackets: list[Bracket]
    """One per direction searched, in order."""
    seconds: float

    @property
    def best(self) -> Bracket | None:
        """The move (or widening) with the smallest verified change (ties: the narrowest
        bracket); the shrink when no move opened a path (a fraction is not compared with
        metres)."""
        found = [b for b in self.brackets if b.b is not None and b.change != "shrink"]
        if not found:
            return self.shrink if self.shrink is not None and self.shrink.b is not None else None
        return min(found, key=lambda b: (b.b, b.b - b.a))

    @property
    def shrink(self) -> Bracket | None:
        """The uniform shrink's bracket, when one was searched."""
        return next((b for b in self.brackets if b.change == "shrink"), None)

    def to_dict(self) -> dict:
        best = self.best
        shrink = self.shrink
        return {
            "member": self.member,
            "best": None if best is None else best.to_dict(),
            "shrink": None if shrink is None else shrink.to_dict(),
            "brackets": [b.to_dict() for b in self.brackets],
            "seconds": self.seconds,
        }


def _moved(sc: Scenario, name: str, offset: np.ndarray) -> Scenario:
    obs = [
        Obstacle(o.name, o.kind, o.params, o.R, o.t + offset) if o.name == name else o
        for o in sc.scene.obstacles
    ]
    return sc.with_scene(Scene(tuple(obs), source=sc.scene.source))


#: Kinds whose every parameter is a length (radius, half extents, length): a uniform shrink
#: scales them all. A halfspace has no size, and a hull's parameters index its vertices.
_SHRINKABLE = {"sphere", "capsule", "box", "cylinder"}


def _shrunk(sc: Scenario, name: str, s: float) -> Scenario:
    """The scenario with obstacle ``name`` shrunk by the fraction ``s`` about its centre."""
    obs = [
        Obstacle(o.name, o.kind, o.params * (1.0 - s), o.R, o.t) if o.name == name else o
        for o in sc.scene.obstacles
    ]
    return sc.with_scene(Scene(tuple(obs), source=sc.scene.source))


def _kind_name(ob: Obstacle) -> str:
    from nopath.geometry import KIND_NAMES

    return str(KIND_NAMES[ob.kind])


def _widened(sc: Scenario, joint: str, side: str, w: float) -> Scenario:
    i = list(sc.robot.joint_names).index(joint)
    lo, hi = float(sc.robot.lower[i]), float(sc.robot.upper[i])
    lim = (lo - w, hi) if side == "lower" else (lo, hi + w)
    return dataclasses.replace(sc, robot=sc.robot.with_joint_limits({joint: lim}))


#: Configurations along each known path (the two most recent) that a step's guided search
#: samples around. On 4dof-link3 they cut the searches that open the passage near ``b`` from
#: 50 s to 10 s of a member's 82 s (the traced boundary alone spreads the samples thin).
HINT_FRAMES = 600


def _path_hints(paths: list) -> np.ndarray | None:
    """(K, d) configurations spread along the first two ``paths``, or None."""
    if not paths:
        return None
    return np.concatenate([resample_path(np.asarray(P), HINT_FRAMES) for P in paths[:2]])


def _answer(sc: Scenario, resolution, seed: int, cfg: AdjustConfig, left: float, hints=None):
    """("infeasible", culprits, None) / ("path", clearance, path) / ("undecided", reason,
    None). ``hints``: configurations for the guided search (:func:`_path_hints`)."""
    if left <= 0:
        return "undecided", "budget", None
    try:
        cert = certify(
            sc,
            resolution=resolution,
            seed=seed,
            config=CertifyConfig(
                witness_time=cfg.witness_first,
                witness_first=cfg.witness_first,
                witness_unresolved=cfg.guided_time,
                witness_hints=hints,
                max_seconds=max(left, 1e-3),
            ),
        )
    except InputError as exc:  # moved onto the start or the goal, say
        return "undecided", str(exc).split(": ", 1)[-1], None
    if cert.verdict == "infeasible":
        return "infeasible", list(cert.culprits), None
    if cert.verdict == "feasible":
        return "path", float((cert.witness or {}).get("min_clearance_bound", 0.0)), cert.path
    why = cert.verdict + (f" ({cert.incomplete})" if cert.incomplete else "")
    return "undecided", why, None


def _problem_of(sc: Scenario):
    """``sc``'s Problem, or None when a change moved an obstacle onto the start or the goal."""
    try:
        return sc.problem()
    except InputError:
        return None


def _holds(sc, path) -> float | None:
    """The clearance bound of the path ``path`` (K, d) in ``sc`` (a Scenario, or its Problem
    built once for several paths) when it is a verified path there (its start and goal, inside
    the joint box, and the dense re-check of every segment with the problem's Lipschitz bound,
    as the witness planner's paths are checked), else None. Milliseconds, where a
    certification takes a second."""
    prob = _problem_of(sc) if isinstance(sc, Scenario) else sc
    if prob is None:
        return None
    P = np.asarray(path, dtype=np.float64)
    if P.ndim != 2 or P.shape[0] < 2 or P.shape[1] != prob.dim or prob.lipschitz is None:
        return None
    if not (np.array_equal(P[0], prob.start) and np.array_equal(P[-1], prob.goal)):
        return None
    box = ~np.asarray(prob.periodic, dtype=bool)
    if np.any(P[:, box] < prob.lower[box]) or np.any(P[:, box] > prob.upper[box]):
        return None
    chk = check_path(
        prob.check_fn,
        P,
        float(prob.lipschitz),
        periodic=prob.periodic,
        lower=prob.lower,
        upper=prob.upper,
    )
    return float(chk.min_value) if chk.valid else None


def _witness_at(sc: Scenario, seconds: float, seed: int):
    """A verified path of ``sc`` found by the witness planner in ``seconds``, or None."""
    from nopath.evidence.witness import plan_attempts

    try:
        res, _ = plan_attempts(sc.problem(), time=max(seconds, 1e-3), seed=seed)
    except InputError:  # no planner, or an endpoint without clearance
        return None
    return res.path if res.found else None


class _Direction:
    """The search along one direction: doubling, then halving (module docstring). ``a`` only
    moves on an infeasible certificate and ``b`` on a verified path; a step that is neither
    moves the search on (``lo``) without moving them, and makes the result ``undecided``
    unless ``[a, b]`` still ends within the tolerance.

    Verified paths are reused: before a step is certified, the paths found so far (``paths``,
    shared by the directions of one member, the removal's path first) are re-checked in the
    changed scenario (:func:`_holds`), and a path that holds is the step's answer; after a path
    at ``s``, the same path is re-checked at smaller changes (halving down to half a tolerance
    above the search's floor) and ``b`` is the smallest change where it still holds."""

    def __init__(self, make, cap: float, tol: float, resolution, seed, cfg, label, paths=None):
        self.progress = None  # (text) -> None, one line per step
        self.make, self.cap, self.tol = make, float(cap), float(tol)
        self.resolution, self.seed, self.cfg, self.label = resolution, seed, cfg, label
        self.a, self.lo, self.b = 0.0, 0.0, None
        self.ev: dict = {"certifications": 0, "rechecks": 0}
        self.undecided: list[str] = []
        self.at_b = None
        self.s = min(cfg.first_step * self.tol, self.cap)  # the next doubling step
        self.stopped = False  # doubling ended without a path
        self.paths: list = paths if paths is not None else []
        self.infeasible: dict[float, list] = {}  # steps certified infeasible: their culprits
        self.confirmed: set[float] = set()

    def _say(self, s: float, what: str) -> None:
        if self.progress is not None:
            member, change, direction, unit = self.label
            self.progress(f"how much: {member} {change} {direction} by {s:.4g} {unit}: {what}")

    def _known_path(self, sc):
        prob = _problem_of(sc) if self.paths else None  # built once for every path
        if prob is None:
            return None
        for P in self.paths:
            self.ev["rechecks"] += 1
            c = _holds(prob, P)
            if c is not None:
                return c, P
        return None

    def step(self, s: float, deadline: float) -> str:
        sc = self.make(s)
        known = self._known_path(sc)
        if known is not None:
            kind, (info, path) = "path", known
            what = "a path found before holds (re-checked)"
        else:
            left = deadline - _time.perf_counter()
            kind, info, path = _answer(
                sc, self.resolution, self.seed, self.cfg, left, _path_hints(self.paths)
            )
            self.ev["certifications"] += 1
            what = {"infeasible": "infeasible", "path": "a verified path"}.get(kind, str(info))
        if kind == "path":
            self.b, self.ev["clearance_at_b"], self.at_b = s, info, path
            if not any(P is path for P in self.paths):
                self.paths.insert(0, path)
        elif kind == "infeasible":
            self.a, self.ev["culprits_at_a"] = s, info
            self.infeasible[s] = info
        else:
            self.undecided.append(f"at {s:.4g} {self.label[3]}: {info}")
        self._say(s, what)
        if kind == "path":
            self._pull_back(path)
        return kind

    def _pull_back(self, path) -> None:
        """``b`` lowered to the smallest change where ``path`` still holds (bisection down to
        half a tolerance above the floor ``max(a, lo)``)."""
        lo, hi = max(self.a, self.lo), float(self.b)
        start = hi
        while hi - lo > 0.5 * self.tol:
            m = 0.5 * (lo + hi)
            self.ev["rechecks"] += 1
            c = _holds(self.make(m), path)
            if c is None:
                lo = m
            else:
                hi, self.ev["clearance_at_b"] = m, c
        if hi < start:
            self.b = hi
            self._say(hi, f"the path at {start:.4g} still holds (re-checked)")

    def scout(self, deadline: float) -> None:
        """Re-checks only (no certification): the known paths at the doubling steps up to the
        cap; the first step where one holds becomes ``b`` (then lowered as far as it holds)."""
        s = self.s
        while self.paths and self.b is None and deadline - _time.perf_counter() > 0:
            s = min(s, self.cap)
            known = self._known_path(self.make(s))
            if known is not None:
                self.b, (self.ev["clearance_at_b"], self.at_b) = s, known
                self._say(s, "a path found before holds (re-checked)")
                self._pull_back(self.at_b)
                return
            if s >= self.cap:
                return
            s *= 2.0

    def double(self, deadline: float) -> None:
        """Doubling until a path, the cap (the cap itself is the last step) or the deadline."""
        while self.b is None and not self.stopped:
            s = self.s
            if s > self.cap and self.lo < self.cap:
                s = self.cap
            if deadline - _time.perf_counter() <= 0:
                self.undecided.append(f"the budget ran out before {s:.4g} {self.label[3]}")
                self.stopped = True
                return
            if s > self.cap or self.lo >= self.cap:
                self.stopped = True
                return
            self.step(s, deadline)
            if self.b is None:
                self.lo = s
            self.s = 2.0 * s

    def halve(self, deadline: float, beat: float | None = None) -> None:
        """Narrow ``[a, b]`` to the tolerance (after a path); with ``beat``, only while the
        interval still reaches below it (another direction's ``b``). The first steps go down
        from ``b`` by 1, 2, 4, ... tolerances (a path pulled back to where it stops holding is
        usually within a few tolerances of the answer: one certification then ends it, where
        halving from 0 takes five); after the first step without a path, halving."""
        if self.b is None:
            return
        gap = self.tol  # stepping down from b by 1, 2, 4, ... tolerances, until a non-path
        while self.b - max(self.a, self.lo) > self.tol and deadline - _time.perf_counter() > 0:
            floor = max(self.a, self.lo)
            if beat is not None and floor >= beat:
                return
            m = 0.5 * (floor + self.b)
            if gap is not None:
                m = max(m, self.b - gap)
            if self.step(m, deadline) != "path":
                self.lo, gap = m, None  # bisection from here on
            elif gap is not None:
                gap *= 2.0
        while self.lo - self.a > self.tol and deadline - _time.perf_counter() > 0:
            m = 0.5 * (self.a + self.lo)
            if self.step(m, deadline) != "infeasible":
                self.lo = m

    def confirm(self, deadline: float) -> bool:
        """The path search at ``a`` (``AdjustConfig.witness_time``), as ``nopath.certify``
        runs it after an infeasible trace. True when ``a`` stands (or is 0, or the budget is
        spent); False when a path was found there: then ``b = a``, and ``a`` falls back to the
        largest infeasible step below it (the search goes on from there)."""
        left = deadline - _time.perf_counter()
        if self.a <= 0 or self.a in self.confirmed or left <= 0:
            return True
        self.confirmed.add(self.a)
        self.ev["confirmations"] = self.ev.get("confirmations", 0) + 1
        path = _witness_at(self.make(self.a), min(self.cfg.witness_time, left), self.seed)
        if path is None:
            return True
        self.b, self.at_b = self.a, path
        self.paths.insert(0, path)
        self._say(self.a, "a verified path after all (the search after the trace found it)")
        self.a = self.lo = max((x for x in self.infeasible if x < self.a), default=0.0)
        if self.a > 0:
            self.ev["culprits_at_a"] = self.infeasible[self.a]
        else:
            self.ev.pop("culprits_at_a", None)
        return False

    def finish(self, deadline: float, beat: float | None = None) -> None:
        """Halving and confirming ``a`` until it stands."""
        self.halve(deadline, beat)
        while not self.confirm(deadline):
            self.halve(deadline, beat)

    def bracket(self) -> Bracket:
        member, change, direction, unit = self.label
        ev = self.ev
        if self.b is None:
            ev["reason"] = "; ".join(self.undecided[-3:]) or f"no path up to {self.cap:g} {unit}"
            status = "none" if not self.undecided and self.stopped else "undecided"
            return Bracket(member, change, direction, status, self.a, None, unit, ev)
        if self.undecided:
            ev["reason"] = "; ".join(self.undecided[-3:])
        status = "bracket" if self.b - self.a <= self.tol + 1e-12 else "undecided"
        return Bracket(member, change, direction, status, self.a, self.b, unit, ev, self.at_b)


def _search(
    make,
    cap: float,
    tol: float,
    resolution,
    seed,
    cfg,
    deadline,
    label,
    progress=None,
    paths=None,
    monotone: bool = False,
) -> Bracket:
    """One direction searched to its end (:class:`_Direction`). ``monotone``: a larger change
    only adds free space (a smaller obstacle nested in the larger, a wider box), so a path at
    ``s`` holds at every larger change; the cap is then certified first, and when it is
    infeasible no smaller change can open a path."""
    d = _Direction(make, cap, tol, resolution, seed, cfg, label, paths)
    d.progress = progress
    if monotone:
        kind = d.step(d.cap, deadline)
        if kind == "infeasible" and d.confirm(deadline):
            d.lo, d.stopped = d.cap, True  # no path at the cap: none below it either
        elif d.b is None:  # undecided at the cap: search from the bottom
            d.double(deadline)
    else:
        d.double(deadline)
    d.finish(deadline)
    return d.bracket()


def _moves(searches: list[_Direction], deadline: float) -> None:
    """The move directions together (module docstring).

    1. Scouting: the known paths (the removal's first) are re-checked along each direction at
       the doubling steps; the first step where one holds is that direction's ``b`` (lowered
       by :meth:`_Direction._pull_back`). Milliseconds each, no certification.
    2. The most promising direction (the smallest scouted ``b``; the first one when none was
       scouted) is searched in full: doubling, halving to the tolerance, ``a`` confirmed.
    3. Every other direction is certified once, one tolerance below the best ``b`` so far: a
       path there beats the best, and that direction is halved in turn; otherwise it stops
       (``none``: infeasible there, smaller moves not tried).
    """
    if not searches:
        return
    for d in searches:
        d.scout(deadline)
    order = sorted(searches, key=lambda x: (x.b is None, x.b or 0.0))
    order[0].double(deadline)
    order[0].finish(deadline)
    for d in order[1:]:
        best = min((x.b for x in searches if x.b is not None), default=None)
        if best is None:  # nobody has a path yet: this one is searched in full
            d.double(deadline)
            d.finish(deadline)
            continue
        probe = best - d.tol
        if d.b is not None and d.b <= probe:
            d.finish(deadline)
            continue
        d.cap, d.ev["capped_at"] = best, best
        if probe <= max(d.a, d.lo) or deadline - _time.perf_counter() <= 0:
            d.stopped = True
            continue
        kept, d.b = (d.b, d.at_b), None  # a scouted path above the probe is kept as b
        if d.step(probe, deadline) == "path":
            d.finish(deadline)
            continue
        if kept[0] is not None:
            d.b, d.at_b = kept
        d.lo, d.stopped = probe, True
        if not d.confirm(deadline):  # a path at the probe after all: it beats the best
            d.finish(deadline)


def _widening(sc, member, lim, resolution, seed, cfg, deadline, progress, paths) -> Bracket:
    """The search of a joint-limit face ``lim = (joint, side)``: widened by ``s``."""
    joint, side = lim
    names = list(sc.robot.joint_names)
    if joint not in names:
        raise InputError(f"{member}: no joint {joint!r}; joints: {', '.join(names)}")
    j = next(x for x in sc.robot.moving_joints if x.name == joint)
    if j.periodic:
        raise InputError(f"{member}: joint {joint} is continuous; it has no limit to widen")
    unit = "m" if j.type == "prismatic" else "rad"
    tol = cfg.tolerance_m if unit == "m" else cfg.tolerance_rad
    return _search(
        lambda s: _widened(sc, joint, side, s),
        cfg.max_widening,
        tol,
        resolution,
        seed,
        cfg,
        deadline,
        (member, "widen", side, unit),
        progress,
        paths,
        monotone=True,
    )


def _capped_reason(found: Bracket) -> str:
    """Why a move direction stopped at another direction's best move."""
    why = f"cannot beat {found.evidence['capped_at']:g} m, the best move of another direction"
    if found.a > 0:
        why += f": infeasible at {found.a:g} m (smaller moves were not tried)"
    return why


def adjust(
    scenario,
    member: str,
    *,
    time: float = 120.0,
    seed: int = 0,
    resolution: float | None = None,
    config: AdjustConfig | None = None,
    directions: list[str] | None = None,
    path=None,
    progress=None,
) -> Adjustment:
    """The smallest change of one obstacle or joint-limit face that opens a path (module
    docstring).

    Args:
        scenario: a :class:`~nopath.scenarios.Scenario`, built-in name or scenario file.
        member: an obstacle name, or ``limit:<joint>:lower|upper``.
        time: seconds for all directions together.
        seed: of every certification.
        resolution: the lattice resolution (default the scenario's).
        config: tolerances and caps.
        directions: for an obstacle, a subset of ``+x -x +y -y +z -z`` (its own axes),
            ``away`` (needs ``path``) and ``shrink`` (uniformly, about its centre); default
            all of them (``away`` first when a path is given; ``shrink`` for spheres,
            capsules, boxes and cylinders).
        path: (K, d) a verified path of the problem without ``member`` (its removal's
            witness, ``explain``'s sufficient claim): adds the direction ``away``, from the
            robot's solid that passes nearest the obstacle's centre along that path to the
            centre (:func:`away_direction`). It is also re-checked at every step before a
            certification: where it holds, it is that step's path.
        progress: called with one line of text per step (the change tried and its answer),
            or None.

    Raises:
        InputError: an unknown member or direction, a continuous joint, a bad budget.
    """
    cfg = config or AdjustConfig()
    sc = load_scenario(scenario) if not isinstance(scenario, Scenario) else scenario
    if not (isinstance(time, int | float) and time > 0):
        raise InputError(f"time must be a number of seconds > 0, got {time!r}")
    t0 = _time.perf_counter()
    deadline = t0 + float(time)
    out: list[Bracket] = []
    paths = [] if path is None else [np.asarray(path, dtype=np.float64)]  # re-checked first
    lim = parse_limit(member)
    if lim is not None:
        out.append(_widening(sc, member, lim, resolution, seed, cfg, deadline, progress, paths))
        return Adjustment(member, out, _time.perf_counter() - t0)
    ob = next((o for o in sc.scene.obstacles if o.name == member), None)
    if ob is None:
        raise InputError(
            f"unknown obstacle {member!r}; obstacles: {', '.join(sc.scene.names)} (or a "
            "joint-limit face limit:<joint>:lower|upper)"
        )
    axes = {"+x": ob.R[:, 0], "-x": -ob.R[:, 0], "+y": ob.R[:, 1], "-y": -ob.R[:, 1]}
    axes |= {"+z": ob.R[:, 2], "-z": -ob.R[:, 2]}
    away = None if path is None else away_direction(sc, member, path)
    if away is not None:
        axes = {"away": away} | axes
    shrinkable = _kind_name(ob) in _SHRINKABLE
    known = [*axes, "shrink"]
    chosen = directions or [*axes, *(["shrink"] if shrinkable else [])]
    if "away" in chosen and away is None:
        raise InputError(
            "direction 'away' needs the path of the obstacle's removal (path=...), one that "
            "passes apart from the obstacle's centre"
        )
    bad = [d for d in chosen if d not in known]
    if bad:
        raise InputError(f"unknown direction(s) {', '.join(bad)}; directions: {', '.join(known)}")
    if "shrink" in chosen and not shrinkable:
        raise InputError(
            f"{member} is a {_kind_name(ob)}: only spheres, capsules, boxes and cylinders shrink"
        )
    moves = [d for d in chosen if d != "shrink"]
    vec = {d: np.asarray(axes[d], dtype=np.float64) for d in moves}
    searches = [
        _Direction(
            lambda s, u=vec[d]: _moved(sc, member, s * u),
            cfg.max_move,
            cfg.tolerance_m,
            resolution,
            seed,
            cfg,
            (member, "move", d, "m"),
            paths,
        )
        for d in moves
    ]
    for search in searches:
        search.progress = progress
    _moves(searches, deadline)
    for d, search in zip(moves, searches, strict=True):
        found = search.bracket()
        found.evidence["direction_vector"] = [float(x) for x in vec[d]]
        if "capped_at" in found.evidence and found.b is None and found.status == "none":
            found.evidence["reason"] = _capped_reason(found)
        out.append(found)
    if "shrink" in chosen:
        out.append(
            _search(
                lambda s: _shrunk(sc, member, s),
                cfg.max_shrink,
                cfg.tolerance_shrink,
                resolution,
                seed,
                cfg,
                deadline,
                (member, "shrink", "shrink", "fraction"),
                progress,
                paths,
                monotone=True,
            )
        )
    return Adjustment(member, out, _time.perf_counter() - t0)


def away_direction(scenario: Scenario, member: str, path) -> np.ndarray | None:
    """(3,) unit vector from the point nearest the obstacle's centre among the robot solids'
    centres along ``path`` (400 configurations, then twice 100 around the nearest) to that
    centre: the way to move
    the obstacle away from where the removal's path passes. None when they meet (closer than
    1 mm)."""
    ob = next(o for o in scenario.scene.obstacles if o.name == member)
    Q = resample_path(np.asarray(path, dtype=np.float64), 400, scenario.periodic)
    nearest = None
    for _ in range(3):  # the nearest sample, then finer around it
        centres = scenario.robot.primitive_poses(Q)[:, :, :3, 3]
        if not centres.shape[1]:
            return None
        dist = np.linalg.norm(centres - ob.t, axis=2)
        k, p = np.unravel_index(np.argmin(dist), dist.shape)
        nearest = centres[k, p]
        lo, hi = max(k - 1, 0), min(k + 1, len(Q) - 1)
        Q = resample_path(Q[lo : hi + 1], 100, scenario.periodic)
    gap = ob.t - nearest
    n = float(np.linalg.norm(gap))
    return None if n < 1e-3 else gap / n


def adjust_sufficient(
    scenario: Scenario,
    explanation,
    *,
    time: float = 120.0,
    seed: int = 0,
    resolution: float | None = None,
    config: AdjustConfig | None = None,
    progress=None,
) -> list[Adjustment]:
    """:func:`adjust` for every obstacle or limit that alone opens a path in ``explanation``
    (a :class:`~nopath.removal.explain.Explanation` of ``scenario``), ``time`` seconds each,
    in the explanation's order."""
    return [
        adjust(
            scenario,
            c.removed[0],
            time=time,
            seed=seed,
            resolution=resolution,
            config=config,
            path=None if parse_limit(c.removed[0]) else c.path,
            progress=progress,
        )
        for c in explanation.sufficient
        if len(c.removed) == 1
    ]
