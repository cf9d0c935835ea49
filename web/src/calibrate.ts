// The vision calibration page: the camera image (raw or with vision's classes painted on),
// click-to-sample colours into the profile, clicked field points for the homography, apply, save.

import { $, Api, el, feedback, takeToken } from "./api.js";
import type { CalibrationInfo, CalibrationSaved, HomographyOut } from "./wire.gen.js";

interface Clicked {
  u: number;
  v: number;
  x: HTMLInputElement;
  y: HTMLInputElement;
}

const PATCH = 2; // a click samples the (2 * PATCH + 1)^2 pixels around it
const REFRESH_MS = 400;

const api = new Api(takeToken());
const canvas = $("calib-canvas") as HTMLCanvasElement;
const raw = document.createElement("canvas"); // the unpainted image the samples come from
let info: CalibrationInfo | null = null;
let authorised = false;
let selected = "";
const samples = new Map<string, number[][]>();
const points: Clicked[] = [];
let shown: ImageBitmap | null = null;
let loading = false;

function checked(id: string): boolean {
  return ($(id) as HTMLInputElement).checked;
}

async function fetchBitmap(overlay: boolean): Promise<ImageBitmap> {
  const response = await fetch(`/api/calibration/frame?overlay=${overlay}&format=png`, { cache: "no-store" });
  if (!response.ok) throw new Error(`camera image: HTTP ${response.status}`);
  return createImageBitmap(await response.blob());
}

/** Fetch the raw image (and the overlay when shown) and draw them. */
async function refresh(): Promise<void> {
  if (loading) return;
  loading = true;
  try {
    const image = await fetchBitmap(false);
    raw.width = image.width;
    raw.height = image.height;
    raw.getContext("2d", { willReadFrequently: true })?.drawImage(image, 0, 0);
    shown = checked("calib-overlay") ? await fetchBitmap(true) : image;
    draw();
    canvas.dataset["frames"] = String(Number(canvas.dataset["frames"] ?? "0") + 1);
  } catch (error) {
    feedback(String(error instanceof Error ? error.message : error), false);
  } finally {
    loading = false;
  }
}

function draw(): void {
  if (!shown) return;
  canvas.width = shown.width;
  canvas.height = shown.height;
  const ctx = canvas.getContext("2d");
  if (!ctx) return;
  ctx.drawImage(shown, 0, 0);
  ctx.lineWidth = 2;
  ctx.font = "14px system-ui";
  points.forEach((p, i) => {
    ctx.strokeStyle = "#ff2fd0";
    ctx.beginPath();
    ctx.arc(p.u, p.v, 7, 0, 2 * Math.PI);
    ctx.moveTo(p.u - 11, p.v);
    ctx.lineTo(p.u + 11, p.v);
    ctx.moveTo(p.u, p.v - 11);
    ctx.lineTo(p.u, p.v + 11);
    ctx.stroke();
    ctx.fillStyle = "#ff2fd0";
    ctx.fillText(String(i + 1), p.u + 9, p.v - 9);
  });
}

function imagePixel(event: MouseEvent): [number, number] {
  const box = canvas.getBoundingClientRect();
  const u = ((event.clientX - box.left) / box.width) * canvas.width;
  const v = ((event.clientY - box.top) / box.height) * canvas.height;
  return [Math.min(canvas.width - 1, Math.max(0, u)), Math.min(canvas.height - 1, Math.max(0, v))];
}

// --- colours ----------------------------------------------------------------------------------

function renderClasses(): void {
  const box = $("calib-classes");
  box.replaceChildren();
  for (const colour of info?.classes ?? []) {
    const [b, g, r] = colour.bgr;
    const button = el("button", { "data-testid": `calib-class-${colour.name}`, class: "needs-token", "aria-pressed": String(colour.name === selected) });
    button.append(el("span", { class: "swatch", style: `background: rgb(${r}, ${g}, ${b})` }), colour.name);
    button.addEventListener("click", () => {
      selected = colour.name;
      ($("calib-mode-sample") as HTMLInputElement).checked = true;
      renderClasses();
      feedback(`click pixels of ${colour.name} to sample them`, true);
    });
    box.append(button);
  }
  const count = samples.get(selected)?.length ?? 0;
  $("calib-sample-count").textContent = selected ? `${selected}: ${count} samples` : "pick a class";
  setEnabled();
}

async function sample(u: number, v: number): Promise<void> {
  if (!selected) {
    feedback("pick a colour class first", false);
    return;
  }
  const ctx = raw.getContext("2d", { willReadFrequently: true });
  if (!ctx) return;
  const x0 = Math.max(0, Math.round(u) - PATCH);
  const y0 = Math.max(0, Math.round(v) - PATCH);
  const data = ctx.getImageData(x0, y0, 2 * PATCH + 1, 2 * PATCH + 1).data;
  const list = samples.get(selected) ?? [];
  for (let i = 0; i < data.length; i += 4) list.push([data[i + 2] ?? 0, data[i + 1] ?? 0, data[i] ?? 0]);
  samples.set(selected, list);
  const name = selected;
  try {
    await api.send("POST", "/api/calibration/samples", { class_name: name, bgr: list, apply: true });
    feedback(`${name}: profile refitted from ${list.length} samples and applied to vision`, true);
    await loadInfo();
    if (!checked("calib-live")) await refresh();
  } catch (error) {
    list.splice(list.length - (2 * PATCH + 1) ** 2); // a refused click is not kept
    feedback(`sampling ${name} failed: ${(error as Error).message}`, false);
  }
  renderClasses();
}

// --- field points -----------------------------------------------------------------------------

