"""Scenario runs as one HTML page: totals, each scenario's success rate, its runs, their pictures.

The page is a single self-contained file (inline CSS, no script, nothing fetched from the network)
so it opens from a CI artifact or a copied folder as it is. Pictures made elsewhere are copied under
``out_dir/pictures/`` and linked relatively, so the folder can be moved; recordings, which are large,
are linked where they are (relatively when under ``out_dir``, else by their absolute path).

A scenario's success rate is over its variations, so it is a sample: the page gives the 95 % Wilson
score interval beside it, which stays inside [0, 1] and is honest for the few runs (and the 0 % or
100 % rates) a scenario usually has, unlike the normal approximation.
"""

from __future__ import annotations

import math
import os
import shutil
from datetime import datetime
from html import escape
from pathlib import Path
from urllib.parse import quote

from scenarios.figures import KEY_FIGURES, MISSING, figure, variation_text
from scenarios.results import ERROR, FAILED, PASSED, RunResult

OUTCOMES = (PASSED, FAILED, ERROR)
# (summary key, column heading) of the runs table, after run, variation and outcome.
TABLE_FIGURES = (("sim_time_s", "sim time (s)"), ("path_length_m", "path (m)"), ("distance_to_goal_m", "to goal (m)"),
                 ("min_clearance_m", "min clearance (m)"), ("contacts", "contacts"), ("replans", "replans"))

CSS = """
body { font: 14px/1.4 system-ui, sans-serif; margin: 1.5em; color: #222; }
h1 { margin: 0 0 .3em; } h2 { margin: 1.6em 0 .2em; } h3 { margin: 0 0 .4em; font-size: 1em; }
.totals span { margin-right: 1.2em; } .muted { color: #666; }
table { border-collapse: collapse; margin: .5em 0; }
th, td { border: 1px solid #ccc; padding: .2em .5em; text-align: left; vertical-align: top; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.passed .outcome, .count.passed { color: #1a7f37; } .failed .outcome, .count.failed { color: #cf222e; }
.error .outcome, .count.error { color: #9a6700; }
tr.failed, tr.error { background: #fff5f5; } .outcome { font-weight: 600; }
.cards { display: flex; flex-wrap: wrap; gap: 1em; }
.card { border: 1px solid #ccc; border-radius: 6px; padding: .6em; max-width: 440px; }
.card img { max-width: 420px; height: auto; display: block; margin: .3em 0; border: 1px solid #eee; }
.card ul.failures { color: #cf222e; padding-left: 1.2em; margin: .3em 0; }
.card dl { display: grid; grid-template-columns: auto auto; gap: 0 1em; margin: .3em 0; }
.card dt { color: #666; } .card dd { margin: 0; }
"""


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval of a success rate ``successes / n``; (0, 1) when there are no runs."""
    if n <= 0:
        return 0.0, 1.0
    if not 0 <= successes <= n:
        raise ValueError(f"{successes} successes out of {n} runs")
    p = successes / n
    z2 = z * z
    denominator = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denominator
    half = z * math.sqrt(p * (1.0 - p) / n + z2 / (4 * n * n)) / denominator
    return max(0.0, centre - half), min(1.0, centre + half)


def _outcome(result: RunResult) -> str:
    return result.outcome if result.outcome in OUTCOMES else ERROR


def _percent(x: float) -> str:
    return f"{100.0 * x:.1f} %"


def _under(path: Path, folder: Path) -> bool:
    return path.is_relative_to(folder)


def _href(path: Path, out_dir: Path) -> str:
    """A link to ``path`` from out_dir/index.html: relative when under out_dir, else a file:// URL."""
    if _under(path, out_dir):
        return quote(Path(os.path.relpath(path, out_dir)).as_posix())
    return path.as_uri()


