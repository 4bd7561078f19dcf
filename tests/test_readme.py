"""The README's code blocks, run as written (a doc test).

* Every ``nopath ...`` command of a ``bash`` block, and every ``$ nopath ...`` line of an output
  block, is parsed by the real argument parser: a renamed or removed option fails here.
* The cheap ones (small built-ins, files the README makes) run for real, in a scratch folder, with
  the exit status the README documents; an output block's first line must be what the command
  prints first.
* The ``python`` blocks run (the API tour); ``yaml`` scenario blocks use only known fields;
  the ``jsonl`` block is the batch example's query file, and the batch command runs on it.
* Files a command names (``benchmarks/...``, ``tests/data/...``) exist.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shlex
from pathlib import Path

import pytest
import yaml

from nopath.cli.main import EXIT_CODES, _build_parser, main
from nopath.scenarios.files import _TOP_FIELDS

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: Commands the doc test runs for real: small scenes, seconds each.
CHEAP = {"planar-2dof", "4dof-link2", "scara-small", "shoulder-joint"}
#: Sub-commands never run here (minutes of work, a server, or a download).
NEVER_RUN = {"view", "bench", "mbm", "report"}


def _blocks() -> list[tuple[str, str, int]]:
    """(language, text, line) of every fenced block of the README."""
    out, lang, buf, start = [], None, [], 0
    for i, line in enumerate(README.read_text().splitlines(), 1):
        m = re.match(r"^```(\w*)\s*$", line)
        if m and lang is None:
            lang, buf, start = m.group(1) or "text", [], i
        elif line.startswith("```") and lang is not None:
            out.append((lang, "\n".join(buf), start))
            lang = None
        elif lang is not None:
            buf.append(line)
    return out


def _commands(text: str) -> list[str]:
    """The shell commands of a block: continuation lines joined, comments and prompts dropped,
    ``a && b`` split."""
    joined = re.sub(r"\\\n\s*", " ", text)
    cmds = []
    for line in joined.splitlines():
        line = line.strip()
        if line.startswith("$ "):
            line = line[2:]
        line = re.split(r"\s+#", line, maxsplit=1)[0].strip()
        cmds += [c.strip() for c in line.split("&&") if c.strip()]
    return cmds


def _nopath_argv(cmd: str) -> list[str] | None:
    words = shlex.split(cmd)
    return words[1:] if words and words[0] == "nopath" else None


def _usage_block(text: str) -> bool:
    return "SCENARIO [" in text or "TARGET -o FILE [" in text


BASH = [(t, n) for lang, t, n in _blocks() if lang == "bash"]
OUTPUT = [(t, n) for lang, t, n in _blocks() if lang == "text" and t.lstrip().startswith("$ ")]


def test_the_readme_has_the_blocks_this_test_reads():
    langs = [lang for lang, _, _ in _blocks()]
    assert langs.count("bash") >= 8 and "python" in langs and "jsonl" in langs
    assert OUTPUT, "no '$ nopath' output block"


@pytest.mark.parametrize(("text", "line"), BASH + OUTPUT, ids=lambda v: str(v)[:40])
def test_every_nopath_command_parses(text, line):
    parser = _build_parser()
    for cmd in _commands(text):
        argv = _nopath_argv(cmd)
        if argv is None:
            words = shlex.split(cmd)
            if words[:1] == ["python"] and len(words) > 1 and words[1].endswith(".py"):
                assert (ROOT / words[1]).is_file(), f"README line {line}: {words[1]} missing"
            continue
        with contextlib.redirect_stderr(io.StringIO()) as err:
            try:
                parser.parse_args(argv)
            except SystemExit as exc:
                pytest.fail(f"README line {line}: {cmd!r} does not parse: {err.getvalue()}")
                raise exc
        for word in argv:
            if word.startswith(("tests/", "benchmarks/", "examples/")):
                assert (ROOT / word).exists(), f"README line {line}: {word} missing"


def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(argv)
    return rc, out.getvalue(), err.getvalue()


def _cheap(argv: list[str]) -> bool:
    if not argv or argv[0] in NEVER_RUN or "--how-much" in argv:
        return False
    if "--dask" in argv or "--workers" in argv:  # a cluster: parsed, not run
        return False
    if argv[0] == "verify":
        return True
    return len(argv) > 1 and argv[1] in CHEAP


@pytest.fixture()
def scratch(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for lang, text, _ in _blocks():
        if lang == "jsonl":
            (tmp_path / "queries.jsonl").write_text(text + "\n")
    return tmp_path


def test_output_blocks_print_what_they_say(scratch):
    for text, line in OUTPUT:
        lines = text.splitlines()
        for k, row in enumerate(lines):
            if not row.startswith("$ "):
                continue
            argv = _nopath_argv(_commands(row)[0])
            if not _cheap(argv):
                continue
            expected = lines[k + 1].strip() if k + 1 < len(lines) else ""
            rc, out, err = _run(argv)
            first = out.splitlines()[0] if out else ""
            assert rc in (0, *EXIT_CODES.values()), (line, argv, err)
            assert first == expected, f"README line {line}: {argv} printed {first!r}"


def test_bash_blocks_run(scratch):
    ran = 0
    for text, line in BASH:
        for cmd in _commands(text):
            argv = _nopath_argv(cmd)
            if argv is None or not _cheap(argv):
                continue
            rc, out, err = _run(argv)
            assert "Traceback" not in err, (line, cmd, err)
            if argv[0] == "certify":
                verdict = out.split(": ", 2)[1].split(":")[0].split(",")[0].lower()
                assert rc == EXIT_CODES[verdict.replace(" ", "_")], (line, cmd, out[:300])
            else:
                assert rc == 0, (line, cmd, err[-2000:])
            ran += 1
    assert ran >= 2  # the quick start's certify and the batch example at least


def test_python_blocks_run(scratch):
    for lang, text, line in _blocks():
        if lang != "python":
            continue
        code = compile(text, f"README.md:{line}", "exec")
        exec(code, {"__name__": "readme"})  # the README's own code, as written


def test_yaml_scenario_blocks_use_known_fields():
    for lang, text, line in _blocks():
        if lang != "yaml":
            continue
        data = yaml.safe_load(text)
        assert isinstance(data, dict), f"README line {line}"
        unknown = set(data) - set(_TOP_FIELDS)
        assert not unknown, f"README line {line}: unknown scenario field(s) {unknown}"


def test_readme_batch_example_answers_every_line(scratch):
    rc, _out, err = _run(["batch", "4dof-link2", "queries.jsonl", "-o", "results.jsonl"])
    assert rc == 0, err
    lines = (scratch / "results.jsonl").read_text().splitlines()
    n = len((scratch / "queries.jsonl").read_text().splitlines())
    assert len(lines) == n and os.path.getsize(scratch / "results.jsonl") > 0
