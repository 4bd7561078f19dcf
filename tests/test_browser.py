"""The HTML report (file://) and the live view (viser, over loopback) in a real headless browser.

Debian's Chromium (``apt-get install chromium chromium-driver``; ``.ci/run`` installs it), driven
by Playwright. The tests skip, saying why, only where that browser or Playwright is missing.
Checks: no console errors, a WebGL canvas that is not blank, the culprits' names in the page,
the timeline moving the drawn robot, a removal toggle hiding its obstacles, names on hover.
"""

from __future__ import annotations

import io
import os
import shutil
import time

import numpy as np
import pytest

from nopath.certificate import CertifyConfig, certify
from nopath.removal import explain
from nopath.removal.adjust import Adjustment, Bracket
from nopath.scenarios import load_scenario
from nopath.viz.report_html import write_report
from nopath.viz.scene3d import build_view

CHROMIUM = os.environ.get("NOPATH_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
ARGS = [
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]

pytestmark = pytest.mark.skipif(
    not os.path.exists(CHROMIUM),
    reason="Debian's chromium is not installed (apt-get install chromium chromium-driver; "
    ".ci/run installs it)",
)


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.float64)


@pytest.fixture(scope="module")
def answer():
    """4dof-link2: infeasible, four culprits, sufficient and insufficient removal sets."""
    sc = load_scenario("4dof-link2")
    cert = certify(sc, config=CertifyConfig(stream=True, witness_time=0))
    exp = explain(sc, certificate=cert, time=30, seed=0)
    assert exp.sufficient, "4dof-link2 has obstacles whose removal opens a path"
    # a how-much change to draw (made here: the view draws what it is given; test_adjust
    # checks the brackets themselves)
    path = np.stack([sc.start, sc.goal])
    moved = Bracket("frame_top", "move", "+y", "bracket", 0.21, 0.22, "m", path=path)
    changes = [Adjustment("frame_top", [moved], 1.0)]
    view = build_view(sc, cert, explanation=exp, text="certificate text", adjustments=changes)
    return sc, cert, exp, view


@pytest.fixture(scope="module")
def browser():
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    with sync_api.sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


def _page(browser, errors: list):
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    return page


