"""Headless Chromium for the tests that open a page: its DOM after the page ran, and its console log.

CHROMIUM is None where the machine has no `chromium` (Debian: `apt-get install chromium`). The tests marked
`needs_chromium` then skip, unless HAPTICSIM_BROWSER_TESTS=required (CI sets it, having installed chromium):
then they fail, so that a run which was meant to open the pages cannot pass without opening them.
"""

import html
import json
import os
import re
import shutil
import signal
import subprocess
from pathlib import Path

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
REQUIRED = os.environ.get("HAPTICSIM_BROWSER_TESTS") == "required"
needs_chromium = pytest.mark.skipif(CHROMIUM is None and not REQUIRED,
                                    reason="no chromium on this machine (Debian: apt-get install chromium)")
TIMEOUT_S = 90.0  # s, one page load; the browser is stopped (its process group, by pid) past it

# Appended to a copy of a page, beside it (its relative links resolve as the page's): once the page has
# loaded, every <img>'s state, written into the DOM for --dump-dom to show.
_IMAGE_CHECK = """<script>
window.addEventListener("load", () => {
  const images = Array.from(document.images);
  const broken = images.filter((i) => !(i.complete && i.naturalWidth > 0)).map((i) => i.getAttribute("src"));
  const out = document.createElement("pre");
  out.id = "image-check";
  out.textContent = JSON.stringify({images: images.length, broken: broken});
  document.body.appendChild(out);
});
</script>"""


def load_page(page_path, profile) -> tuple[str, str]:
    """(the page's DOM after 5 s of virtual time, the browser's log) from headless Chromium, bounded in time.

    WebGL through SwiftShader (no GPU); the browser runs in its own process group, killed by its pid's group
    if it overruns. profile: a directory for the browser's profile (a test's tmp_path)."""
    assert CHROMIUM is not None, "HAPTICSIM_BROWSER_TESTS=required and no chromium on this machine"
    command = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader",
               "--use-angle=swiftshader", f"--user-data-dir={profile}", "--no-first-run", "--enable-logging=stderr",
               "--v=0", "--virtual-time-budget=5000", "--dump-dom", Path(page_path).resolve().as_uri()]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               start_new_session=True)
    try:
        dom, log = process.communicate(timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.communicate()
        raise
    assert process.returncode == 0, log[-2000:]
    return dom, log


def page_errors(log: str) -> list[str]:
    """The page's uncaught script errors and failed loads, from the browser's console log."""
    return [line for line in log.splitlines()
            if "CONSOLE" in line and ("Uncaught" in line or "ERR_" in line or "Failed to load" in line)]


def image_check(page_path, profile) -> dict:
    """{"images": how many <img> the page has, "broken": the src of each that did not load}, and "errors"
    (page_errors), from a copy of the page with _IMAGE_CHECK appended, beside it (removed afterwards)."""
    page_path = Path(page_path)
    probe = page_path.with_name(f".image-check-{page_path.name}")
    probe.write_text(page_path.read_text().replace("</body>", _IMAGE_CHECK + "</body>"))
    try:
        dom, log = load_page(probe, profile)
    finally:
        probe.unlink()
    found = re.search(r'<pre id="image-check">(.*?)</pre>', dom, re.S)
    assert found, "the page never finished loading"
    return {**json.loads(html.unescape(found.group(1))), "errors": page_errors(log)}
