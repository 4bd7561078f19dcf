"""Human-readable rendering of certificates: verdict first, culprits by name, then the evidence."""

from __future__ import annotations

import re
import textwrap

from nopath.certificate.memory import METHODS
from nopath.certificate.reasons import CONTINUOUS_JOINT_WRAP, ENDPOINT_WITHIN_ONE_CELL, meaning
from nopath.certificate.result import Certificate
from nopath.cspace.limits import is_limit, limit_words

_HEADLINE = {
    "infeasible": "INFEASIBLE: no collision-free path from start to goal (at this resolution)",
    "not_separated": "NOT SEPARATED: the traced obstacle boundary does not separate start and goal",
    "unknown": "UNKNOWN: no certified answer (see the reason below)",
    "feasible": "FEASIBLE: a collision-free path exists",
}

_GUARANTEE = {
    "infeasible": (
        "What this guarantees: the traced boundary, made of the culprits' contact surfaces, "
        "separates start from goal. It is resolution-dependent: a passage narrower than the "
        "lattice (about one circumradius in C-space) can be invisible to it.{witness} Run with "
        "--prove for a proof that holds at every resolution. Which obstacles to remove or move, "
        "and by how much: 'nopath explain' (each removal it names comes with a verified path)."
    ),
    "not_separated": (
        "This is not a proof that a path exists: it only says that no traced boundary "
        "component separates start and goal at this resolution. A planner can find the path."
    ),
    "unknown": (
        "No answer: nothing above is a verdict (the components were not all traced, so their "
        "crossing counts decide nothing). Raise the budget or coarsen the resolution and run "
        "again."
    ),
    f"unknown:{CONTINUOUS_JOINT_WRAP}": (
        "No answer: a traced boundary separates the cut joint box, but it reaches the cut of a "
        "continuous joint or winds round it, so a path may go round the other way. The witness "
        "planner (SO(2) for continuous joints) is the way to show a path; bounding the joint in "
        "the scenario's joint_limits makes the box the configuration space."
    ),
    f"unknown:{ENDPOINT_WITHIN_ONE_CELL}": (
        "No answer: an endpoint lies within one lattice cell of an obstacle. Refine the "
        "resolution (or give fn a Lipschitz bound, so that a free anchor can be verified)."
    ),
    "feasible": "The path was re-checked densely with nopath's own signed distance.",
    "proven": (
        "What this guarantees: no continuous collision-free path from start to goal exists "
        "inside the joint limits, at any resolution. Every point of a closed surface that "
        "separates the goal from the start (odd crossing parity) was shown in collision by a "
        "Lipschitz bound over small cells of configuration space; 'nopath verify' re-checks an "
        "exported proof with independent distances (coal). Which obstacles to remove or move: "
        "'nopath explain'."
    ),
}


def _fmt_s(x: float) -> str:
    return f"{x:.3f} s" if x < 10 else f"{x:.1f} s"


def _fmt_bytes(n: int) -> str:
    return f"{n / 2**20:.0f} MiB" if n < 2**30 else f"{n / 2**30:.2f} GiB"


def format_certificate(cert: Certificate, title: str | None = None) -> str:
    """Multi-line text for a terminal: verdict, culprits, evidence, guarantee."""
    lines = _head(cert, title)
    lines += ["", "Evidence", *(_wrap(e) for e in _evidence(cert)), ""]
    lines += _guarantee(cert)
    return "\n".join(lines)


#: Evidence lines are wrapped at this width, continuation lines under the value column.
WIDTH = 100


def _wrap(line: str, indent: int = 18) -> str:
    """One evidence line wrapped at :data:`WIDTH` (a number stays with its unit)."""
    if len(line) <= WIDTH or line.startswith("    #"):
        return line
    glued = re.sub(r"(\d) (s|MiB|GiB|m|cm|mm)\b", "\\1\u00a0\\2", line)
    return "\n".join(textwrap.wrap(glued, WIDTH, subsequent_indent=" " * indent)).replace(
        "\u00a0", " "
    )


def _head(cert: Certificate, title: str | None) -> list[str]:
    """The verdict, the culprits or the witness, and the reason of an unknown."""
    head = _HEADLINE.get(cert.verdict, cert.verdict.upper())
    if _proven(cert):
        head = "INFEASIBLE, PROVEN: no collision-free path exists, at any resolution"
    lines = [f"{title}: {head}" if title else head]
    return _head_rest(cert, lines)


