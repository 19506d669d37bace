"""The scenario report as a browser sees it: loaded from file:// in headless chromium, images and links checked.

``check_report_in_browser(index_html)`` is shared by the report's own browser test and the scenario
suite's test, which runs it on the real report. A file:// page gives no hook for errors raised before
load, and the report has no script anyway, so what it checks is what can break: every <img> decoded
(naturalWidth > 0), every local link pointing at a file that exists, every #anchor at an element, and
nothing outside file:// referenced.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlsplit
from urllib.request import url2pathname

from tests import webdriver

LOADED = ("return document.readyState === 'complete' && "
          "Array.from(document.images).every((img) => img.complete)")

COLLECT = """
const sections = Array.from(document.querySelectorAll('section.scenario'));
const rows = Array.from(document.querySelectorAll('tr.run'));
const images = Array.from(document.images);
const links = Array.from(document.querySelectorAll('a[href]'));
const outcome = (tr) => ['passed', 'failed', 'error'].find((o) => tr.classList.contains(o)) || 'none';
return {
  title: document.title,
  sections: sections.length,
  rows: rows.length,
  run_ids: rows.map((tr) => tr.dataset.runId),
  outcomes: rows.map(outcome),
  success_rates: sections.map((s) => [s.dataset.scenario, Number(s.dataset.successRate)]),
  rate_texts: sections.map((s) => { const p = s.querySelector('p.rate'); return p ? p.textContent : ''; }),
  images: images.length,
  images_loaded: images.filter((img) => img.complete && img.naturalWidth > 0).length,
  images_broken: images.filter((img) => !(img.complete && img.naturalWidth > 0)).map((img) => img.src),
  anchors_broken: links.map((a) => a.getAttribute('href'))
    .filter((h) => h.startsWith('#') && !document.getElementById(decodeURIComponent(h.slice(1)))),
  urls: links.map((a) => a.href).concat(images.map((img) => img.src),
    Array.from(document.querySelectorAll('[src], link[href]')).map((e) => e.src || e.href)),
  scripts: document.scripts.length,
};
"""


def _local_path(url: str) -> Path:
    return Path(url2pathname(unquote(urlsplit(url).path)))


def check_report_in_browser(index_html: Path, browser: webdriver.Browser | None = None,
                            timeout_s: float = 10.0) -> dict[str, Any]:
    """Open ``index_html`` and report what the page holds and what failed to load.

    Keys: title, sections, rows, run_ids, outcomes (per row), rows_by_outcome, success_rates
    ({scenario: rate}), rate_texts, images, images_loaded, images_broken (srcs), anchors_broken,
    links_broken (file:// targets that do not exist), external (anything not file:// or #), scripts.
    """
    if browser is None:
        with webdriver.Browser() as own:
            return check_report_in_browser(index_html, own, timeout_s)
    page_url = Path(index_html).resolve().as_uri()
    browser.get(page_url)
    browser.wait_for(LOADED, timeout_s=timeout_s, what=f"{index_html} and its images loading")
    info: dict[str, Any] = browser.run(COLLECT)
    urls = sorted(set(info.pop("urls")))
    local = [u for u in urls if u.startswith("file:")]
    info["external"] = [u for u in urls if not u.startswith("file:")]
    info["links_broken"] = [u for u in local if not _local_path(u).exists()]
    info["rows_by_outcome"] = {o: info["outcomes"].count(o) for o in ("passed", "failed", "error")}
    info["success_rates"] = dict(info["success_rates"])
    return info
