// The token form: opened by the header button or by a refused POST (401); the token typed in
// is kept in sessionStorage for this tab only. Mount-only: nothing here follows the stream.
import { storeToken } from "../api.js";
import { TOKEN_KEY } from "../config.js";
import { $ } from "../dom.js";
import { setToken } from "../state.js";
import { say } from "./message.js";

export function showTokenForm() {
  $("token-form").hidden = false;
  $("token-input").focus();
}

export const tokenPanel = {
  id: "token",
  mount({ state }) {
    $("token-form").addEventListener("submit", (ev) => {
      ev.preventDefault();
      const t = $("token-input").value.trim();
      if (!t) return;
      setToken(state, t);
      storeToken(t, sessionStorage, TOKEN_KEY);
      $("token-input").value = "";
      $("token-form").hidden = true;
      say("token saved for this tab");
    });
    $("token-button").addEventListener("click", () => {
      $("token-form").hidden = !$("token-form").hidden;
    });
  },
};