class _Pictures:
    """Where each run's picture is shown from: in place when under out_dir, else a copy in pictures/."""

    def __init__(self, out_dir: Path, results: list[RunResult]) -> None:
        self.out_dir = out_dir
        self.folder = out_dir / "pictures"
        self.copies: dict[Path, Path] = {}
        # Pictures already under out_dir keep their names: a copy must not overwrite one of them.
        self.taken = {p for p in self._sources(results) if _under(p, out_dir)}

    @staticmethod
    def _sources(results: list[RunResult]) -> list[Path]:
        return [Path(r.picture).resolve() for r in results if r.picture and Path(r.picture).is_file()]

    def href(self, picture: str | None) -> str | None:
        """The relative link to show ``picture`` by, None when there is no such file."""
        if not picture or not Path(picture).is_file():
            return None
        source = Path(picture).resolve()
        if _under(source, self.out_dir):
            return _href(source, self.out_dir)
        if source not in self.copies:
            self.copies[source] = self._copy(source)
        return _href(self.copies[source], self.out_dir)

    def _copy(self, source: Path) -> Path:
        self.folder.mkdir(parents=True, exist_ok=True)
        target, n = self.folder / source.name, 1
        while target in self.taken:
            n += 1
            target = self.folder / f"{source.stem}-{n}{source.suffix}"
        self.taken.add(target)
        shutil.copyfile(source, target)
        return target


def _file_link(path: str | None, out_dir: Path) -> str:
    if not path:
        return MISSING
    p = Path(path).resolve()
    if not p.exists():
        return f'<span class="muted">{escape(path)} (not found)</span>'
    return f'<a href="{escape(_href(p, out_dir))}">{escape(p.name)}</a>'


def _row(result: RunResult, anchor: str) -> str:
    outcome = _outcome(result)
    cells = [f"<td>{escape(result.run_id)}</td>", f"<td>{escape(variation_text(result.variation))}</td>",
             f'<td class="outcome">{escape(outcome)}</td>']
    cells += [f'<td class="num">{escape(figure(result.summary, key))}</td>' for key, _ in TABLE_FIGURES]
    n = len(result.failures)
    cells.append(f'<td class="num failures"><a href="#{anchor}">{n}</a></td>' if n else '<td class="num">0</td>')
    return (f'<tr class="run {outcome}" data-run-id="{escape(result.run_id)}">' + "".join(cells) + "</tr>")


def _card(result: RunResult, anchor: str, pictures: _Pictures, out_dir: Path) -> str:
    outcome = _outcome(result)
    parts = [f'<article class="card {outcome}" id="{anchor}" data-run-id="{escape(result.run_id)}">',
             f'<h3>{escape(result.run_id)} <span class="outcome">{escape(outcome)}</span></h3>']
    href = pictures.href(result.picture)
    if href is not None:
        parts.append(f'<a href="{escape(href)}"><img src="{escape(href)}" alt="{escape(result.run_id)}"></a>')
    elif result.picture:
        parts.append(f'<p class="muted">picture {escape(result.picture)} not found</p>')
    if result.failures:
        parts.append('<ul class="failures">' + "".join(f"<li>{escape(f)}</li>" for f in result.failures) + "</ul>")
    events = result.summary.get("events") or []  # what the scenario's events did, and when
    faults = result.summary.get("faults") or {}
    if events or faults:
        lines = [str(e) for e in events] + [f"{what}: {count} messages" for what, count in faults.items()]
        parts.append('<ul class="events">' + "".join(f"<li>{escape(line)}</li>" for line in lines) + "</ul>")
    facts = [(label, escape(figure(result.summary, key))) for key, label in KEY_FIGURES]
    facts += [("run wall time (s)", f"{result.wall_s:.2f}"), ("worker", escape(result.worker or MISSING)),
              ("recording", _file_link(result.recording, out_dir))]
    parts.append("<dl>" + "".join(f"<dt>{escape(label)}</dt><dd>{value}</dd>" for label, value in facts) + "</dl>")
    parts.append("</article>")
    return "\n".join(parts)


