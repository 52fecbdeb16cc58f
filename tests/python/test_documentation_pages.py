"""Each FMU's documentation/index.html and its figures.

- The figures packaged beside index.html are the ones its <img> elements load, byte for byte the
  committed docs/figures/ files, and `cargo fmu paper` draws those files byte for byte again.
- The page renders in a real browser (Debian's chromium, headless; tests/python/install_browser.sh
  installs it): every <img> has loaded, has its SVG's size and has drawn something other than white.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import zipfile
from html.parser import HTMLParser
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
FIGURES = REPO_ROOT / "docs" / "figures"
FMUS = ["MRDamper", "QuarterCar"]
# What each FMU's documentation shows: MRDamper its force-velocity loops (Fig. 3a, 3b), QuarterCar
# its transmissibility (Fig. 9) and a time trace of skyhook runs (Fig. 8).
SHOWN = {
    "MRDamper": ["fig3a_force_velocity.svg", "fig3b_force_velocity.svg"],
    "QuarterCar": ["fig9_transmissibility.svg", "fig8_gain.svg"],
}
# The README's plots of the default ride study, which `cargo fmu ride` draws (no FMU page shows them).
RIDE_FIGURES = ["ride_speed.svg", "ride_trade_off.svg"]

# A page beside index.html that loads it in a frame and reports, for every <img> of it, whether it
# loaded, its natural and shown size, and how many pixels of it drawn small on a canvas are not white.
CHECK_PAGE = """<!DOCTYPE html><html><body><pre id="result">pending</pre>
<iframe id="page" src="PAGE" style="width:1200px;height:800px"></iframe>
<script>
document.getElementById('page').addEventListener('load', () => {
  const doc = document.getElementById('page').contentDocument;
  const rows = [];
  for (const img of doc.querySelectorAll('img')) {
    const canvas = document.createElement('canvas');
    canvas.width = 200;
    canvas.height = 150;
    const g = canvas.getContext('2d');
    let ink = null;
    try {
      g.drawImage(img, 0, 0, canvas.width, canvas.height);
      const d = g.getImageData(0, 0, canvas.width, canvas.height).data;
      ink = 0;
      for (let k = 0; k < d.length; k += 4) {
        if (d[k + 3] > 0 && (d[k] < 200 || d[k + 1] < 200 || d[k + 2] < 200)) ink++;
      }
    } catch (e) {
      ink = String(e);
    }
    rows.push({src: img.getAttribute('src'), complete: img.complete, naturalWidth: img.naturalWidth,
               naturalHeight: img.naturalHeight, shownWidth: img.clientWidth, ink: ink});
  }
  document.getElementById('result').textContent = JSON.stringify(rows);
});
</script></body></html>
"""


class Images(HTMLParser):
    """The src of every <img>, in order."""

    def __init__(self):
        super().__init__()
        self.sources: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.sources.append(dict(attrs).get("src", ""))


def images(html: str) -> list[str]:
    parser = Images()
    parser.feed(html)
    return parser.sources


def fmu_path(name: str) -> Path:
    path = REPO_ROOT / "fmu" / f"{name}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} not found: run `cargo fmu` first", pytrace=False)
    return path


def svg_size(svg: bytes) -> tuple[int, int]:
    head = re.match(rb'<svg width="(\d+)" height="(\d+)" ', svg)
    assert head, svg[:80]
    return int(head.group(1)), int(head.group(2))


@pytest.mark.parametrize("name", FMUS)
def test_packaged_figures_are_the_committed_ones(name):
    with zipfile.ZipFile(fmu_path(name)) as fmu:
        html = fmu.read("documentation/index.html").decode()
        packaged = sorted(
            n.removeprefix("documentation/")
            for n in fmu.namelist()
            if n.startswith("documentation/") and n != "documentation/index.html"
        )
        assert images(html) == SHOWN[name]
        assert packaged == sorted(SHOWN[name])
        for figure in packaged:
            assert fmu.read(f"documentation/{figure}") == (FIGURES / figure).read_bytes(), figure


def cargo_fmu_into(tmp_path: Path, command: str) -> Path:
    """Runs `cargo fmu COMMAND` with its FMUs and results in `tmp_path` (so fmu/ and docs/figures/
    stay as they are) and returns the results folder."""
    cargo = shutil.which("cargo")
    assert cargo, "cargo not on PATH"
    results = tmp_path / "results"
    run = subprocess.run(
        [cargo, "fmu", "--host-only", "--out", str(tmp_path / "fmu"), command, "--results", str(results)],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
    )
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    return results


def test_paper_code_draws_the_committed_figures(tmp_path):
    """`cargo fmu paper` (into a scratch folder, so docs/figures/ stays as it is) draws every
    committed figure byte for byte: the pictures in the FMUs are the paper code's."""
    results = cargo_fmu_into(tmp_path, "paper")
    committed = sorted(p.name for p in FIGURES.glob("*.svg") if p.name not in RIDE_FIGURES)
    assert committed == sorted({f for shown in SHOWN.values() for f in shown})
    for figure in committed:
        drawn = (results / figure).read_bytes()
        assert drawn == (FIGURES / figure).read_bytes(), (
            f"{figure}: `cargo fmu paper` draws it differently from docs/figures/ "
            "(run `cargo fmu paper`, then `cargo fmu`, and commit docs/figures/)"
        )


