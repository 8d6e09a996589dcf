"""PNG figures beside results.json: flocking traces (figs 6.8/6.9), search tracks over the map
(figs 6.17/6.18) and metric curves. Only reads what a run wrote (summary, series, scenario)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon, Rectangle

from gcs.config.scenario import Scenario

THREAT_COLOURS = {"no_fly": "#d62728", "mountain": "#8c564b", "bad_weather": "#1f77b4"}


def write_figures(
    out_dir: str | Path, scenario: Scenario, summary: dict[str, Any], series: dict[str, Any]
) -> list[Path]:
    """All figures that apply to the scenario's mission; returns their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if scenario.mission == "flocking":
        return _flocking(out, scenario, summary, series)
    if scenario.mission == "search":
        return _search(out, scenario, summary, series)
    return []


def _save(fig: plt.Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _curves(
    out: Path, name: str, title: str, series: dict[str, Any], keys: list[tuple[str, str]]
) -> Path | None:
    t = np.asarray(series.get("t_s", []), dtype=float)
    present = [
        (k, label) for k, label in keys if k in series and len(series[k]) == len(t) and len(t)
    ]
    if not present:
        return None
    fig, axes = plt.subplots(
        len(present), 1, figsize=(8, 2.2 * len(present)), sharex=True, squeeze=False
    )
    for ax, (key, label) in zip(axes[:, 0], present, strict=True):
        vals = np.array([np.nan if v is None else float(v) for v in series[key]])
        ax.plot(t, vals, lw=1.2)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time (s)")
    axes[0, 0].set_title(title)
    return _save(fig, out / name)


def _flocking(
    out: Path, scenario: Scenario, summary: dict[str, Any], series: dict[str, Any]
) -> list[Path]:
    paths: list[Path] = []
    tracks = series.get("tracks") or {}
    t = np.asarray(tracks.get("t_s", []), dtype=float)
    if len(t):
        ugv = np.asarray(tracks["ugv_pos_ne_m"], dtype=float)  # (T, N, 2)
        lead = np.asarray(tracks["leader_pos_ne_m"], dtype=float)  # (T, 2)
        uav = np.asarray(tracks.get("uav_pos_ned_m", []), dtype=float)  # (T, M, 3)
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 6))
        for i in range(ugv.shape[1]):
            ax1.plot(ugv[:, i, 1], ugv[:, i, 0], lw=0.8)
        ax1.plot(lead[:, 1], lead[:, 0], "k--", lw=1.2, label="virtual leader")
        if uav.ndim == 3 and uav.shape[1]:
            for j in range(uav.shape[1]):
                ax1.plot(uav[:, j, 1], uav[:, j, 0], lw=0.6, alpha=0.7)
        ax1.set_title("(a) UAV and UGV traces")
        early = t <= 150.0
        for i in range(ugv.shape[1]):
            ax2.plot(ugv[early, i, 1], ugv[early, i, 0], lw=1.0)
            ax2.plot(ugv[0, i, 1], ugv[0, i, 0], "o", ms=3)
        ax2.plot(lead[early, 1], lead[early, 0], "ks--", ms=2, lw=1.0, label="virtual leader")
        ax2.set_title("(b) UGVs following the virtual leader, first 150 s")
        for ax in (ax1, ax2):
            ax.set_xlabel("east (m)")
            ax.set_ylabel("north (m)")
            ax.set_aspect("equal", adjustable="datalim")
            ax.grid(alpha=0.3)
            ax.legend(loc="best", fontsize=8)
        conv = summary.get("convergence_time_s")
        opt = scenario.flocking.optimizer if scenario.flocking else "-"
        fig.suptitle(
            f"{scenario.name}: optimizer {opt}, "
            f"convergence {'not reached' if conv is None else f'{conv:.1f} s'}"
        )
        paths.append(_save(fig, out / "flocking_traces.png"))
    curve = _curves(
        out,
        "flocking_metrics.png",
        "flocking metrics",
        series,
        [
            ("neighbor_error_mean_m", "neighbour err (m)"),
            ("velocity_mismatch_m_s", "vel mismatch (m/s)"),
            ("leader_following_error_m", "centroid-leader (m)"),
            ("min_ugv_pair_distance_m", "min UGV pair (m)"),
            ("uav_center_distance_m", "UAV-centre (m)"),
        ],
    )
    if curve is not None:
        paths.append(curve)
    return paths


def _search(
    out: Path, scenario: Scenario, summary: dict[str, Any], series: dict[str, Any]
) -> list[Path]:
    paths: list[Path] = []
    world = scenario.world
    assert world is not None
    size_n, size_e = world.area.size_ned_m
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    ax.add_patch(Rectangle((0, 0), size_e / 1000, size_n / 1000, fill=False, lw=1.5))
    for z in world.threats:
        poly = np.asarray(z.polygon_ne_m, dtype=float) / 1000.0
        ax.add_patch(
            Polygon(
                poly[:, ::-1],
                closed=True,
                alpha=0.35,
                color=THREAT_COLOURS[z.kind],
                label=f"{z.id} ({z.kind})",
            )
        )
    tracks = series.get("tracks") or {}
    pos = np.asarray(tracks.get("uav_pos_ned_m", []), dtype=float)
    if pos.ndim == 3 and pos.shape[1]:
        for j in range(pos.shape[1]):
            ax.plot(pos[:, j, 1] / 1000, pos[:, j, 0] / 1000, lw=0.8, label=f"UAV {j + 1}")
            ax.plot(pos[0, j, 1] / 1000, pos[0, j, 0] / 1000, "k^", ms=6)
    for tgt in world.targets:
        ax.plot(tgt.pos_ne_m[1] / 1000, tgt.pos_ne_m[0] / 1000, "k*", ms=10)
        ax.annotate(
            tgt.id,
            (tgt.pos_ne_m[1] / 1000, tgt.pos_ne_m[0] / 1000),
            xytext=(4, 4),
            textcoords="offset points",
        )
    found = summary.get("targets_found")
    ax.set_title(
        f"{scenario.name}: planner {scenario.search.planner if scenario.search else '-'}, "
        f"targets found {found}/{len(world.targets)} (stars: true initial positions)"
    )
    ax.set_xlabel("east (km)")
    ax.set_ylabel("north (km)")
    ax.set_xlim(-1, size_e / 1000 + 1)
    ax.set_ylim(-1, size_n / 1000 + 1)
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=7)
    ax.grid(alpha=0.2)
    paths.append(_save(fig, out / "search_tracks.png"))
    numeric = [
        (k, k)
        for k, v in series.items()
        if k != "t_s"
        and isinstance(v, list)
        and v
        and all(isinstance(x, (int, float)) or x is None for x in v)
    ]
    curve = _curves(out, "search_metrics.png", "search metrics", series, numeric[:5])
    if curve is not None:
        paths.append(curve)
    return paths