function addPoint(u: number, v: number): void {
  const used = new Set(points.map((p) => `${p.x.value},${p.y.value}`));
  const next = info?.field_points.find((f) => !used.has(`${f.x_m},${f.y_m}`));
  const index = points.length;
  const x = el("input", { type: "number", step: "0.001", "data-testid": `calib-point-x-${index}`, "aria-label": "x (m)" });
  const y = el("input", { type: "number", step: "0.001", "data-testid": `calib-point-y-${index}`, "aria-label": "y (m)" });
  x.value = next ? String(next.x_m) : "";
  y.value = next ? String(next.y_m) : "";
  points.push({ u, v, x, y });
  renderPoints();
  draw();
  feedback(`point ${index + 1} at pixel (${u.toFixed(1)}, ${v.toFixed(1)}): give its field position`, true);
}

function renderPoints(): void {
  const list = $("calib-points");
  list.replaceChildren();
  points.forEach((p, i) => {
    const preset = el("select", { "data-testid": `calib-point-preset-${i}`, "aria-label": "field point" });
    preset.append(el("option", { value: "", text: "custom" }));
    for (const f of info?.field_points ?? []) {
      const option = el("option", { value: `${f.x_m},${f.y_m}`, text: f.name });
      if (p.x.value === String(f.x_m) && p.y.value === String(f.y_m)) option.selected = true;
      preset.append(option);
    }
    preset.addEventListener("change", () => {
      const [fx, fy] = preset.value.split(",");
      if (fx !== undefined && fy !== undefined) {
        p.x.value = fx;
        p.y.value = fy;
      }
    });
    const remove = el("button", { text: "×", "aria-label": "remove point", "data-testid": `calib-point-remove-${i}` });
    remove.addEventListener("click", () => {
      points.splice(i, 1);
      renderPoints();
      draw();
    });
    const px = el("span", { class: "hint", text: `${i + 1}: (${p.u.toFixed(0)}, ${p.v.toFixed(0)}) px →` });
    list.append(el("li", { "data-testid": `calib-point-${i}` }, px, preset, p.x, p.y, el("span", { class: "hint", text: "m" }), remove));
  });
}

async function fit(apply: boolean): Promise<void> {
  const body = points.map((p, i) => {
    const x = Number.parseFloat(p.x.value);
    const y = Number.parseFloat(p.y.value);
    if (!Number.isFinite(x) || !Number.isFinite(y)) throw new Error(`point ${i + 1} needs its field x and y in metres`);
    return { px: [p.u, p.v], field_m: [x, y] };
  });
  if (body.length < 4) throw new Error(`a homography needs at least 4 points, have ${body.length}`);
  const result = await api.send<HomographyOut>("POST", "/api/calibration/homography", { points: body, apply });
  const worst = Math.max(...result.residuals_m);
  const error = $("calib-error");
  error.textContent = `RMS error ${(result.error_m * 1000).toFixed(1)} mm, worst point ${(worst * 1000).toFixed(1)} mm`;
  error.dataset["errorM"] = String(result.error_m);
  error.dataset["ok"] = String(result.error_m < 0.01);
  feedback(apply ? "homography applied: vision uses it from the next frame" : "homography fitted (not applied yet)", true);
}

// --- wiring -----------------------------------------------------------------------------------

async function loadInfo(): Promise<void> {
  info = await api.get<CalibrationInfo>("/api/calibration");
  $("calib-size").textContent = `${info.image_size[0]}×${info.image_size[1]} px`;
  $("calib-saved").textContent = info.saved.join(", ") || "none yet";
}

function setEnabled(): void {
  for (const node of document.querySelectorAll<HTMLButtonElement | HTMLInputElement>(".needs-token")) {
    node.disabled = !authorised;
    if (!authorised) node.title = "read-only: open this page with the console's ?token=";
  }
}

async function guarded(what: string, action: () => Promise<void>): Promise<void> {
  try {
    await action();
  } catch (error) {
    feedback(`${what} failed: ${(error as Error).message}`, false);
  }
}

canvas.addEventListener("click", (event) => {
  if (!authorised) {
    feedback("read-only: open this page with the console's ?token= to calibrate", false);
    return;
  }
  const [u, v] = imagePixel(event);
  if (checked("calib-mode-points")) addPoint(u, v);
  else void sample(u, v);
});
$("calib-overlay").addEventListener("change", () => void refresh());
$("calib-fit").addEventListener("click", () => void guarded("fit", () => fit(false)));
$("calib-apply").addEventListener("click", () => void guarded("apply", () => fit(true)));
$("calib-clear-points").addEventListener("click", () => {
  points.length = 0;
  renderPoints();
  draw();
  feedback("points cleared", true);
});
$("calib-clear-samples").addEventListener("click", () => {
  samples.delete(selected);
  renderClasses();
  feedback(`${selected || "no class"}: samples cleared (the applied profile stays)`, true);
});
$("calib-save").addEventListener("click", () =>
  void guarded("save", async () => {
    const name = ($("calib-save-name") as HTMLInputElement).value.trim();
    const saved = await api.send<CalibrationSaved>("POST", "/api/calibration/save", { name });
    await loadInfo();
    feedback(`saved the calibration in use to ${saved.file}`, true);
  }),
);

async function start(): Promise<void> {
  if (api.token) {
    try {
      await api.get("/api/session");
      authorised = true;
    } catch {
      feedback("the token in the link is wrong: the page is read-only", false);
    }
  }
  $("access").textContent = authorised ? "operator (token accepted)" : "read-only: open the link with ?token= that the console printed";
  $("access").dataset["ok"] = String(authorised);
  document.body.dataset["authorised"] = String(authorised);
  await guarded("loading the calibration", loadInfo);
  renderClasses();
  setEnabled();
  await refresh();
  window.setInterval(() => {
    if (checked("calib-live")) void refresh();
  }, REFRESH_MS);
  document.body.dataset["ready"] = "true";
}

void start();