def test_ride_study_draws_the_committed_ride_figures(tmp_path):
    """`cargo fmu ride` on the default study (into a scratch folder, so docs/figures/ stays as it
    is) draws the README's two ride plots byte for byte, so their numbers are today's model's."""
    results = cargo_fmu_into(tmp_path, "ride")
    assert sorted(p.name for p in FIGURES.glob("ride_*.svg")) == RIDE_FIGURES
    for figure in RIDE_FIGURES:
        assert (results / figure).read_bytes() == (FIGURES / figure).read_bytes(), (
            f"{figure}: `cargo fmu ride` draws it differently from docs/figures/ "
            "(run `cargo fmu ride`, which copies the default study's plots there, and commit them)"
        )


def chromium() -> str:
    path = shutil.which("chromium")
    if not path:
        pytest.fail("chromium not found: run tests/python/install_browser.sh (./test.sh does)", pytrace=False)
    return path


def rendered(folder: Path, page: str) -> list[dict]:
    """What the check page reports about the <img> elements of `page` in `folder`."""
    (folder / "check.html").write_text(CHECK_PAGE.replace("PAGE", page))
    flags = ["--headless", "--disable-gpu", "--allow-file-access-from-files", "--virtual-time-budget=20000"]
    if os.geteuid() == 0:
        flags.append("--no-sandbox")  # chromium refuses to run as root inside its sandbox
    run = subprocess.run(
        [chromium(), *flags, "--dump-dom", (folder / "check.html").as_uri()],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    found = re.search(r'<pre id="result">(.*?)</pre>', run.stdout, re.S)
    assert found and found.group(1) != "pending", run.stdout[-2000:]
    return json.loads(found.group(1).replace("&quot;", '"').replace("&amp;", "&"))


def test_the_check_sees_a_missing_and_a_blank_image(tmp_path):
    """The browser check itself: a missing file loads with no size, a blank SVG draws no ink."""
    (tmp_path / "blank.svg").write_text(
        '<svg width="80" height="60" xmlns="http://www.w3.org/2000/svg"><rect width="80" height="60" fill="#FFFFFF"/></svg>'
    )
    (tmp_path / "line.svg").write_text(
        '<svg width="80" height="60" xmlns="http://www.w3.org/2000/svg"><rect width="80" height="60" fill="#FFFFFF"/>'
        '<line x1="0" y1="30" x2="80" y2="30" stroke="#000000" stroke-width="8"/></svg>'
    )
    (tmp_path / "page.html").write_text('<img src="missing.svg"><img src="blank.svg"><img src="line.svg">')
    missing, blank, line = rendered(tmp_path, "page.html")
    assert missing["naturalWidth"] == 0
    assert (blank["naturalWidth"], blank["ink"]) == (80, 0)
    assert line["naturalWidth"] == 80 and line["ink"] > 0


@pytest.mark.parametrize("name", FMUS)
def test_documentation_renders_its_figures_in_chromium(name, tmp_path):
    with zipfile.ZipFile(fmu_path(name)) as fmu:
        fmu.extractall(tmp_path)
    documentation = tmp_path / "documentation"
    found = rendered(documentation, "index.html")
    assert [img["src"] for img in found] == SHOWN[name]
    for img in found:
        width, height = svg_size((documentation / img["src"]).read_bytes())
        assert img["complete"], img
        assert (img["naturalWidth"], img["naturalHeight"]) == (width, height), img
        assert 0 < img["shownWidth"] <= width, img
        # Plots on white: axes, grid, text and curves leave well over 1 % of the small copy inked.
        assert isinstance(img["ink"], int) and img["ink"] > 0.01 * 200 * 150, img
