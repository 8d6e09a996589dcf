// The two metric plots of the shown mission (search: coverage and targets found; flocking:
// distance error and velocity mismatch), each with two series on their own y axes. Only the
// plot of the mission's kind is shown. Redrawn when metrics change, at most once a frame.
import { $, fitCanvas } from "./dom.js";
import { fmt } from "./format.js";
import { metricsOf, selectedMission } from "./selectors.js";
import { decimate, pickSeries, plotVisible, timeSpan, valueRange } from "./series.js";

// series names are alternatives: the first one the program reports is drawn
export const PLOTS = [
  {
    canvas: "plot1",
    a: { names: ["coverage_fraction"], label: "coverage", color: "#3ddc84", min: 0, max: 1 },
    b: { names: ["targets_found", "detections"], label: "targets found", color: "#ffc857", min: 0 },
  },
  {
    canvas: "plot2",
    a: {
      names: ["neighbor_error_mean_m", "mean_neighbor_distance_error_m"],
      label: "distance error m", color: "#ff8c00", min: 0,
    },
    b: { names: ["velocity_mismatch_m_s"], label: "velocity mismatch m/s", color: "#7fb2ff", min: 0 },
  },
];

const MUTED = "#8a93a3";
// decimation columns per device pixel: a series is drawn point for point up to 16 points per
// pixel (4 kept per column), and above that its path stays bounded by the plot's width
const DECIMATE_PER_PX = 4;

function strokeSeries(ctx, points, X, Y) {
  ctx.beginPath();
  let pen = false;
  for (const p of points) {
    if (p[1] === null) {
      pen = false;
      continue;
    }
    if (pen) ctx.lineTo(X(p[0]), Y(p[1]));
    else ctx.moveTo(X(p[0]), Y(p[1]));
    pen = true;
  }
  ctx.stroke();
}

// one series on its axis side: line, min/max labels, and "label: last value" on top
function drawSeries(ctx, S, c, side, box) {
  const { W, H, L, R, T, B, dpr, X, t0, t1 } = box;
  const [lo, hi] = valueRange(S.points, c);
  const Y = (v) => H - B - ((v - lo) / (hi - lo)) * (H - T - B);
  ctx.strokeStyle = c.color;
  ctx.lineWidth = 1.5 * dpr;
  strokeSeries(ctx, decimate(S.points, t0, t1, DECIMATE_PER_PX * Math.max(1, Math.round(W - L - R))), X, Y);
  ctx.fillStyle = c.color;
  const x = side === "left" ? 2 * dpr : W - R + 3 * dpr;
  ctx.fillText(fmt(hi), x, T + 8 * dpr);
  ctx.fillText(fmt(lo), x, H - B);
  const label = `${c.label}: ${fmt(S.points[S.points.length - 1][1])}`;
  const lx = side === "left" ? L + 4 * dpr : W - R - ctx.measureText(label).width - 4 * dpr;
  ctx.fillText(label, lx, T - 4 * dpr);
}

export function drawPlot(cfg, metrics) {
  const canvas = $(cfg.canvas);
  const dpr = fitCanvas(canvas);
  const ctx = canvas.getContext("2d");
  const W = canvas.width;
  const H = canvas.height;
  ctx.fillStyle = "#0f1216";
  ctx.fillRect(0, 0, W, H);
  const series = (metrics && metrics.series) || {};
  const A = pickSeries(series, cfg.a.names);
  const B = pickSeries(series, cfg.b.names);
  ctx.font = `${10 * dpr}px system-ui`;
  if (!A && !B) {
    ctx.fillStyle = MUTED;
    ctx.fillText("no data for this mission", 10 * dpr, H / 2);
    return;
  }
  const [t0, t1] = timeSpan([A, B]);
  const L = 44 * dpr, R = 44 * dpr, T = 16 * dpr, Bm = 18 * dpr;
  const X = (t) => L + ((t - t0) / (t1 - t0)) * (W - L - R);
  ctx.strokeStyle = "#2c323c";
  ctx.lineWidth = 1;
  ctx.strokeRect(L, T, W - L - R, H - T - Bm);
  ctx.fillStyle = MUTED;
  ctx.fillText(`${fmt(t0)} s`, L, H - 4 * dpr);
  const t1Label = `${fmt(t1)} s`;
  ctx.fillText(t1Label, W - R - ctx.measureText(t1Label).width, H - 4 * dpr);
  const box = { W, H, L, R, T, B: Bm, dpr, X, t0, t1 };
  if (A) drawSeries(ctx, A, cfg.a, "left", box);
  if (B) drawSeries(ctx, B, cfg.b, "right", box);
}

export function renderPlots(state) {
  const m = selectedMission(state);
  const metrics = metricsOf(state, m);
  for (const cfg of PLOTS) {
    const box = $(cfg.canvas).parentElement;
    box.hidden = !plotVisible(m, box.dataset.kind);
    if (!box.hidden) drawPlot(cfg, metrics);
  }
}

export const plotsPanel = {
  id: "plots",
  key: "plots",
  render: ({ state }) => renderPlots(state),
};
