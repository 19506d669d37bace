"""The HTML report's content: totals, success rates with their intervals, runs, pictures and links."""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit
from urllib.request import url2pathname

import pytest
from scipy.stats import binomtest

from scenarios.report import wilson_interval, write_report
from tests.scenarios.synthetic_report import make_report


@pytest.mark.parametrize(("successes", "n", "expected"), [
    (5, 10, (0.2366, 0.7634)),
    (10, 10, (0.7225, 1.0)),
    (0, 10, (0.0, 0.2775)),
    (1, 1, (0.2065, 1.0)),
    (17, 20, (0.6396, 0.9476)),
    (81, 263, (0.2553, 0.3662)),
])
def test_wilson_interval_matches_known_values(successes, n, expected):
    low, high = wilson_interval(successes, n)
    assert (low, high) == pytest.approx(expected, abs=1e-4)
    assert 0.0 <= low <= successes / n <= high <= 1.0


def test_wilson_interval_agrees_with_scipy_for_small_suites():
    for n in range(1, 31):
        for successes in range(n + 1):
            ci = binomtest(successes, n).proportion_ci(0.95, method="wilson")  # z = 1.95996 there
            assert wilson_interval(successes, n) == pytest.approx((ci.low, ci.high), abs=1e-4), (successes, n)


def test_wilson_interval_without_runs_says_nothing_is_known_and_refuses_impossible_counts():
    assert wilson_interval(0, 0) == (0.0, 1.0)
    assert wilson_interval(3, 10, z=0.0) == pytest.approx((0.3, 0.3))
    assert wilson_interval(3, 10, z=2.576)[0] < wilson_interval(3, 10)[0], "99 % is wider than 95 %"
    with pytest.raises(ValueError):
        wilson_interval(11, 10)


class Page(HTMLParser):
    """Every start tag with its attributes, and the text inside elements by tag (enough to check a page)."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str]]] = []
        self.feed(text)

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append((tag, {k: v or "" for k, v in attrs}))

    def find(self, tag: str, cls: str | None = None) -> list[dict[str, str]]:
        return [a for t, a in self.tags if t == tag and (cls is None or cls in a.get("class", "").split())]


@pytest.fixture
def report(tmp_path):
    r = make_report(tmp_path)
    return r.index, r.results, r.out, (r.inside, r.a, r.b)


def test_the_page_has_totals_sections_rates_and_run_rows(report):
    index, results, out, _ = report
    assert index == out.resolve() / "index.html"
    text = index.read_text(encoding="utf-8")
    page = Page(text)
    assert "<title>nightly scenarios</title>" in text
    assert [(a["class"], a["data-count"]) for a in page.find("span", "count")] == \
        [("count passed", "3"), ("count failed", "1"), ("count error", "1")]
    assert "wall time 21.0 s" in text

    sections = page.find("section", "scenario")
    assert [(s["data-scenario"], s["data-success-rate"]) for s in sections] == \
        [("crossing", "0.75"), ('door & "hall"', "0.0")]
    low, high = wilson_interval(3, 4)
    assert f"{100 * low:.1f} % – {100 * high:.1f} %" in text
    assert "success rate <b class=\"rate-value\">75.0 %</b> (3/4 runs passed)" in text

    rows = page.find("tr", "run")
    assert [(r["class"], r["data-run-id"]) for r in rows] == [
        ("run passed", "crossing[seed=1]"), ("run failed", "crossing[seed=2]"), ("run passed", "crossing[seed=3]"),
        ("run passed", "crossing[seed=4]"), ("run error", "door <b>&</b>")]
    row = re.search(r'<tr class="run failed".*?</tr>', text).group(0)
    cells = re.findall(r"<td[^>]*>(.*?)</td>", row)
    assert [re.sub("<[^>]+>", "", c) for c in cells] == \
        ["crossing[seed=2]", "seed=2", "failed", "20.500", "3.250", "0.100", "-", "1", "1", "2"]
    error_row = re.search(r'<tr class="run error".*?</tr>', text).group(0)
    assert re.findall(r"<td[^>]*>(.*?)</td>", error_row)[1:9] == ["-", "error", "-", "-", "-", "-", "-", "-"]


def test_failures_are_listed_and_everything_is_escaped(report):
    index, *_ = report
    text = index.read_text(encoding="utf-8")
    assert "<li>contacts: 1 &gt; 0 (box &#x27;crate&#x27;)</li><li>distance_to_goal_m: 0.9 &gt; 0.2</li>" in text
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in text
    assert "<script" not in text and "<b>&" not in text
    assert 'data-run-id="door &lt;b&gt;&amp;&lt;/b&gt;"' in text
    assert not re.search(r'(src|href)="(https?:)?//', text), "nothing is fetched from the network"
    assert "<style>" in text and "<link" not in text


def test_pictures_are_shown_from_under_the_report_folder_and_recordings_linked(report):
    index, results, out, (inside, a, b) = report
    page = Page(index.read_text(encoding="utf-8"))
    srcs = [img["src"] for img in page.find("img")]
    assert len(srcs) == 4, "the run whose picture is missing has none"
    targets = [(out / unquote(src)).resolve() for src in srcs]
    assert all(not urlsplit(src).scheme and not src.startswith("/") for src in srcs), "relative links"
    assert targets[0] == inside.resolve(), "a picture already under out_dir is shown in place"
    assert targets[1] == targets[3], "one copy of a picture shared by two runs"
    assert targets[1] != targets[2] and {t.parent for t in targets[1:]} == {out.resolve() / "pictures"}
    assert [t.read_bytes() for t in targets[1:3]] == [a.read_bytes(), b.read_bytes()]
    assert sorted(p.name for p in (out / "pictures").iterdir()) == ["shot-2.png", "shot.png"]

    hrefs = [h["href"] for h in page.find("a")]
    assert "runs/crossing-1.mcap" in hrefs, "a recording under out_dir: relative"
    outside = [h for h in hrefs if h.startswith("file://")]
    assert len(outside) == 1 and Path(url2pathname(urlsplit(outside[0]).path)) == Path(results[1].recording).resolve()
    text = index.read_text(encoding="utf-8")
    assert "never-written.png not found" in text and "gone.mcap (not found)" in text


def test_an_empty_run_list_is_still_a_page(tmp_path):
    text = write_report([], tmp_path).read_text(encoding="utf-8")
    assert "no runs" in text and 'class="scenario"' not in text
    assert not (tmp_path / "pictures").exists()


def test_a_runs_events_and_faults_are_listed_on_its_card(tmp_path):
    from scenarios.results import PASSED, RunResult

    summary = {"result": "succeeded", "events": ["t=9.07 s a person crosses (actor)"],
               "faults": {"dropped slam/pose": 30}}
    text = write_report([RunResult("s", "s", "s.yaml", {}, PASSED, summary=summary)], tmp_path).read_text("utf-8")
    events = re.search(r'<ul class="events">(.*?)</ul>', text, re.S)
    assert events is not None
    assert "t=9.07 s a person crosses (actor)" in events.group(1)
    assert "dropped slam/pose: 30 messages" in events.group(1)
    plain = write_report([RunResult("q", "q", "q.yaml", {}, PASSED, summary={"result": "succeeded"})],
                         tmp_path / "plain").read_text("utf-8")
    assert 'class="events"' not in plain
