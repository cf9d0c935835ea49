// REST calls to the console (DESIGN.md §4) with the token, and the feedback line every control
// reports to (so an operator sees each action succeed or fail).

export class ApiError extends Error {
  constructor(
    message: string,
    readonly status: number,
  ) {
    super(message);
  }
}

export class Api {
  token: string | null;

  constructor(token: string | null) {
    this.token = token;
  }

  async get<T>(path: string): Promise<T> {
    return this.request<T>("GET", path);
  }

  async send<T>(method: string, path: string, body?: unknown): Promise<T> {
    return this.request<T>(method, path, body);
  }

  private async request<T>(method: string, path: string, body?: unknown): Promise<T> {
    // The console logs who changed what: this page's changes are the dashboard's, not the API's.
    const headers: Record<string, string> = { "X-Maps-Client": "dashboard" };
    if (this.token) headers["Authorization"] = `Bearer ${this.token}`;
    if (body !== undefined) headers["Content-Type"] = "application/json";
    let response: Response;
    try {
      response = await fetch(path, { method, headers, body: body === undefined ? null : JSON.stringify(body) });
    } catch (error) {
      throw new ApiError(`the console did not answer (${String(error)})`, 0);
    }
    const text = await response.text();
    let data: unknown = null;
    try {
      data = text ? JSON.parse(text) : null;
    } catch {
      data = text;
    }
    if (!response.ok) throw new ApiError(errorMessage(data, response.status), response.status);
    return data as T;
  }
}

function errorMessage(data: unknown, status: number): string {
  if (data && typeof data === "object") {
    const record = data as Record<string, unknown>;
    if (typeof record["message"] === "string") return record["message"];
    const detail = record["detail"];
    if (typeof detail === "string") return detail;
    if (Array.isArray(detail) && detail[0] && typeof detail[0] === "object") {
      return String((detail[0] as Record<string, unknown>)["msg"] ?? `HTTP ${status}`);
    }
  }
  return `HTTP ${status}${typeof data === "string" && data ? `: ${data.slice(0, 120)}` : ""}`;
}

/** The one feedback line: the latest action's result, green or red, with its time. */
export function feedback(message: string, ok: boolean): void {
  const element = document.getElementById("feedback");
  if (!element) return;
  const time = new Date().toLocaleTimeString();
  element.textContent = `${time}  ${message}`;
  element.className = ok ? "ok" : "bad";
  element.dataset["ok"] = String(ok);
}

export function el<K extends keyof HTMLElementTagNameMap>(
  tag: K,
  props: Partial<Record<string, string>> = {},
  ...children: (Node | string)[]
): HTMLElementTagNameMap[K] {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(props)) {
    if (value === undefined) continue;
    if (key === "class") node.className = value;
    else if (key === "text") node.textContent = value;
    else node.setAttribute(key, value);
  }
  for (const child of children) node.append(child);
  return node;
}

/** The element with this id; a page without it is a bug, so this throws. */
export function $(id: string): HTMLElement {
  const node = document.getElementById(id);
  if (!node) throw new Error(`the page has no #${id}`);
  return node;
}

/** The operator's token: from the link (then removed from the address bar and kept for this
 * tab), or the one kept earlier; null for a viewer. */
export function takeToken(): string | null {
  const url = new URL(window.location.href);
  const given = url.searchParams.get("token");
  if (given) {
    sessionStorage.setItem("maps-token", given);
    url.searchParams.delete("token"); // keep it out of the address bar and screenshots
    history.replaceState(null, "", url.toString());
  }
  return given ?? sessionStorage.getItem("maps-token");
}
