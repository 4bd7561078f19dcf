"""Query files and result files of ``nopath batch`` (JSON Lines).

A query file has one JSON object per line (blank lines are skipped)::

    {"id": "grasp-17", "start": [0, 0, 0, 0], "goal": {"base_yaw": 0.1, "shoulder": 1.2, ...}}

``id`` is a string or an integer, unique in the file; ``start`` and ``goal`` are written as in
scenario files (a list in joint order, or a map by joint name; continuous joints wrap). Every
line is checked before any work. :func:`read_queries` (the API) raises an InputError naming
``file:line`` at the first bad one; :func:`scan_queries` (``nopath batch``) collects every bad
line, so that the good ones can run, and turns a query with an endpoint in collision into a
result (``verdict``: ``start_in_collision`` or ``goal_in_collision``), not an error.

A result file has one JSON certificate per line (``Certificate.to_dict()`` with the query's
``id`` first). Lines are appended and flushed one by one, so a run that stops leaves every
finished query in the file; the next run skips the ids already there (a last line cut off by
the stop is dropped first), after checking that the file answers the same questions (scene,
resolution, seed).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from nopath.certificate import Certificate
from nopath.cspace.problem import Problem
from nopath.errors import InputError
from nopath.scenarios import Scenario, read_configuration

QUERY_FIELDS = ("id", "start", "goal")


@dataclass(frozen=True, eq=False)
class Query:
    """One (start, goal) question of a batch."""

    id: str | int
    """The query's id (unique in its file)."""
    start: np.ndarray
    """(d,) start configuration (continuous joints wrapped)."""
    goal: np.ndarray
    """(d,) goal configuration."""
    line: int = 0
    """Line of the query file (1-based; 0 when not read from a file)."""