def _rate_text(successes: int, n: int) -> str:
    low, high = wilson_interval(successes, n)
    return (f'success rate <b class="rate-value">{_percent(successes / n)}</b> ({successes}/{n} runs passed), '
            f'95 % Wilson interval <span class="interval">{_percent(low)} – {_percent(high)}</span>')


def _section(index: int, scenario: str, runs: list[tuple[int, RunResult]], pictures: _Pictures,
             out_dir: Path) -> str:
    successes = sum(r.passed for _, r in runs)
    rate = successes / len(runs)
    files = sorted({r.file for _, r in runs if r.file})
    heads = ["run", "variation", "outcome"] + [label for _, label in TABLE_FIGURES] + ["failures"]
    parts = [f'<section class="scenario" id="scenario-{index}" data-scenario="{escape(scenario)}" '
             f'data-success-rate="{round(rate, 4)}">',
             f"<h2>{escape(scenario)}</h2>",
             f'<p class="muted">{escape(", ".join(files))}</p>' if files else "",
             f'<p class="rate">{_rate_text(successes, len(runs))}</p>',
             '<table class="runs"><thead><tr>' + "".join(f"<th>{escape(h)}</th>" for h in heads) + "</tr></thead>",
             "<tbody>", *(_row(r, f"run-{i}") for i, r in runs), "</tbody></table>",
             '<div class="cards">', *(_card(r, f"run-{i}", pictures, out_dir) for i, r in runs), "</div>",
             "</section>"]
    return "\n".join(p for p in parts if p)


def _overview(groups: dict[str, list[tuple[int, RunResult]]]) -> str:
    rows = []
    for index, (scenario, runs) in enumerate(groups.items()):
        successes = sum(r.passed for _, r in runs)
        low, high = wilson_interval(successes, len(runs))
        rows.append(f'<tr><td><a href="#scenario-{index}">{escape(scenario)}</a></td><td class="num">{len(runs)}</td>'
                    f'<td class="num">{_percent(successes / len(runs))}</td>'
                    f'<td class="num">{_percent(low)} – {_percent(high)}</td></tr>')
    return ('<table class="overview"><thead><tr><th>scenario</th><th>runs</th><th>success rate</th>'
            "<th>95 % interval</th></tr></thead><tbody>" + "".join(rows) + "</tbody></table>")


def write_report(results: list[RunResult], out_dir: str | Path, total_wall_s: float | None = None,
                 title: str = "sk8o scenario report") -> Path:
    """Write ``out_dir/index.html`` (and ``out_dir/pictures/``) for ``results``; returns the page's path.

    ``total_wall_s`` is the suite's elapsed time (parallel runs overlap); without it, the runs' sum.
    Scenarios and runs keep the order they first appear in.
    """
    out = Path(out_dir).resolve()
    out.mkdir(parents=True, exist_ok=True)
    groups: dict[str, list[tuple[int, RunResult]]] = {}
    for i, result in enumerate(results):
        groups.setdefault(result.scenario, []).append((i, result))
    pictures = _Pictures(out, results)
    counts = {o: sum(_outcome(r) == o for r in results) for o in OUTCOMES}
    wall = sum(r.wall_s for r in results) if total_wall_s is None else total_wall_s
    totals = "".join(f'<span class="count {o}" data-count="{counts[o]}">{counts[o]} {o}</span>' for o in OUTCOMES)
    stamp = datetime.now().astimezone().isoformat(timespec="seconds")
    page = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{escape(title)}</title>", f"<style>{CSS}</style></head><body>",
        f"<header><h1>{escape(title)}</h1>",
        f'<p class="totals"><span>{len(results)} runs</span>{totals}<span class="wall">wall time {wall:.1f} s</span>'
        f'<span class="muted">written {escape(stamp)}</span></p>',
        _overview(groups) if groups else '<p class="muted">no runs</p>', "</header><main>",
        *(_section(i, name, runs, pictures, out) for i, (name, runs) in enumerate(groups.items())),
        "</main></body></html>",
    ]
    index = out / "index.html"
    index.write_text("\n".join(page) + "\n", encoding="utf-8")
    return index
