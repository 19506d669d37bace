"""The scenario report in a real headless chromium: it loads from file://, its pictures show, its links hold."""

from __future__ import annotations

import pytest

from scenarios.report import wilson_interval
from tests import webdriver
from tests.scenarios.report_browser import check_report_in_browser
from tests.scenarios.synthetic_report import TITLE, make_report

pytestmark = pytest.mark.skipif(webdriver.missing() is not None, reason=str(webdriver.missing()))


@pytest.fixture(scope="module")
def browser():
    with webdriver.Browser() as b:
        yield b


def test_the_report_loads_with_every_picture_and_link_and_the_right_content(browser, tmp_path):
    report = make_report(tmp_path)
    info = check_report_in_browser(report.index, browser)

    assert info["title"] == TITLE
    assert info["sections"] == 2
    assert info["rows"] == 5 and info["run_ids"] == [r.run_id for r in report.results]
    assert info["rows_by_outcome"] == {"passed": 3, "failed": 1, "error": 1}
    assert info["success_rates"] == {"crossing": 0.75, 'door & "hall"': 0.0}
    low, high = wilson_interval(3, 4)
    assert info["rate_texts"][0] == (f"success rate 75.0 % (3/4 runs passed), 95 % Wilson interval "
                                     f"{100 * low:.1f} % – {100 * high:.1f} %")
    assert info["rate_texts"][1].startswith("success rate 0.0 % (0/1 runs passed)")
    assert (info["images"], info["images_loaded"], info["images_broken"]) == (4, 4, [])
    assert info["anchors_broken"] == [] and info["links_broken"] == [] and info["external"] == []
    assert info["scripts"] == 0

    # The inline style is applied: a failed run's outcome is drawn red, a passed one's green.
    colour = "return getComputedStyle(document.querySelector(`tr.run.${arguments[0]} td.outcome`)).color"
    assert browser.run(colour, "failed") == "rgb(207, 34, 46)"
    assert browser.run(colour, "passed") == "rgb(26, 127, 55)"
    # A picture is drawn at its own size (8 x 12 pixels), not as a broken-image icon.
    assert browser.run("return [document.images[0].naturalWidth, document.images[0].naturalHeight]") == [12, 8]


def test_a_picture_gone_after_writing_is_reported_broken(browser, tmp_path):
    report = make_report(tmp_path)
    copied = report.out / "pictures" / "shot-2.png"
    copied.unlink()
    info = check_report_in_browser(report.index, browser)
    assert info["images_loaded"] == 3
    assert [src.rsplit("/", 1)[-1] for src in info["images_broken"]] == ["shot-2.png"]
    assert [u.rsplit("/", 1)[-1] for u in info["links_broken"]] == ["shot-2.png"], "the picture's link too"


def test_the_helper_opens_its_own_browser_when_given_none(tmp_path):
    info = check_report_in_browser(make_report(tmp_path).index)
    assert info["rows"] == 5 and info["images_broken"] == []