def test_report_in_chromium(answer, browser, tmp_path):
    sc, cert, exp, view = answer
    path = write_report(tmp_path / "report.html", view)
    errors: list = []
    page = _page(browser, errors)
    # the page must need nothing from the network: every other request fails it
    requests: list = []
    page.on("request", lambda r: requests.append(r.url))
    page.goto(path.as_uri())
    page.wait_for_selector("body[data-ready='1']", timeout=30_000)
    assert [u for u in requests if not u.startswith(("file:", "data:"))] == []
    canvas = page.locator("#scene")
    first = _pixels(canvas.screenshot())
    assert first.std() > 8.0, "the 3-D canvas is blank"
    body = page.inner_text("body")
    for name in cert.culprits:
        assert name in body, f"culprit {name} not named in the page"

    # the timeline moves the robot
    page.evaluate("window.nopathReport.setFrame(80)")
    page.wait_for_timeout(300)
    moved = _pixels(canvas.screenshot())
    assert np.abs(moved - first).mean() > 0.2, "the timeline did not change the drawn robot"
    slider = page.locator("#timeline")
    slider.fill("10")  # as a user drags it: an input event
    page.wait_for_timeout(200)
    assert page.evaluate("window.nopathReport.frame()") == 10

    # a removal toggle hides its obstacles and plays its verified path
    claim = exp.sufficient[0]
    i = next(k for k, r in enumerate(view.removals) if r.removed == claim.removed)
    before = _pixels(canvas.screenshot())
    page.locator(f"#removals input[data-index='{i}']").check()
    page.wait_for_timeout(300)
    visible = page.evaluate("window.nopathReport.visibleObstacles()")
    assert not set(claim.removed) & set(visible), f"{claim.removed} still drawn"
    assert set(sc.scene.names) - set(claim.removed) <= set(visible)
    assert "removed" in page.evaluate("window.nopathReport.motion()")
    after = _pixels(canvas.screenshot())
    assert np.abs(after - before).mean() > 0.2, "hiding obstacles changed nothing on screen"

    # a change toggle draws the obstacle where the change puts it instead of where it is
    j = next(k for k, r in enumerate(view.removals) if r.status == "changed")
    page.locator(f"#removals input[data-index='{j}']").check()
    page.wait_for_timeout(300)
    visible = page.evaluate("window.nopathReport.visibleObstacles()")
    assert "frame_top" not in visible and "frame_top (moved 22 cm along +y)" in visible
    assert "changed" in page.evaluate("window.nopathReport.motion()")
    changed = _pixels(canvas.screenshot())
    assert np.abs(changed - after).mean() > 0.2, "the change changed nothing on screen"
    page.locator(f"#removals input[data-index='{j}']").uncheck()
    page.wait_for_timeout(200)
    visible = page.evaluate("window.nopathReport.visibleObstacles()")
    assert "frame_top" in visible and "frame_top (moved 22 cm along +y)" not in visible

    # hover: find a pixel on a solid, move the mouse there, read the tooltip
    page.evaluate("window.scrollTo(0, 0)")  # the toggles' clicks may have scrolled the page
    page.wait_for_timeout(100)
    box = canvas.bounding_box()
    hit = None
    for y in range(20, int(box["height"]), 25):
        for x in range(20, int(box["width"]), 25):
            name = page.evaluate(f"window.nopathReport.pick({x}, {y})")
            if name and not name.startswith("robot"):
                hit = (x, y, name)
                break
        if hit:
            break
    assert hit, "no obstacle found under any pixel"
    page.mouse.move(box["x"] + hit[0], box["y"] + hit[1])
    page.wait_for_timeout(300)
    assert page.locator("#tooltip").inner_text() == hit[2]
    assert errors == [], f"console errors: {errors}"
    page.close()


def test_live_view_in_chromium(answer, browser):
    pytest.importorskip("viser", reason="the view extra (viser) is not installed")
    from nopath.viz.live import LiveView

    sc, cert, exp, view = answer
    live = LiveView(view, port=0)
    try:
        errors: list = []
        page = _page(browser, errors)
        page.goto(live.url)
        page.get_by_text(f"nopath: {sc.name}").first.wait_for(timeout=30_000)
        page.wait_for_selector("canvas")
        time.sleep(2.0)
        first = _pixels(page.screenshot())
        assert first.std() > 8.0, "the viewer is blank"
        body = page.inner_text("body")
        for name in cert.culprits:
            assert name in body, f"culprit {name} not named in the view"
        live.set_frame(80)
        time.sleep(1.0)
        moved = _pixels(page.screenshot())
        assert np.abs(moved - first).mean() > 0.05, "the timeline did not move the robot"
        claim = exp.sufficient[0]
        label = "hide " + " + ".join(claim.removed)
        page.get_by_text(label, exact=True).first.click()  # the user's click, in the browser
        deadline = time.time() + 10
        while set(live.hidden()) != set(claim.removed) and time.time() < deadline:
            time.sleep(0.1)
        assert set(live.hidden()) == set(claim.removed) and live.shown() == []
        time.sleep(1.0)
        hidden = _pixels(page.screenshot())
        assert np.abs(hidden - moved).mean() > 0.05, "hiding obstacles changed nothing on screen"
        j = next(k for k, r in enumerate(view.removals) if r.status == "changed")
        live.set_removal(j)  # the change: frame_top drawn where the move puts it
        assert live.hidden() == ["frame_top"]
        assert live.shown() == ["frame_top (moved 22 cm along +y)"]
        assert errors == [], f"console errors: {errors}"
        page.close()
    finally:
        live.stop()
