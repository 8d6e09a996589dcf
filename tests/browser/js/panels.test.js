// The pure parts of the panels: table order, the 3D view link, the layer range line.
import { layerRangeLine } from "../../../web/js/map/toolbar.js";
import { viserHref } from "../../../web/js/panels/header.js";
import { sortVehicles } from "../../../web/js/panels/vehicles.js";
import { deepEq, eq, test } from "./harness.js";

test("vehicles sort by link, then system id", () => {
  const list = [{ id: "c", link: 1, sysid: 2 }, { id: "a", link: 0, sysid: 5 }, { id: "b", link: 1, sysid: 1 }];
  deepEq(sortVehicles(list).map((v) => v.id), ["a", "b", "c"]);
  eq(list[0].id, "c", "the input is not reordered");
});

test("the 3D view link is on the page's host at the viser port", () => {
  eq(viserHref({ protocol: "http:", hostname: "127.0.0.1" }, 8081), "http://127.0.0.1:8081/");
  eq(viserHref({ protocol: "http:", hostname: "127.0.0.1" }, null), null);
});

test("layer range line: the layer's range, why there is none, or keep the old one", () => {
  const layer = { layer: "certainty", min: 0, max: 1, cells_x: 2, cells_y: 3, cell_size_m: 10 };
  eq(layerRangeLine(null, null), "");
  eq(layerRangeLine({ layers: [] }, null), "no map layers in this mission");
  eq(layerRangeLine({ layers: ["certainty"] }, layer), "certainty: 0 … 1 (2×3 cells of 10 m)");
  eq(layerRangeLine({ layers: ["certainty"] }, null), null);
});
