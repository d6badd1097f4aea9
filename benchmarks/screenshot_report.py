"""Check the HTML report in headless Chromium and take a screenshot.

For a report folder written by ``trackdecay paper`` (or ``trackdecay run``) this script

1. copies the folder to a temporary place and adds a small script to the copy of
   ``index.html`` that, once the page has loaded, lists every image that did not load,
   every element wider than the viewport (tables and, on a narrow screen, figures scroll
   inside their own wrapper and are allowed to) and every link of the contents that lands
   nowhere, then dumps the DOM (``--dump-dom``) at two window widths (1280 and 420 px);
2. takes a screenshot of the full page at 1280 px and of the top at 420 px.

It exits with status 1 if an image is broken, something overflows or a link is dead. Needs
the Debian package ``chromium`` (``apt-get install -y chromium``).

Run:  .venv/bin/python benchmarks/screenshot_report.py paper-results --out /tmp/report.png
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

CHECK_JS = """
<script>
window.addEventListener('load', () => {
  const imgs = [...document.images];
  const broken = imgs.filter(i => !(i.complete && i.naturalWidth > 0))
                     .map(i => i.getAttribute('src'));
  const vw = document.documentElement.clientWidth;
  const overflow = [...document.querySelectorAll('body *')]
    .filter(e => !e.closest('.table-wrap, .figure-wrap')
                 && e.getBoundingClientRect().right > vw + 1)
    .map(e => e.tagName.toLowerCase() + (e.id ? '#' + e.id : ''));
  const out = document.createElement('pre');
  out.id = 'trackdecay-check';
  out.textContent = JSON.stringify({
    images: imgs.length, broken, overflow: overflow.slice(0, 20),
    n_overflow: overflow.length, viewport: vw,
    page_width: document.documentElement.scrollWidth,
    page_height: document.documentElement.scrollHeight,
    figures: document.querySelectorAll('figure').length,
    dead_links: [...document.querySelectorAll('nav a[href^="#"]')]
      .filter(a => !document.getElementById(a.getAttribute('href').slice(1)))
      .map(a => a.getAttribute('href')),
    img_width: Math.max(0, ...imgs.map(i => Math.round(i.getBoundingClientRect().width))),
    tables: document.querySelectorAll('table').length});
  document.body.appendChild(out);
});
</script>
"""

FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--hide-scrollbars",
    "--allow-file-access-from-files",
]


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    sys.exit("chromium not found: apt-get install -y chromium")


def run(args: list[str], profile: Path) -> str:
    cmd = [chromium(), *FLAGS, f"--user-data-dir={profile}", *args]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=120, check=False)
    return done.stdout


def check(page: Path, width: int, profile: Path) -> dict:
    dom = run(
        [f"--window-size={width},2000", "--virtual-time-budget=15000", "--dump-dom", page.as_uri()],
        profile,
    )
    found = re.search(r'<pre id="trackdecay-check">(.*?)</pre>', dom, re.S)
    if not found:
        return {"error": "the check script did not run", "width": width}
    text = found.group(1).replace("&quot;", '"').replace("&amp;", "&")
    return {"width": width, **json.loads(text)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("report", nargs="?", default="paper-results", help="report folder")
    parser.add_argument("--out", default="report_screenshot.png", help="screenshot PNG")
    args = parser.parse_args()
    source = Path(args.report).resolve()
    if not (source / "index.html").is_file():
        sys.exit(f"{source}/index.html not found")
    failed = False
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / "report"
        shutil.copytree(source, copy)
        page = copy / "index.html"
        html = page.read_text(encoding="utf-8").replace(' loading="lazy"', "")
        page.write_text(html.replace("</body>", CHECK_JS + "</body>"), encoding="utf-8")
        results = []
        for width in (1280, 420):
            profile = Path(tempfile.mkdtemp(prefix="chromium-profile-", dir=tmp))
            results.append(check(page, width, profile))
        for r in results:
            print(json.dumps(r))
            if "error" in r or r["broken"] or r["n_overflow"] or r["images"] == 0:
                failed = True
            if r.get("dead_links"):
                failed = True
        height = min(int(results[0].get("page_height", 4000)), 30000)
        out = Path(args.out).resolve()
        clean = source / "index.html"  # screenshot the real page, without the check script
        for width, h, target in (
            (1280, height, out),
            (420, 2400, out.with_name(out.stem + "_narrow.png")),
        ):
            profile = Path(tempfile.mkdtemp(prefix="chromium-profile-", dir=tmp))
            run(
                [
                    f"--window-size={width},{h}",
                    "--virtual-time-budget=15000",
                    f"--screenshot={target}",
                    clean.as_uri(),
                ],
                profile,
            )
            print(f"screenshot {width}x{h}: {target} ({'ok' if target.is_file() else 'MISSING'})")
            failed |= not target.is_file()
    print("FAILED" if failed else "OK: every image loads, nothing overflows")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
