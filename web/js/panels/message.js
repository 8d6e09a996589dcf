// The mission card's status line: the outcome of the operator's last action.
import { $ } from "../dom.js";

export function say(text, isError = false) {
  const el = $("message");
  el.textContent = text;
  el.classList.toggle("error", isError);
}
