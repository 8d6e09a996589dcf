"""PNG figures beside results.json, like the chapter's: flocking traces in three panels (UGVs
with the virtual leader, UAVs, both; figs 6.8/6.9), search-map snapshots of p, certainty chi
and the digital hormone (fig 6.16), search tracks over the threat zones in 2-D (fig 6.17) and
3-D (fig 6.18), and metric curves. Only reads what a run wrote (summary, series, scenario)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, Polygon, Rectangle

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


def _rectangular(samples: list[Any], dim: int) -> np.ndarray:
    """(T, N, dim) from per-sample vehicle lists; over MAVLink a sample can hold fewer vehicles
    (one lost for a while): missing rows are NaN, so the plot shows a gap, not a crash."""
    rows = [np.asarray(s, dtype=float).reshape(-1, dim) for s in samples]
    n = max((len(r) for r in rows), default=0)
    out = np.full((len(rows), n, dim), np.nan)
    for k, r in enumerate(rows):
        out[k, : len(r)] = r
    return out


def _ne(ax: plt.Axes, title: str) -> None:
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)


def _flocking(
    out: Path, scenario: Scenario, summary: dict[str, Any], series: dict[str, Any]
) -> list[Path]:
    paths: list[Path] = []
    tracks = series.get("tracks") or {}
    t = np.asarray(tracks.get("t_s", []), dtype=float)
    if len(t):
        ugv = _rectangular(tracks["ugv_pos_ne_m"], 2)  # (T, N, 2)
        lead = np.asarray(tracks["leader_pos_ne_m"], dtype=float)  # (T, 2)
        uav = _rectangular(tracks.get("uav_pos_ned_m", []), 3)  # (T, M, 3)
        has_uav = uav.ndim == 3 and uav.shape[1] > 0
        fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(18, 6))
        for i in range(ugv.shape[1]):
            ax1.plot(ugv[:, i, 1], ugv[:, i, 0], lw=0.9)
            ax1.plot(ugv[0, i, 1], ugv[0, i, 0], "o", ms=3, color="grey")
        ax1.plot(lead[:, 1], lead[:, 0], "k--", lw=1.2, label="virtual leader")
        ax1.plot(lead[0, 1], lead[0, 0], "ks", ms=5)
        _ne(ax1, "(a) UGVs following the virtual leader")
        ax1.legend(loc="best", fontsize=8)
        centre = np.nanmean(ugv, axis=1)
        if has_uav:
            for j in range(uav.shape[1]):
                ax2.plot(uav[:, j, 1], uav[:, j, 0], lw=0.8, label=f"UAV {j + 1}")
                ax2.plot(uav[0, j, 1], uav[0, j, 0], "^", ms=5, color="black")
        ax2.plot(centre[:, 1], centre[:, 0], color="grey", lw=1.5, label="UGV centre")
        _ne(ax2, "(b) UAVs following and circling over the UGVs")
        ax2.legend(loc="best", fontsize=7)
        for i in range(ugv.shape[1]):
            ax3.plot(ugv[:, i, 1], ugv[:, i, 0], lw=0.7, color="tab:blue", alpha=0.8)
        if has_uav:
            for j in range(uav.shape[1]):
                ax3.plot(uav[:, j, 1], uav[:, j, 0], lw=0.6, color="tab:orange", alpha=0.8)
        ax3.plot(lead[:, 1], lead[:, 0], "k--", lw=1.2, label="virtual leader")
        ax3.plot([], [], color="tab:blue", label="UGVs")
        ax3.plot([], [], color="tab:orange", label="UAVs")
        _ne(ax3, "(c) UAVs and UGVs together")
        ax3.legend(loc="best", fontsize=8)
        conv = summary.get("convergence_time_s")
        opt = scenario.flocking.optimizer if scenario.flocking else "-"
        fig.suptitle(
            f"{scenario.name} (seed {scenario.seed}): optimizer {opt}, "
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


def _threats(ax: plt.Axes, scenario: Scenario, legend: bool = True) -> None:
    assert scenario.world is not None
    for z in scenario.world.threats:
        poly = np.asarray(z.polygon_ne_m, dtype=float) / 1000.0
        ax.add_patch(
            Polygon(
                poly[:, ::-1],
                closed=True,
                fill=False,
                lw=1.0,
                ec=THREAT_COLOURS[z.kind],
                label=f"{z.id} ({z.kind})" if legend else None,
            )
        )


def _snapshots(out: Path, scenario: Scenario, snaps: list[dict[str, Any]]) -> Path | None:
    """Figure 6.16: one row per snapshot time, columns p, chi, H."""
    world = scenario.world
    if world is None or not snaps:
        return None
    size_n, size_e = world.area.size_ned_m
    extent = (0.0, size_e / 1000, 0.0, size_n / 1000)
    layers = (
        ("p", "target probability p", "viridis"),
        ("chi", "certainty χ", "magma"),
        ("hormone", "digital hormone H", "coolwarm"),
    )
    fig, axes = plt.subplots(len(snaps), 3, figsize=(13, 4.0 * len(snaps)), squeeze=False)
    shape = (world.area.cells_x, world.area.cells_y)
    for row, snap in zip(axes, snaps, strict=True):
        for ax, (key, title, cmap) in zip(row, layers, strict=True):
            grid = np.asarray(snap[key], dtype=float).reshape(shape)
            kw: dict[str, Any] = {}
            if key == "hormone":
                m = float(np.max(np.abs(grid))) or 1.0
                kw = {"vmin": -m, "vmax": m}
            im = ax.imshow(grid, origin="lower", extent=extent, cmap=cmap, **kw)
            _threats(ax, scenario, legend=False)
            fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
            ax.set_title(f"{title}, t = {snap['t_s'] / 60:.0f} min", fontsize=9)
            ax.set_xlabel("east (km)", fontsize=8)
            ax.set_ylabel("north (km)", fontsize=8)
            ax.tick_params(labelsize=7)
    return _save(fig, out / "search_maps.png")


def _tracks_3d(out: Path, scenario: Scenario, pos: np.ndarray) -> Path:
    """Figure 6.18: the UAVs' tracks in 3-D over the threat zones' footprints."""
    assert scenario.world is not None
    fig = plt.figure(figsize=(9, 7))
    ax = fig.add_subplot(projection="3d")
    ceiling = 1.2 * float(np.max(-pos[:, :, 2])) if pos.size else 1000.0
    for z in scenario.world.threats:
        # a prism: a mountain up to its height, a no-fly zone or bad weather to the ceiling
        poly = np.asarray(z.polygon_ne_m, dtype=float) / 1000.0
        loop = np.vstack([poly, poly[:1]])
        top = z.height_m if z.kind == "mountain" else ceiling
        colour = THREAT_COLOURS[z.kind]
        for h in (0.0, top):
            ax.plot(loop[:, 1], loop[:, 0], h, color=colour, lw=1.0)
        for n, e in poly:
            ax.plot([e, e], [n, n], [0.0, top], color=colour, lw=0.6, alpha=0.6)
    for j in range(pos.shape[1]):
        ax.plot(
            pos[:, j, 1] / 1000, pos[:, j, 0] / 1000, -pos[:, j, 2], lw=0.8, label=f"UAV {j + 1}"
        )
    ax.set_xlabel("east (km)")
    ax.set_ylabel("north (km)")
    ax.set_zlabel("altitude (m)")
    ax.set_title(f"{scenario.name} (seed {scenario.seed}): UAV tracks in 3-D")
    ax.legend(loc="upper left", fontsize=7)
    return _save(fig, out / "search_tracks_3d.png")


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
    for blob in scenario.search.prior if scenario.search else []:
        ax.add_patch(
            Circle(
                (blob.center_ne_m[1] / 1000, blob.center_ne_m[0] / 1000),
                blob.sigma_m / 1000,
                fill=False,
                ls=":",
                color="grey",
            )
        )
    tracks = series.get("tracks") or {}
    pos = _rectangular(tracks.get("uav_pos_ned_m", []), 3)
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
        f"targets found {found}/{len(world.targets)}\n(stars: true initial positions; "
        "dotted: prior blobs, 1 sigma)"
    )
    ax.set_xlabel("east (km)")
    ax.set_ylabel("north (km)")
    ax.set_xlim(-1, size_e / 1000 + 1)
    ax.set_ylim(-1, size_n / 1000 + 1)
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=7)
    ax.grid(alpha=0.2)
    paths.append(_save(fig, out / "search_tracks.png"))
    if pos.ndim == 3 and pos.shape[1]:
        paths.append(_tracks_3d(out, scenario, pos))
    maps = _snapshots(out, scenario, list(series.get("map_snapshots") or []))
    if maps is not None:
        paths.append(maps)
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
