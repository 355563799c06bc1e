"""The HTML report in a real browser: headless Chromium (Debian's chromium)
renders vibrobed-report's index.html, every <img> loads (naturalWidth > 0 once
the page's load event has fired), and a screenshot shows a drawn page.
A copy of the report with one figure removed must be caught (the check can fail).
Each Chromium run is bounded (timeout and --virtual-time-budget)."""

from __future__ import annotations

import html as html_lib
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

CHROMIUM_TIMEOUT = 120  # seconds per run

# Appended to a copy of the report: after load, the state of every image.
PROBE = """
<script>
window.addEventListener("load", function () {
  var out = [];
  document.querySelectorAll("img").forEach(function (img) {
    out.push(img.getAttribute("src") + "=" + (img.complete ? img.naturalWidth + "x" + img.naturalHeight : "0x0"));
  });
  var pre = document.createElement("pre");
  pre.id = "image-check";
  pre.textContent = "IMAGES " + out.join(" ") + " END";
  document.body.appendChild(pre);
});
</script>
"""


@pytest.fixture(scope="module")
def chromium() -> str:
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if not path:
        pytest.fail("chromium not found (Debian: chromium; tools/install_deps.sh installs it)", pytrace=False)
    return path


def run_chromium(chromium: str, profile: Path, *args) -> subprocess.CompletedProcess:
    cmd = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-dev-shm-usage",
           "--disable-extensions", f"--user-data-dir={profile}", "--virtual-time-budget=10000", *map(str, args)]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=CHROMIUM_TIMEOUT)
    assert p.returncode == 0, f"chromium exited {p.returncode}:\n{p.stderr[-3000:]}"
    return p


def image_states(chromium: str, report_dir: Path, profile: Path) -> dict[str, tuple[int, int]]:
    page = report_dir / "browser_check.html"
    page.write_text((report_dir / "index.html").read_text(encoding="utf-8") + PROBE, encoding="utf-8")
    dom = run_chromium(chromium, profile, "--dump-dom", page.as_uri()).stdout
    m = re.search(r'<pre id="image-check">IMAGES (.*?) END</pre>', dom)
    assert m, f"the page did not finish loading in the browser:\n{dom[-2000:]}"
    states = {}
    for item in html_lib.unescape(m.group(1)).split():
        src, size = item.rsplit("=", 1)
        w, h = size.split("x")
        states[src] = (int(w), int(h))
    return states


@pytest.fixture(scope="module")
def report_dir(described) -> Path:
    d = described("report", "campaign")
    assert d["errors"] == []
    return Path(d["html"]).parent


def test_every_image_of_the_report_loads(chromium, report_dir, tmp_path):
    states = image_states(chromium, report_dir, tmp_path / "profile")
    srcs = re.findall(r"<img src='([^']+)'", (report_dir / "index.html").read_text())
    assert srcs and sorted(states) == sorted(srcs)
    broken = {s: wh for s, wh in states.items() if wh[0] == 0 or wh[1] == 0}
    assert not broken, f"images that did not load: {broken}"
    assert states["delta_z.png"][0] > 300  # the figure's real size, not a placeholder


def test_a_missing_image_is_caught(chromium, report_dir, tmp_path):
    copy = tmp_path / "broken"
    shutil.copytree(report_dir, copy)
    (copy / "flow_dc18.png").unlink()
    states = image_states(chromium, copy, tmp_path / "profile")
    assert states["flow_dc18.png"] == (0, 0) and states["delta_z.png"][0] > 0


def test_report_renders(chromium, report_dir, tmp_path):
    from matplotlib.image import imread

    shot = tmp_path / "page.png"
    run_chromium(chromium, tmp_path / "profile", f"--screenshot={shot}", "--window-size=1200,1600",
                 "--hide-scrollbars", (report_dir / "index.html").as_uri())
    assert shot.is_file() and shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    pixels = imread(str(shot))
    assert pixels.shape[:2] == (1600, 1200)
    grey = pixels[..., :3].mean(axis=2)
    # A drawn page: text and figures, not a blank (white) or error page.
    assert (grey < 0.5).mean() > 0.002 and np.unique(np.round(grey, 2)).size > 20
    dom = run_chromium(chromium, tmp_path / "profile", "--dump-dom", (report_dir / "index.html").as_uri()).stdout
    assert "<h1>vibrobed campaign 'toolstest'</h1>" in dom and "Aggregates per grid point" in dom
