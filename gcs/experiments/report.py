"""One self-contained HTML page from an experiment's output directory (`swarmgcs report DIR`).

The page carries everything a reader needs to judge the numbers: the tables of summary.md
(intervals and how they were computed), the figures (embedded as data: URIs, so the page is one
file), the experiment definition, the code version (package version + git commit), the CPU,
the seeds and the split they come from (a sweep not on evaluation seeds is flagged), and the
failed runs. Figures of single runs (flocking traces, search maps and tracks) are redrawn from
the kept runs' results.json with gcs.engines.figures, so the report needs no other input.
"""

from __future__ import annotations

import base64
import csv
import html
import json
import logging
import re
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from gcs.experiments.seeds import split_range

log = logging.getLogger("swarmgcs.report")

FIGURE_TITLES = {
    "comparison.png": "Comparison of the configurations (headline metrics)",
    "curves.png": "Curves over time, mean and 95 % t band across runs",
    "flocking_traces.png": "UGV tracks, UAV tracks and both, with the virtual leader "
    "(figs 6.8/6.9)",
    "flocking_metrics.png": "Flocking metrics over time",
    "search_maps.png": "Search map snapshots: p, certainty χ, digital hormone (fig 6.16)",
    "search_tracks.png": "Search tracks over the threat zones (fig 6.17)",
    "search_tracks_3d.png": "Search tracks in 3-D (fig 6.18)",
    "search_metrics.png": "Search metrics over time",
}
_CSS = """
body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:0.8em 0;font-size:0.85em}
th,td{border:1px solid #bbb;padding:0.25em 0.5em;text-align:left;vertical-align:top}
th{background:#eee} pre{background:#f6f6f6;padding:0.8em;overflow-x:auto;font-size:0.8em}
img{max-width:100%;border:1px solid #ddd} .warn{background:#fee;border:1px solid #c00;padding:0.5em}
figure{margin:1.2em 0} figcaption{font-size:0.9em;color:#444}
"""


def _esc(text: object) -> str:
    return html.escape(str(text), quote=True)


def _inline(text: str) -> str:
    """Markdown inline subset: `code` and **bold**, everything else escaped."""
    out = _esc(text)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    return re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", out)


