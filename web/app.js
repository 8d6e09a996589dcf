// swarmgcs dashboard entry point: native ES modules, no build step, no external resources.
// The modules live in js/ (js/main.js wires them; each module's header says what it owns).
import { start } from "./js/main.js";

start();
