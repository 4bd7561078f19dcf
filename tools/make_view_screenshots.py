"""Regenerate the report and live-view pictures of the README (docs/*-report.png, docs/*-view.png).

Needs Debian's chromium and Playwright (the test extra), and the view extra for the live view:

    python tools/make_view_screenshots.py
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

DOCS = Path(__file__).resolve().parent.parent / "docs"
ARGS = [
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]


def main() -> int:
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        for name in ("ur5-cabinet", "4dof-link2"):
            out = Path(tmp) / f"{name}.html"
            subprocess.run(["nopath", "report", name, "-o", str(out)], check=True)
            page = browser.new_page(viewport={"width": 1280, "height": 640})
            page.goto(out.as_uri())
            page.wait_for_selector("body[data-ready='1']")
            page.evaluate("window.nopathReport.setFrame(45)")
            page.wait_for_timeout(500)
            page.screenshot(path=str(DOCS / f"{name}-report.png"))
            page.close()
        proc = subprocess.Popen(
            ["nopath", "view", "4dof-link2", "--port", "8097", "--quiet"],
            stdout=subprocess.PIPE,
            text=True,
        )
        try:
            for line in proc.stdout:
                if "3-D view is at" in line:
                    break
            page = browser.new_page(viewport={"width": 1280, "height": 720})
            page.goto("http://127.0.0.1:8097")
            page.get_by_text("nopath: 4dof-link2").first.wait_for()
            time.sleep(3)
            page.screenshot(path=str(DOCS / "4dof-link2-view.png"))
        finally:
            proc.terminate()
        browser.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
