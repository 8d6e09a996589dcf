// The map's layers, bottom to top. A painter is {id, visible?(scene), draw(ctx, scene)}; the
// renderer isolates each in save()/restore(), so a painter sets every style it uses and never
// sees another's. A new layer (geofences, a tile basemap under the heat map, safety alerts,
// polygon editing) is a new file and one line here.
import { area } from "./area.js";
import { detections } from "./detections.js";
import { formation } from "./formation.js";
import { heatmap } from "./heatmap.js";
import { planned } from "./planned.js";
import { safety } from "./safety.js";
import { scalebar } from "./scalebar.js";
import { threats } from "./threats.js";
import { tracks } from "./tracks.js";
import { truth } from "./truth.js";
import { vehicles } from "./vehicles.js";

export const LAYERS = [
  heatmap, area, threats, tracks, planned, detections, truth, formation, vehicles, safety, scalebar,
];