def read_queries(path: str | Path, scenario: Scenario, problem: Problem) -> list[Query]:
    """Every query of a JSON Lines file, checked against the scenario's joints and limits and
    against ``problem`` (start and goal free); InputError naming ``file:line`` otherwise."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"{path}: cannot read the query file ({exc.strerror})") from None
    queries: list[Query] = []
    seen: dict[str | int, int] = {}
    for lineno, raw in enumerate(text.splitlines(), 1):
        if not raw.strip():
            continue
        where = f"{path}:{lineno}"
        q = _query(where, raw, scenario, lineno)
        if q.id in seen:
            raise InputError(f"{where}: id {q.id!r} repeats line {seen[q.id]}")
        seen[q.id] = lineno
        try:
            problem.with_endpoints(q.start, q.goal)
        except InputError as exc:
            raise InputError(f"{where}: {exc}") from None
        queries.append(q)
    return queries


@dataclass(frozen=True)
class ScannedQueries:
    """A query file read line by line (:func:`scan_queries`): what can run, what is answered
    already by its endpoints, and what is wrong."""

    queries: list[Query]
    """The queries to certify (start and goal free), in file order."""
    in_collision: list[tuple[Query, dict]]
    """Queries with an endpoint in collision, each with its result record
    (:func:`endpoint_record`): an answer, not an error."""
    bad: list[tuple[int, str]]
    """``(line, message)`` of each line that is not a valid query (the message names
    ``file:line``)."""


def scan_queries(
    path: str | Path, scenario: Scenario, problem: Problem, expect: dict | None = None
) -> ScannedQueries:
    """Every line of a query file checked: the good ones to run, those with an endpoint in
    collision as results (``verdict`` ``start_in_collision`` / ``goal_in_collision``, naming the
    colliding pairs and depths; ``expect``'s fields added, as :func:`done_ids` checks them), and
    every bad line with its message. Only an unreadable file is an InputError."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise InputError(f"{path}: cannot read the query file ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not a text file ({exc.reason})") from None
    good: list[Query] = []
    hits: list[tuple[Query, dict]] = []
    bad: list[tuple[int, str]] = []
    seen: dict[str | int, int] = {}
    for lineno, raw in enumerate(text.splitlines(), 1):
        if not raw.strip():
            continue
        where = f"{path}:{lineno}"
        try:
            q = _query(where, raw, scenario, lineno)
            if q.id in seen:
                raise InputError(f"{where}: id {q.id!r} repeats line {seen[q.id]}")
            seen[q.id] = lineno
            hit = _endpoint_collision(scenario, q)
            if hit is not None:
                hits.append((q, {**endpoint_record(q, *hit), **(expect or {})}))
                continue
            problem.with_endpoints(q.start, q.goal)
        except InputError as exc:
            msg = str(exc)
            bad.append((lineno, msg if msg.startswith(where) else f"{where}: {msg}"))
            continue
        good.append(q)
    return ScannedQueries(good, hits, bad)


def _endpoint_collision(scenario: Scenario, q: Query):
    """``(which, pairs)`` for the first endpoint of ``q`` in collision, else None."""
    for which, conf in (("start", q.start), ("goal", q.goal)):
        pairs = scenario.sdf.colliding_pairs(conf)
        if pairs:
            return which, pairs
    return None


def endpoint_record(q: Query, which: str, pairs) -> dict:
    """The result line of a query whose ``which`` endpoint collides: ``verdict``
    ``<which>_in_collision``, and each colliding pair with its depth in metres (0: touching)."""
    return {
        "id": q.id,
        "verdict": f"{which}_in_collision",
        "colliding": [
            {
                "link": p.link,
                "other": p.other,
                "self_collision": bool(p.self_collision),
                "depth_m": float(-p.value),
            }
            for p in pairs
        ],
    }


def _query(where: str, raw: str, scenario: Scenario, lineno: int) -> Query:
    try:
        obj = json.loads(raw)
    except json.JSONDecodeError as exc:
        raise InputError(f"{where}: not JSON: {exc.msg} (column {exc.colno})") from None
    if not isinstance(obj, dict):
        raise InputError(
            f"{where}: a query is a JSON object with {', '.join(QUERY_FIELDS)}, got "
            f"{type(obj).__name__}"
        )
    extra = sorted(set(obj) - set(QUERY_FIELDS))
    if extra:
        raise InputError(
            f"{where}: unknown field(s) {', '.join(map(str, extra))}; a query has "
            f"{', '.join(QUERY_FIELDS)}"
        )
    missing = [k for k in QUERY_FIELDS if k not in obj]
    if missing:
        raise InputError(f"{where}: missing {', '.join(missing)}")
    qid = obj["id"]
    if isinstance(qid, bool) or not isinstance(qid, str | int):
        raise InputError(f"{where}: id must be a string or an integer, got {qid!r}")
    start = read_configuration(where, "start", obj["start"], scenario.robot)
    goal = read_configuration(where, "goal", obj["goal"], scenario.robot)
    return Query(id=qid, start=start, goal=goal, line=lineno)


def result_record(query_id: str | int, cert: Certificate) -> dict:
    """One line of a result file: the query's id, then the certificate."""
    return {"id": query_id, **cert.to_dict()}


def done_ids(path: str | Path, expect: dict | None = None) -> set:
    """Ids already in a result file (empty when it does not exist). A last line cut off by a
    stop (no newline, not JSON) is removed from the file; any other line that is not a result,
    or one whose fields differ from ``expect`` (e.g. ``{"problem": ..., "resolution": ...,
    "seed": ...}``: another scene or lattice), is an InputError (the file is not appended to)."""
    path = Path(path)
    expect = expect or {}
    if not path.exists():
        return set()
    data = path.read_bytes()
    lines = data.split(b"\n")
    tail = lines.pop()  # after the last newline: b"" for a whole file
    done = set()
    for lineno, raw in enumerate(lines, 1):
        if raw.strip():
            done.add(_result_id(path, lineno, raw, expect))
    if tail.strip():
        try:
            done.add(_result_id(path, len(lines) + 1, tail, expect))
            with path.open("ab") as fh:  # a whole last line without its newline
                fh.write(b"\n")
        except _NotAResult:  # cut off mid-line by a stop: drop it, that query runs again
            with path.open("r+b") as fh:
                fh.truncate(len(data) - len(tail))
    return done


class _NotAResult(InputError):
    """A line that is no result at all (as opposed to another question's result)."""


def _result_id(path: Path, lineno: int, raw: bytes, expect: dict):
    try:
        obj = json.loads(raw)
    except (json.JSONDecodeError, UnicodeDecodeError):
        obj = None
    ok = isinstance(obj, dict) and "verdict" in obj
    if not ok or isinstance(obj.get("id"), bool) or not isinstance(obj.get("id"), str | int):
        raise _NotAResult(
            f"{path}:{lineno}: not a result line of nopath batch; choose another output file "
            "or remove that line"
        )
    for key, want in expect.items():
        if obj.get(key) != want:
            raise InputError(
                f"{path}:{lineno}: a result with {key} {obj.get(key)!r}, not {want!r}: this "
                "file answers other questions; choose another output file"
            )
    return obj["id"]
