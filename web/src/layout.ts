// The dashboard's panels and their arrangement. Every panel is one registry entry (an element and
// where it goes by default); dockview (dockview-core) docks, tabs and resizes them on a desktop
// and the arrangement is kept in localStorage. Below DOCK_MIN_WIDTH_PX the panels stack in one
// column (tablet), and on a phone the viewer panels come first; the header with HALT stays on top.

import type { DockviewApi, SerializedDockview } from "dockview-core";

type DockviewModule = typeof import("dockview-core");

/** Where a panel goes in the default arrangement: beside or inside another panel's group. */
export interface Placement {
  near: string;
  direction: "left" | "right" | "above" | "below" | "within";
}

export interface PanelDef {
  id: string;
  title: string;
  element: HTMLElement;
  /** Absent for the first panel; a placement near a panel that is not registered docks it right. */
  place?: Placement;
  /** Sizes of its new group in the default arrangement, in CSS pixels. */
  width_px?: number;
  height_px?: number;
  /** Shown near the top of the phone's viewer layout (lower numbers first). */
  phoneOrder?: number;
}

export const DOCK_MIN_WIDTH_PX = 1000;
export const PHONE_MAX_WIDTH_PX = 600;
const STORAGE_KEY = "maps-layout-v1";

const panels: PanelDef[] = [];

/** Add a panel (the core panels, and modules such as replay or tune, each with one call). */
export function registerPanel(def: PanelDef): void {
  if (panels.some((p) => p.id === def.id)) throw new Error(`panel ${def.id} is registered twice`);
  def.element.classList.add("panel-body");
  def.element.dataset["panel"] = def.id;
  panels.push(def);
  layout?.added(def);
}

export type LayoutMode = "dock" | "column" | "phone";

export function modeFor(width_px: number): LayoutMode {
  if (width_px >= DOCK_MIN_WIDTH_PX) return "dock";
  return width_px <= PHONE_MAX_WIDTH_PX ? "phone" : "column";
}

class Layout {
  mode: LayoutMode | null = null;
  private dock: DockviewApi | null = null;
  private saving = false;

  constructor(
    private readonly root: HTMLElement,
    private readonly lib: DockviewModule,
  ) {}

  /** Arrange for the window's width now (and again whenever it crosses a breakpoint). */
  apply(): void {
    const mode = modeFor(window.innerWidth);
    if (mode === this.mode) return;
    this.mode = mode;
    document.body.dataset["layout"] = mode;
    this.dispose();
    if (mode === "dock") this.buildDock();
    else this.buildColumn(mode === "phone");
  }

  /** Back to the default arrangement (and forget the saved one). */
  reset(): void {
    localStorage.removeItem(STORAGE_KEY);
    if (this.mode !== "dock") return;
    this.dispose();
    this.buildDock();
  }

  /** Bring a panel to the front of its group (a column shows every panel already). */
  show(id: string): void {
    this.dock?.getPanel(id)?.api.setActive();
  }

  added(def: PanelDef): void {
    if (this.mode === "dock" && this.dock) {
      if (!this.dock.getPanel(def.id)) this.addDocked(def);
    } else if (this.mode) {
      this.dispose();
      this.buildColumn(this.mode === "phone");
    }
  }

  private dispose(): void {
    // Panel elements are moved back to the store so that no dispose takes them with it.
    const store = document.getElementById("panel-store");
    for (const def of panels) store?.append(def.element);
    this.dock?.dispose();
    this.dock = null;
    this.root.replaceChildren();
  }

  private buildColumn(phone: boolean): void {
    const order = [...panels];
    if (phone) order.sort((a, b) => (a.phoneOrder ?? 99) - (b.phoneOrder ?? 99));
    for (const def of order) {
      const box = document.createElement("section");
      box.className = "column-panel";
      box.dataset["testid"] = `panel-${def.id}`;
      const title = document.createElement("h2");
      title.textContent = def.title;
      box.append(title, def.element);
      this.root.append(box);
    }
  }

  private buildDock(): void {
    const host = document.createElement("div");
    host.className = "dock-host dockview-theme-dark";
    this.root.append(host);
    const dock = this.lib.createDockview(host, {
      theme: this.lib.themeDark,
      // Every panel's content stays in the page when it is a hidden tab: the stream keeps it live.
      defaultRenderer: "always",
      disableFloatingGroups: true,
      createComponent: (options) => {
        const def = panels.find((p) => p.id === options.id);
        const element = document.createElement("div");
        element.className = "dock-panel";
        element.dataset["testid"] = `panel-${options.id}`;
        if (def) element.append(def.element);
        return { element, init: () => {} };
      },
    });
    this.dock = dock;
    const saved = this.saved();
    if (saved) {
      try {
        dock.fromJSON(saved);
        // A saved panel whose module is gone (say, replay in a live console) is dropped.
        for (const panel of [...dock.panels]) if (!panels.some((p) => p.id === panel.id)) panel.api.close();
      } catch {
        dock.clear();
      }
    }
    for (const def of panels) if (!dock.getPanel(def.id)) this.addDocked(def);
    dock.onDidLayoutChange(() => this.save());
  }

  private addDocked(def: PanelDef): void {
    const dock = this.dock;
    if (!dock) return;
    const near = def.place && dock.getPanel(def.place.near) ? def.place : null;
    const options: Parameters<DockviewApi["addPanel"]>[0] = { id: def.id, component: def.id, title: def.title };
    if (near) options.position = { referencePanel: near.near, direction: near.direction };
    else if (dock.panels.length > 0) options.position = { direction: "right" };
    if (def.width_px) options.initialWidth = def.width_px;
    if (def.height_px) options.initialHeight = def.height_px;
    dock.addPanel(options);
    if (near?.direction === "within") dock.getPanel(near.near)?.api.setActive();
  }

  private saved(): SerializedDockview | null {
    try {
      const text = localStorage.getItem(STORAGE_KEY);
      return text ? (JSON.parse(text) as SerializedDockview) : null;
    } catch {
      return null;
    }
  }

  private save(): void {
    if (!this.dock || this.saving) return;
    this.saving = true;
    // Coalesced: a drag of a sash fires many changes.
    window.setTimeout(() => {
      this.saving = false;
      if (this.dock) localStorage.setItem(STORAGE_KEY, JSON.stringify(this.dock.toJSON()));
    }, 200);
  }
}

let layout: Layout | null = null;

/** Start arranging the registered panels inside ``root`` (dockview from its classic bundle). */
export function startLayout(root: HTMLElement): { reset(): void; show(id: string): void; mode(): LayoutMode | null } {
  const lib = (globalThis as unknown as Record<string, DockviewModule | undefined>)["dockview-core"];
  if (!lib) throw new Error("the layout library (dockview-core) did not load");
  const current = new Layout(root, lib);
  layout = current;
  current.apply();
  window.addEventListener("resize", () => current.apply());
  return { reset: () => current.reset(), show: (id) => current.show(id), mode: () => current.mode };
}