def _head_rest(cert: Certificate, lines: list[str]) -> list[str]:
    w = cert.witness or {}
    if cert.verdict == "feasible":
        clear = float(w.get("min_clearance_bound", 0.0))
        clear += float((cert.model or {}).get("clearance", 0.0))  # the bound is past the padding
        lines[0] += f" (clearance at least {length_words(clear)})"
    if cert.verdict == "infeasible":
        obstacles = [c for c in cert.culprits if not is_limit(c)]
        limits = [limit_words(c) for c in cert.culprits if is_limit(c)]
        lines.append(f"Culprits: {', '.join(obstacles) or '-'}")
        if limits:
            lines.append(f"Joint limits that close it: {', '.join(limits)}")
        lines.append(
            "  (together they wall the goal off; one alone need not: 'nopath explain' finds "
            "what to remove)"
        )
    if cert.verdict == "feasible":
        lines.append(
            f"Witness: {w.get('planner')} found a path of {w.get('waypoints')} waypoints, "
            "re-checked densely with nopath's own distances"
        )
        lines += _clearance_advice(cert)
        if cert.traced_verdict == "infeasible":
            lines.append(
                f"The trace alone said infeasible: separated at resolution {cert.resolution:g}, "
                "but a path exists, so a passage is narrower than the resolution."
            )
    if cert.incomplete:
        lines.append(f"Reason: {cert.incomplete}: {meaning(cert.incomplete)}")
    return lines


def length_words(m: float) -> str:
    """A length in metres as a roboticist reads it: mm below a centimetre, else cm or m."""
    m = float(m)
    if abs(m) < 0.01:
        return f"{m * 1000:.2g} mm"
    if abs(m) < 1.0:
        return f"{m * 100:.3g} cm"
    return f"{m:.3g} m"


#: A verified path closer than this to an obstacle gets a word on margins (MoveIt's default
#: padding is 1 cm for links; 1 mm is where sensing and calibration errors start to matter).
SMALL_CLEARANCE_M = 1e-3


def _clearance_advice(cert: Certificate) -> list[str]:
    w = cert.witness or {}
    c = float(w.get("min_clearance_bound", 0.0))
    asked = float((cert.model or {}).get("clearance", 0.0))
    if asked > 0:
        return [f"  (every obstacle padded by {length_words(asked)}, as asked with --clearance)"]
    if c >= SMALL_CLEARANCE_M:
        return []
    return [
        f"  (the path passes within {length_words(c)} of an obstacle: to ask for a margin, "
        "run again with --clearance METRES, which pads every obstacle)"
    ]


def _proven(cert: Certificate) -> bool:
    return cert.verdict == "infeasible" and cert.proof is not None and cert.proof.proven


def _evidence(cert: Certificate) -> list[str]:
    """Resolution, segment, model, components, work, timings, witness, proof, notes: the
    paper's terms, each with a few words of what it means."""
    lines = [
        f"  resolution      {cert.resolution:g}: the lattice step in joint space (rad or m); "
        f"cells are up to {cert.circumradius:.3g} across (circumradius), and a gap narrower "
        "than a cell can be missed",
    ]
    if cert.lambda_max is not None:
        sampled = ""
        if cert.lambda_max_sampled is not None:
            sampled = f"; {cert.lambda_max_sampled:.3g} with sampled speeds, as in the paper"
        lines.append(
            f"  lambda_max      {cert.lambda_max:.3g}: the coarsest step sure to see the thinnest "
            f"obstacle (heuristic, from a guaranteed bound on how fast the robot moves{sampled})"
        )
    lines += _resolution_advice(cert)
    lines.append(
        f"  segment         the straight start-goal motion enters or leaves collision "
        f"{cert.segment_crossings} time{'' if cert.segment_crossings == 1 else 's'} (sampled); "
        f"the lattice walk from start to goal (parity query '{cert.parity}') counts "
        f"{cert.parity_crossings}"
    )
    if cert.model is not None:
        lines.append(_model_line(cert.model))
    lines += _component_lines(cert)
    lines.append(
        f"  work            {cert.edges:,} crossing edges traced (lattice edges with one end in "
        f"collision), {cert.fn_evals:,} configurations evaluated, {cert.trace_seeds} seeds "
        f"(rays per midpoint: {cert.rays})"
    )
    lines.append(f"  timings         {_timings_text(cert.timings)}")
    lines += _memory_lines(cert)
    w = cert.witness or {}
    if w.get("ran"):
        found = "path found" if w.get("found") else f"no path ({w.get('reason')})"
        budget = w.get("budget", 0.0)
        how = ", guided by the traced boundary" if w.get("guided") else ""
        rest = ""
        if _proven(cert):
            rest = "; the rest of the witness time was not spent: the proof rules a path out"
        lines.append(
            f"  witness         {w.get('planner')}{how}, budget {budget:.1f} s: {found}{rest}"
        )
    elif w:
        lines.append(f"  witness         {w.get('reason')}")
    lines += _proof_lines(cert)
    lines += [
        f"  note            {note}"
        for note in cert.notes
        if getattr(note, "code", None) != "resolution_above_lambda_max"
    ]
    return lines


