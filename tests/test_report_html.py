"""report.html in a headless browser (Debian's chromium): every image loads, every link and anchor
resolves, equations are typeset, nothing is fetched from the network; a page with a broken image and a
broken anchor fails the same check (the negative control). The pages are small fakes and the real
docs pages the report links (reproduction, benchmarks with its real summary script), not the full run."""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import subprocess
from pathlib import Path
from urllib.parse import unquote

import pytest

from abs_cosim.apps import report

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# a developer without chromium skips; CI (CI=true), whose .ci/run installs it, must not skip silently
needs_chromium = pytest.mark.skipif(CHROMIUM is None and os.environ.get("CI") != "true",
                                    reason="needs Debian's chromium (.ci/run installs it)")

# a 1x1 PNG
PNG = base64.b64decode("iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg==")

# marks what is broken: images that did not load (naturalWidth 0), #anchors with no element of that id;
# lists the relative links for the caller to look for on disk (the page cannot read file:// itself)
CHECK = """<script>
window.addEventListener("load", () => {
  const bad = [], files = [];
  for (const img of document.images)
    if (!img.complete || img.naturalWidth === 0) bad.push("image " + img.getAttribute("src").slice(0, 80));
  for (const a of document.querySelectorAll("a[href]")) {
    const href = a.getAttribute("href");
    if (href.startsWith("#")) {
      if (!document.getElementById(decodeURIComponent(href.slice(1)))) bad.push("anchor " + href);
    } else if (!/^[a-z][a-z0-9+.-]*:/i.test(href)) files.push(href);
  }
  const out = document.createElement("pre");
  out.id = "browser-check";
  out.textContent = JSON.stringify({bad, files, images: document.images.length,
                                    links: document.querySelectorAll("a[href]").length});
  document.body.appendChild(out);
});
</script>"""


def browser_check(page: Path, tmp: Path) -> dict:
    """Open ``page`` in headless chromium; {"bad": [what is broken], "images": n, "links": n}."""
    probe = page.with_name(f".check-{page.name}")   # beside it: relative paths resolve as for the page
    probe.write_text(page.read_text().replace("</body>", CHECK + "\n</body>"))
    try:
        done = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                               "--no-first-run", "--disable-background-networking", "--disable-component-update",
                               "--disable-sync", f"--user-data-dir={tmp / 'chromium-profile'}", "--dump-dom",
                               probe.resolve().as_uri()], capture_output=True, text=True, timeout=120)
    finally:
        probe.unlink()
    found = re.search(r'<pre id="browser-check">(.*?)</pre>', done.stdout, re.S)
    assert found, f"the check did not run in chromium (status {done.returncode}): {done.stderr[-800:]}"
    result = json.loads(found[1].replace("&quot;", '"').replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&"))
    result["bad"] += [f"file {f}" for f in result.pop("files")
                      if not (page.parent / unquote(f.split("#")[0])).exists()]
    return result


GENERATOR = '''
import argparse, base64
from pathlib import Path
p = argparse.ArgumentParser(); p.add_argument("--docs", type=Path); p.add_argument("--cases", default="10")
a = p.parse_args()
page = a.docs / "fake.md"
text = page.read_text()
head, rest = text.split("<!-- t:begin -->")
text = head + "<!-- t:begin -->\\nMeasured today.\\n\\n| cases | result |\\n|---|---|\\n| " + a.cases + " | 0.5 |\\n\\n" + \
    "![plot](figures/fake.png)\\n<!-- t:end -->" + rest.split("<!-- t:end -->")[1]
page.write_text(text)
(a.docs / "figures" / "fake.png").write_bytes(base64.b64decode("''' + base64.b64encode(PNG).decode() + '''"))
'''

PAGE = """# Fake page

The slip is $\\lambda = (v - R\\omega)/v$ and the force

$$F_x = \\mu(\\lambda) F_z$$

Fixed claim: 97 % efficiency (goal met). See [the detail](#detail), [the other page](other.md) and
[its part](other.md#a-part).

<!-- t:begin -->
<!-- t:end -->

## Detail

```
# not a heading: 12 %
```

![made elsewhere](figures/other.png)
"""


@pytest.fixture
def fake_clone(fake_report_repo):
    return fake_report_repo({
        "studies/fake.py": GENERATOR,
        "docs/fake.md": PAGE,
        "docs/other.md": "# Other page\n\nIt has 3 numbers.\n\n## A part\n\nText.\n",
        "docs/figures/other.png": PNG,
    }, (report.Part("fake", "A fake part", "fake.md", [("studies/fake.py", ["--cases", "1000"], ["--cases", "200"])]),),
        names=("fake",))


def test_the_report_html_is_self_contained_with_equations(fake_clone, tmp_path):
    out = tmp_path / "report"
    report.make_report(out, echo=None)
    html = (out / "report.html").read_text()
    assert html.count('<img class="eq') == 2                # inline and display equation, typeset
    assert "$" not in html.split("<body>", 1)[1].split("<pre>")[0].replace("data:", "")
    assert not re.search(r'(?:src|href)="(?:https?:)?//', html)          # nothing fetched from the network
    assert 'src="pages/' not in html and html.count("data:image/png;base64,") == 2   # figures embedded
    assert 'id="detail"' in html and 'id="other-page"' in html and 'id="a-part"' in html


@needs_chromium
def test_the_report_html_passes_the_browser_check(fake_clone, tmp_path):
    out = tmp_path / "report"
    report.make_report(out, quick=True, echo=None)
    result = browser_check(out / "report.html", tmp_path)
    assert result["bad"] == []
    assert result["images"] == 4 and result["links"] >= 5     # 2 figures, 2 equations; contents, in-page, pages


@needs_chromium
def test_the_browser_check_finds_a_broken_image_and_anchor(tmp_path):
    (tmp_path / "ok.png").write_bytes(PNG)
    page = tmp_path / "broken.html"
    page.write_text('<html><body><h2 id="here">Here</h2><img src="ok.png"><img src="missing.png">'
                    '<a href="#here">ok</a><a href="#nowhere">broken</a><a href="gone.md">gone</a></body></html>')
    result = browser_check(page, tmp_path)
    assert sorted(result["bad"]) == ["anchor #nowhere", "file gone.md", "image missing.png"]


@needs_chromium
def test_the_report_of_real_pages_has_no_broken_link(tmp_path, monkeypatch):
    """The docs pages as they are (reproduction links tires.md and open-loop.md, which no part of this
    report regenerates) and benchmarks.md with its real summary script: every link resolves."""
    monkeypatch.setattr(report, "PARTS", (
        report.Part("reproduction", "The thesis's closed-loop results reproduced", "reproduction.md", []),
        report.Part("benchmarks", "Benchmarks", "benchmarks.md", [("benchmarks/summary.py", [], [])]),
    ))
    out = tmp_path / "report"
    path, results = report.make_report(out, echo=None)
    assert [r.ok for r in results] == [True, True], [r.why for r in results]
    text = path.read_text()
    assert not re.search(r"\]\([\w.-]+\.md", text)            # every page link goes to a section here
    assert "docs/tires.md as it is" in text
    assert "docs/open-loop.md as it is" in text
    html = (out / "report.html").read_text()
    for anchor in re.findall(r"\]\(#([^)]+)\)", text):
        assert f'id="{anchor}"' in html, anchor
    result = browser_check(out / "report.html", tmp_path)
    assert result["bad"] == [] and result["images"] >= 3
