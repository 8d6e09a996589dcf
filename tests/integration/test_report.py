"""`swarmgcs report DIR` on tiny real experiments: one self-contained HTML page that parses,
embeds every figure as a PNG data: URI, and names the seeds, their split, the code version
and the CPU. A flocking sweep (2 controllers x 2 evaluation seeds, 6 s missions) and a search
sweep (2 seeds, 2-minute missions with map snapshots) on a LocalCluster of 2 workers."""

from __future__ import annotations

import base64
import json
from html.parser import HTMLParser
from pathlib import Path

import pytest

from gcs.apps.cli import main
from gcs.experiments.provenance import cpu_model

PNG = b"\x89PNG\r\n\x1a\n"

FLOCKING = """
name = "tiny_flocking"
scenario = "heterogeneous"
seeds = "evaluation"
runs = 2
keep_results = "all"
baseline = { controller = "gradient" }
[overrides]
duration_s = 6.0
"uav.randomize.paper_seed" = 0
[[factors.controller]]
name = "gradient"
set = { "flocking.optimizer" = "gradient" }
[[factors.controller]]
name = "apf"
set = { "flocking.optimizer" = "apf" }
"""

SEARCH = """
name = "tiny_search"
scenario = "search"
seeds = "evaluation"
runs = 2
keep_results = "first"
snapshots_s = [0.0, 60.0]
[overrides]
duration_s = 120.0
"world.randomize.prior" = "informative"
"""


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.tags: list[str] = []
        self.open: list[str] = []
        self.text: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.append(tag)
        if tag == "img":
            self.images.append(dict(attrs).get("src") or "")
        elif tag not in ("meta", "br"):
            self.open.append(tag)

    def handle_endtag(self, tag: str) -> None:
        assert self.open and self.open[-1] == tag, f"</{tag}> closes <{self.open[-1:]}>"
        self.open.pop()

    def handle_data(self, data: str) -> None:
        self.text.append(data)


def _sweep_and_report(tmp: Path, definition: str) -> tuple[Path, _Page]:
    spec = tmp / "definition.toml"
    spec.write_text(definition, encoding="utf-8")
    out = tmp / "out"
    assert main(["experiment", str(spec), "--workers", "2", "--out", str(out)]) == 0
    assert main(["report", str(out)]) == 0
    page = _Page()
    page.feed((out / "report.html").read_text(encoding="utf-8"))
    page.close()
    assert page.open == [], f"unclosed tags {page.open}"
    for src in page.images:
        assert src.startswith("data:image/png;base64,"), src[:40]
        assert base64.b64decode(src.split(",", 1)[1]).startswith(PNG)
    text = " ".join(page.text)
    manifest = json.loads((out / "experiment.json").read_text())
    assert "evaluation split" in text and "1000000, 1000001" in text
    assert manifest["provenance"]["version"] in text
    if manifest["provenance"]["commit"]:
        assert manifest["provenance"]["commit"] in text
    assert cpu_model() in text
    return out, page


@pytest.mark.slow
def test_flocking_report_embeds_every_figure(tmp_path: Path) -> None:
    out, page = _sweep_and_report(tmp_path, FLOCKING)
    # comparison + curves + (traces, metrics) for each of 4 kept runs
    assert len(page.images) == 2 + 2 * 4
    text = " ".join(page.text)
    assert "Paired differences against the baseline" in text
    assert "controller=apf" in text and "Wilson" in text
    assert not any("http" in src[:8] for src in page.images)  # self-contained
    assert (out / "paired.csv").read_text().count("\n") > 1


@pytest.mark.slow
def test_search_report_has_map_snapshots_and_3d_tracks(tmp_path: Path) -> None:
    out, page = _sweep_and_report(tmp_path, SEARCH)
    # comparison + curves + (tracks, 3-D tracks, maps, metrics) of the one kept run
    assert len(page.images) == 2 + 4
    captions = [c for c in page.text if "fig 6.1" in c]
    assert any("6.16" in c for c in captions) and any("6.18" in c for c in captions)
    doc = json.loads((out / "runs" / "c00-r000" / "results.json").read_text())
    assert [s["t_s"] for s in doc["series"]["map_snapshots"]] == [0.0, 60.0]