def _cells(line: str) -> list[str]:
    body = line.strip().strip("|")
    return [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", body)]


def markdown_to_html(md: str) -> str:
    """The subset summary.md uses: headings, paragraphs, pipe tables."""
    parts: list[str] = []
    lines = md.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("#"):
            level = min(len(line) - len(line.lstrip("#")) + 1, 6)
            parts.append(f"<h{level}>{_inline(line.lstrip('#').strip())}</h{level}>")
            i += 1
        elif line.startswith("|"):
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                rows.append(_cells(lines[i]))
                i += 1
            head, body = rows[0], [r for r in rows[1:] if not all(set(c) <= {"-"} for c in r)]
            parts.append(
                "<table><tr>"
                + "".join(f"<th>{_inline(c)}</th>" for c in head)
                + "</tr>"
                + "".join(
                    "<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in r) + "</tr>" for r in body
                )
                + "</table>"
            )
        elif line.strip():
            para = []
            while i < len(lines) and lines[i].strip() and not lines[i].startswith(("#", "|")):
                para.append(lines[i])
                i += 1
            parts.append(f"<p>{_inline(' '.join(para))}</p>")
        else:
            i += 1
    return "\n".join(parts)


def data_uri(png: Path) -> str:
    """A PNG file as a data: URI."""
    return "data:image/png;base64," + base64.b64encode(png.read_bytes()).decode("ascii")


def _figure(png: Path, caption: str) -> str:
    return (
        f'<figure><img alt="{_esc(caption)}" src="{data_uri(png)}">'
        f"<figcaption>{_esc(caption)}</figcaption></figure>"
    )


def _seed_text(manifest: dict[str, Any]) -> str:
    split = manifest.get("split", "base")
    seeds = manifest.get("seeds", [])
    shown = ", ".join(str(s) for s in seeds[:12]) + (" ..." if len(seeds) > 12 else "")
    if split in ("tuning", "evaluation"):
        start, stop = split_range(split)
        where = f"the {split} split (seeds {start}-{stop - 1}, docs/evaluation.md)"
    else:
        where = f"seeds derived from base seed {manifest.get('base_seed')} (not a fixed split)"
    return f"{len(seeds)} seed(s) per configuration from {where}: {shown}"


def _run_figures(
    out_dir: Path, manifest: dict[str, Any], work: Path, problems: list[str]
) -> list[tuple[Path, str]]:
    """Single-run figures redrawn from each kept run's results.json (runs that cannot be
    redrawn are listed in problems)."""
    from gcs.config import load_scenario
    from gcs.engines.figures import write_figures
    from gcs.engines.results import read_results

    labels = {c["index"]: c["label"] for c in manifest.get("configurations", [])}
    source = Path(manifest["scenario_path"])
    if not source.is_file():  # the sweep ran elsewhere: the shipped scenario of that name
        source = Path(source.stem)
    figures: list[tuple[Path, str]] = []
    for run in manifest.get("runs", []):
        rel = run.get("results")
        if not rel or not (out_dir / rel).is_file():
            continue
        dest = work / f"c{run['config']:02d}-r{run['run']:03d}"
        try:
            doc = read_results(out_dir / rel)
            scenario = load_scenario(source, run.get("overrides", []))
            pngs = write_figures(dest, scenario, doc["summary"], doc["series"])
        except Exception as exc:  # a run this code can no longer read: say so, keep the page
            log.warning("figures of %s not drawn: %s", rel, exc)
            problems.append(f"{rel}: {type(exc).__name__}: {exc}")
            continue
        for png in pngs:
            what = FIGURE_TITLES.get(png.name, png.stem)
            label = labels.get(run["config"], "")
            figures.append((png, f"{what} — {label}, run {run['run']}, seed {run['seed']}"))
    return figures


def _failed(out_dir: Path) -> list[dict[str, str]]:
    path = out_dir / "runs.csv"
    if not path.is_file():
        return []
    with path.open(newline="", encoding="utf-8") as fh:
        return [r for r in csv.DictReader(fh) if r.get("status") != "ok"]


def _table(rows: Sequence[Sequence[object]], head: Sequence[str]) -> str:
    return (
        "<table><tr>"
        + "".join(f"<th>{_esc(h)}</th>" for h in head)
        + "</tr>"
        + "".join("<tr>" + "".join(f"<td>{_esc(c)}</td>" for c in r) + "</tr>" for r in rows)
        + "</table>"
    )


def build_report(out_dir: Path) -> str:
    """The HTML page of an experiment directory (reads, never writes, the directory)."""
    manifest_path = out_dir / "experiment.json"
    if not manifest_path.is_file():
        raise FileNotFoundError(f"{manifest_path}: not an experiment directory (run the sweep)")
    manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
    spec = manifest.get("experiment", {})
    prov = manifest.get("provenance", {})
    name = spec.get("name", out_dir.name)
    body: list[str] = [f"<h1>Experiment {_esc(name)}</h1>"]
    if spec.get("description"):
        body.append(f"<p>{_esc(spec['description'])}</p>")
    if manifest.get("split") != "evaluation":
        body.append(
            '<p class="warn">These runs are not on evaluation seeds: tuning or ad-hoc numbers, '
            "not for the README.</p>"
        )
    commit = prov.get("commit") or "unknown"
    if prov.get("dirty"):
        commit += " (uncommitted changes)"
    facts = [
        ("seeds", _seed_text(manifest)),
        ("scenario", manifest.get("scenario_path", "")),
        (
            "mission / engine",
            f"{manifest.get('mission')} / {manifest.get('engine')}"
            + (f", {manifest.get('flight')} flight" if manifest.get("mission") == "search" else ""),
        ),
        (
            "code",
            f"swarmgcs {prov.get('version', 'unknown')}, git {commit}"
            + (f" on {prov['branch']}" if prov.get("branch") else ""),
        ),
        ("CPU", f"{prov.get('cpu_model', 'unknown')}, {prov.get('cores', '?')} core(s)"),
        (
            "software",
            f"Python {prov.get('python', '?')}, numpy {prov.get('numpy', '?')}, "
            f"{prov.get('platform', '')}",
        ),
        (
            "cluster",
            f"{manifest.get('cluster', {}).get('kind')} "
            f"({manifest.get('cluster', {}).get('workers')} workers), "
            f"wall {manifest.get('wall_s', 0.0):.0f} s",
        ),
    ]
    body.append(_table(facts, ["", ""]))
    md = out_dir / "summary.md"
    if md.is_file():
        text = md.read_text(encoding="utf-8").split("\n", 1)[-1]  # its own title is ours
        body.append(markdown_to_html(text))
    body.append("<h2>Figures</h2>")
    with tempfile.TemporaryDirectory(prefix="swarmgcs-report-") as tmp:
        figures = [
            (out_dir / n, FIGURE_TITLES[n])
            for n in ("comparison.png", "curves.png")
            if (out_dir / n).is_file()
        ]
        problems: list[str] = []
        figures += _run_figures(out_dir, manifest, Path(tmp), problems)
        body.extend(_figure(p, c) for p, c in figures)
        if problems:
            body.append('<p class="warn">Figures not drawn: ' + _esc("; ".join(problems)) + "</p>")
        if not figures:
            body.append("<p>No figures (no successful run kept its results).</p>")
    failed = _failed(out_dir)
    body.append(f"<h2>Failed runs: {len(failed)}</h2>")
    if failed:
        body.append(
            _table(
                [[r["config"], r["run"], r["seed"], r["error"]] for r in failed],
                ["configuration", "run", "seed", "error"],
            )
        )
    configs = [
        [c["label"], json.dumps(c.get("values", {})), c.get("duration_s", "")]
        for c in manifest.get("configurations", [])
    ]
    body.append("<h2>Configurations</h2>")
    body.append(_table(configs, ["label", "overrides", "mission s"]))
    body.append("<h2>Experiment definition (as run)</h2>")
    body.append(f"<pre>{_esc(json.dumps(spec, indent=1))}</pre>")
    title = f"swarmgcs experiment {_esc(name)}"
    return (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{title}</title>'
        f"<style>{_CSS}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n"
    )


def write_report(out_dir: Path, path: Path | None = None) -> Path:
    """Write DIR/report.html (or path) and return where."""
    page = build_report(out_dir)
    target = path or out_dir / "report.html"
    target.write_text(page, encoding="utf-8")
    return target