#: Loading cached kernels also counts as compiling (Numba reports both): below this it is that.
COMPILE_WORTH_SAYING_S = 3.0


def _timings_text(t: dict) -> str:
    """Seconds per stage; the model build where there was one, and the compile share."""
    keys = [("model", "model"), ("seeding", "seeding"), ("trace", "trace")]
    keys += [("witness", "witness search"), ("proof", "proof"), ("total", "total")]
    parts = [
        f"{label} {_fmt_s(float(t.get(k, 0.0)))}"
        for k, label in keys
        if k in ("seeding", "trace", "witness", "total") or float(t.get(k, 0.0)) >= 0.0005
    ]
    text = ", ".join(parts)
    c = float(t.get("compile", 0.0))
    if c >= COMPILE_WORTH_SAYING_S:
        text += (
            f" (of which compiling nopath's kernels {_fmt_s(c)}: a first run compiles them, "
            "later runs load them from the cache)"
        )
    return text


def _resolution_advice(cert: Certificate) -> list[str]:
    """What to do when the step is coarser than lambda_max; nothing where a proof or a verified
    path already answers."""
    lm, res = cert.lambda_max, cert.resolution
    if lm is None or not res > lm or _proven(cert) or cert.verdict == "feasible":
        return []
    ratio = (res / lm) ** max(cert.dim - 1, 1)  # the traced boundary is a (d-1)-surface
    fine = float(f"{lm:.2g}")
    trace_s = float(cert.timings.get("trace", 0.0))
    if ratio > 1e4:
        cost = f"about {ratio:.0e} times the boundary cells: out of reach at this size"
    else:
        est = trace_s * ratio
        cost = f"about {ratio:.0f} times the boundary cells, roughly {_fmt_s(est)} of tracing"
    return [
        f"  advice          the step {res:g} is coarser than lambda_max {lm:.3g}, so a thin "
        f"obstacle could be missed. To look finer: --resolution {fine:g} ({cost}); or "
        "--prove for an answer at every resolution"
    ]


def _memory_lines(cert: Certificate) -> list[str]:
    """The peak resident memory per phase, in the order of the timings line."""
    pr = cert.peak_rss
    if pr is None or not pr.bytes:
        return []
    names = {"seeding": "seeding", "trace": "trace", "proof": "proof"}
    names |= {"witness": "witness search", "total": "total"}
    parts = [f"{label} {_fmt_bytes(pr.bytes[k])}" for k, label in names.items() if k in pr.bytes]
    return [f"  peak memory     {', '.join(parts)} (resident; {METHODS[pr.method]})"]


def _model_line(m: dict) -> str:
    n = m.get("self_pairs", 0)
    sc_txt = (
        (
            f"self-collision on ({n} link pair{'' if n == 1 else 's'})"
            if n
            else "self-collision on (no link pairs)"
        )
        if m.get("self_collision")
        else "self-collision NOT checked"
    )
    extra = []
    if m.get("allowed"):
        extra.append("allowed contacts " + ", ".join("/".join(p) for p in m["allowed"]))
    if m.get("removed"):
        extra.append("removed " + ", ".join(m["removed"]))
    if m.get("continuous_joints"):
        extra.append("continuous joints " + ", ".join(m["continuous_joints"]))
    if m.get("locked"):
        extra.append("locked " + ", ".join(f"{k}={v:g}" for k, v in m["locked"].items()))
    if m.get("mimic_joints"):
        extra.append("mimic joints " + ", ".join(m["mimic_joints"]))
    if m.get("hull_links"):
        extra.append(
            "mesh links as convex hulls (they over-approximate the links: a path is safe for "
            "the real links, a separation is about the hulls): " + ", ".join(m["hull_links"])
        )
    if m.get("decomposed_links"):
        extra.append(
            f"mesh links as convex pieces, {m.get('meshes', 'convex decomposition')} (they "
            "approximate the links and need not contain them: neither a path nor a separation "
            "is about the real links): " + ", ".join(m["decomposed_links"])
        )
    geo = m.get("geometry", "collision")
    return f"  model           {geo} geometry, {sc_txt}" + "".join(f"; {e}" for e in extra)


