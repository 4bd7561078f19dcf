"""A certificate's summary, verdict first: :func:`summary_rows` (label -> text) and
:func:`summary_html` (what a notebook shows for a :class:`~nopath.certificate.Certificate`, and the
head of ``nopath report``)."""

from __future__ import annotations

import html

from nopath._validate import finite_number

_HEAD = {
    "infeasible": "INFEASIBLE: no collision-free path from start to goal",
    "feasible": "FEASIBLE: a collision-free path exists",
    "not_separated": "NOT SEPARATED: no traced boundary separates start and goal",
    "unknown": "UNKNOWN: no certified answer",
}


def headline(cert: dict) -> str:
    """The verdict as one line (a proof or the lack of one said for ``infeasible``)."""
    verdict = str(cert.get("verdict", "?"))
    head = _HEAD.get(verdict, verdict.upper())
    if verdict == "infeasible":
        proof = cert.get("proof") or {}
        head += " (proven)" if proof.get("proven") else " (at this resolution)"
    return head


def summary_rows(cert: dict) -> dict[str, str]:
    """Label -> text, in reading order: verdict, culprits, resolution, guarantee, model,
    components, edges, timings. ``cert`` is a certificate's dict (``Certificate.to_dict()``)."""
    verdict = str(cert.get("verdict", "?"))
    proof = cert.get("proof") or None
    proven = bool(proof and proof.get("proven"))
    out: dict[str, str] = {"verdict": verdict.replace("_", " ").upper()}
    culprits = cert.get("culprits") or []
    if culprits:
        out["culprits"] = ", ".join(map(str, culprits))
    lam = cert.get("resolution")
    if lam is not None:
        lm = cert.get("lambda_max")
        out["resolution λ"] = f"{float(lam):g}" + (
            f" (guaranteed λ_max {float(lm):.3g})" if lm is not None else ""
        )
    if verdict == "infeasible":
        out["guarantee"] = (
            "proven at every resolution (a proof file can be checked by nopath verify)"
            if proven
            else "at this resolution only: a passage narrower than the lattice can be missed"
        )
    elif verdict == "feasible":
        out["guarantee"] = "the path was re-checked densely with a guaranteed clearance bound"
    elif verdict == "not_separated":
        out["guarantee"] = "none: no separating boundary at this resolution, not a proof of a path"
    else:
        out["guarantee"] = f"none ({cert.get('incomplete') or 'see the notes'})"
    out["collision model"] = "the robot's collision geometry and the obstacles as given"
    comps = cert.get("components") or []
    if comps:
        sep = sum(1 for c in comps if c.get("separating"))
        out["components"] = f"{len(comps)} traced, {sep} separating"
    if cert.get("edges") is not None:
        out["crossing edges"] = f"{int(cert['edges']):,}"
    t = cert.get("timings") or {}
    parts = [f"{k} {float(v):.1f} s" for k, v in t.items() if finite_number(v) and v >= 0.05]
    if parts:
        out["timings"] = ", ".join(parts)
    return out


def summary_html(cert: dict, title: str | None = None) -> str:
    """The summary as an HTML fragment (a headline and a table), every value escaped."""
    verdict = str(cert.get("verdict", "?"))
    name = title or cert.get("problem") or ""
    rows = "".join(
        f"<tr><td style='color:#5b6477;padding:2px 10px 2px 0'>{html.escape(k)}</td>"
        f"<td style='padding:2px 0'>{html.escape(v)}</td></tr>"
        for k, v in summary_rows(cert).items()
        if k != "verdict"
    )
    colour = {"infeasible": "#b3161b", "feasible": "#1c7a2b"}.get(verdict, "#8a5a00")
    return (
        f"<div class='nopath-summary'><div style='font-weight:600;color:{colour}'>"
        f"{html.escape(str(name))}{': ' if name else ''}{html.escape(headline(cert))}</div>"
        f"<table style='font-size:13px;border-collapse:collapse'>{rows}</table></div>"
    )
