// The keyboard: S start, P pause, O the next overlay as the heat map, F flip, 0 the whole field,
// ? the help sheet (HALT's Esc and H live with the match controls, so they work before set-up).
// Letters are ignored while the operator types in a box.

import { $, feedback } from "./api.js";

export interface ShortcutActions {
  start(): void;
  pause(): void;
  nextOverlay(): string | null;
  flip(): void;
  fit(): void;
}

function typing(target: EventTarget | null): boolean {
  return target instanceof HTMLInputElement || target instanceof HTMLSelectElement || target instanceof HTMLTextAreaElement;
}

export function bindShortcuts(actions: ShortcutActions): void {
  const help = $("help") as HTMLDialogElement;
  $("help-open").addEventListener("click", () => help.showModal());
  document.addEventListener("keydown", (event) => {
    if (typing(event.target) || event.ctrlKey || event.metaKey || event.altKey) return;
    const key = event.key;
    if (key === "?") {
      if (help.open) help.close();
      else help.showModal();
    } else if (key === "s" || key === "S") actions.start();
    else if (key === "p" || key === "P") actions.pause();
    else if (key === "o" || key === "O") {
      const active = actions.nextOverlay();
      feedback(active ? `heat map: ${active}` : "no overlay to show: add one", active !== null);
    } else if (key === "f" || key === "F") actions.flip();
    else if (key === "0") actions.fit();
    else return;
    event.preventDefault();
  });
}