def _component_lines(cert: Certificate) -> list[str]:
    if not cert.components:
        return []
    unknown = cert.verdict == "unknown"
    gloss = (
        "connected pieces of the C-space obstacle boundary, the set of joint values where the "
        "robot just touches something; an odd crossing count walls start and goal apart"
    )
    if unknown:
        gloss = "traced in part only; their crossing counts so far decide nothing"
    lines = [f"  components      {len(cert.components)} traced: {gloss}"]
    for c in cert.components:
        tag = "separating" if c.separating else "not separating"
        if not c.complete:
            tag = "partial"
        parity = "odd" if c.crossings % 2 else "even"
        if unknown:
            tag = "unfinished" if not c.complete else tag
            parity = "so far" if not c.complete else parity
        obst = ", ".join(c.obstacles) if c.obstacles else "-"
        bnd = ""
        if c.reaches_boundary and not c.wraps:
            faces = [limit_words(n) for n in c.limits]
            bnd = ", cut by the joint limits" + (f" ({', '.join(faces)})" if faces else "")
        if c.wraps:
            bnd = ", reaches the cut of a continuous joint"
        loops = ", loops " + "/".join(str(n) for n in c.loop_crossings) if c.loop_crossings else ""
        part = " so far" if not c.complete else ""
        lines.append(
            f"    #{c.id:<3d} {tag:<15s} crossings {c.crossings} ({parity}){loops}, "
            f"{c.edges:,} edges{part}{bnd}; obstacles: {obst}"
        )
    return lines


def _proof_lines(cert: Certificate) -> list[str]:
    lines = []
    if cert.refinement:
        steps = " -> ".join(
            f"{r['resolution']:g}: {r['verdict']}{', proven' if r['proven'] else ''} "
            f"({r['edges']:,} edges, {_fmt_s(r['seconds'])})"
            for r in cert.refinement
        )
        lines.append(f"  refinement      {steps}")
    pr = cert.proof
    if pr is None:
        return lines
    if pr.proven:
        # the cells counted as 'nopath verify' counts them: those bounded; the halved ones apart
        cells = f"{pr.leaves:,} cells ({pr.depth} halvings)"
        if pr.data is not None:
            halved = len(pr.data.split_simplex)
            cells = f"{pr.data.leaves:,} cells, {halved:,} more halved ({pr.depth} halvings)"
        lines.append(
            f"  proof           proven: level set fn = -{pr.epsilon:.3g} m at resolution "
            f"{pr.resolution:g}, {pr.simplices:,} simplices, {cells}, worst bound "
            f"{pr.worst_margin:+.2g} m, {_fmt_s(pr.seconds)}"
        )
    else:
        lines.append(f"  proof           not proven ({_fmt_s(pr.seconds)}): {pr.failed}")
    return lines


def _guarantee(cert: Certificate) -> list[str]:
    """What the answer guarantees and what it does not."""
    w = cert.witness or {}
    wtext = ""
    if w.get("ran") and not w.get("found"):
        wtext = f" The witness planner found no path in {w.get('budget', 0.0):.1f} s."
    key = f"{cert.verdict}:{cert.incomplete}"
    text = _GUARANTEE.get(key, _GUARANTEE.get(cert.verdict, ""))
    if _proven(cert):
        text = _GUARANTEE["proven"]
        if cert.continuous:
            text = text.replace(
                "inside the joint limits,",
                "inside the joint limits, the continuous joints turning freely (on the torus),",
            )
    lines = [text.replace("{witness}", wtext)]
    if cert.model is not None:
        lines.append(
            "It is a statement about the collision model above (the robot's geometry as "
            "described, against the named obstacles)."
        )
        if cert.model.get("hull_links"):
            lines.append(
                "Mesh links are their convex hulls, which contain the meshes: a verified path "
                "is collision-free for the real links too, but 'infeasible' is proven for the "
                "hulls only (the real links may pass where their hulls cannot)."
            )
        if cert.model.get("decomposed_links"):
            lines.append(
                "Mesh links are convex pieces of a decomposition, which approximate the meshes "
                "within its concavity threshold but need not contain them: a 'feasible' path "
                "is collision-free for the pieces, not automatically for the real links, and "
                "'infeasible' is about the pieces."
            )
    return lines
