// The tuning page (/tune): the tuning panel on a page of its own, until the dashboard has a
// place for it (mountTune works in any container).

import { $, Api, takeToken } from "./api.js";
import { mountTune } from "./tune.js";

const api = new Api(takeToken());
$("access").textContent = api.token ? "operator" : "viewer (no token: read only)";
mountTune($("tune"), api);
