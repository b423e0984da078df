// Glint's page at `/` (src/api/page.rs serves it): the controls of a scene
// and the views the API computes from it, refreshed 200 ms after the last
// change. Every number shown comes from the service's own routes:
//
//   POST /v1/render      the picture of a can (a PNG; a placeholder while the
//                        server has no such route and answers 404)
//   POST /v1/brdf        the BRDF in the plane of incidence at one wavelength
//   POST /v1/color       the radiance factor and the colour at one geometry
//   POST /v1/multiangle  the six aspecular angles and the flop index
//   POST /v1/difference  ΔE00 against a target the user types
//   POST /v1/fit         the scene fitted to an uploaded file of measurements
//                        (on demand only: a fit is far heavier than a preview)
//
// An error answer ({"error": {"code", "message", "field"}}) is shown next to
// the control its `field` names (see `controlFor`), never in an alert.
//
// For tests and tools: <body data-updates> counts the completed refreshes and
// <body data-busy> is "true" while one runs; each card's data-state is
// loading, ready, error or unavailable (the fit's: idle, fitting, ready or
// error; a fit is no refresh).
"use strict";

const $ = (id) => document.getElementById(id);
const SVG_NS = "http://www.w3.org/2000/svg";

/** Quiet time after the last change before the views are recomputed. */
const DEBOUNCE_MS = 200;
/** The curve's observation step, in degrees, on each side of the normal. */
const CURVE_STEP_DEG = 0.5;
/** The incidence of every multi-angle instrument (/v1/multiangle's own). */
const MULTIANGLE_INCIDENCE_DEG = 45;
/** The material option that sends a constant n + iκ. */
const CONSTANT = "constant";
/** The object of the picture: a can, as issue 11 asks. */
const CAN = { type: "cylinder", radius: 33, height: 115, center: [0, 0, 0], axis: [0, 0, 1] };
/** The camera of the picture: in front of the can, which fills most of it. */
const CAMERA = {
  projection: "perspective",
  position: [0, -300, 0],
  look_at: [0, 0, 0],
  up: [0, 0, 1],
  fov_deg: 30,
  width: 320,
  height: 320,
  samples_per_pixel: 1,
};

// ---------------------------------------------------------------------------
// Reading the controls into request bodies

/** The number in input `id`, or null when it is empty or not a number (the
 *  API then says what the field needs, next to the control). */
function num(id) {
  const v = $(id).valueAsNumber;
  return Number.isFinite(v) ? v : null;
}

function material() {
  const id = $("material").value;
  return id === CONSTANT ? { n: num("n"), k: num("k") } : { metal: id };
}

function roughness() {
  if ($("roughness-kind").value === "isotropic") return { m: num("m") };
  return {
    m_parallel: num("m-par"),
    m_perpendicular: num("m-perp"),
    stroke_azimuth_deg: num("stroke"),
  };
}

function varnish() {
  if (!$("varnish-on").checked) return null;
  const v = { index: num("varnish-index") };
  if (layerItems.length) v.layers = layerItems.map((item) => ({ optical_depth: item.depth.read() }));
  return v;
}

/** `print` of the scene: the inks in printing order, or null without one. */
function print() {
  if (!inkItems.length) return null;
  return {
    inks: inkItems.map((item) => {
      const ink = { name: item.name.value };
      if (item.kind.value === "opaque") ink.albedo = item.albedo.read();
      else ink.optical_depth = item.depth.read();
      ink.coverage = num(item.coverage.id);
      return ink;
    }),
  };
}

/** The picture's `artwork`: the separations uploaded, by their ink's name
 *  (null without one). */
function artwork() {
  const withFile = inkItems.filter((item) => item.separation);
  if (!withFile.length) return null;
  return Object.fromEntries(withFile.map((item) => [item.name.value, item.separation.base64]));
}

/** The scene's light for a request at `incidence`: an extended source spans
 *  the half-width on both sides of it, so that every request (the curve's,
 *  the spectrum's, the multi-angle set's at 45°) holds its incidence within
 *  the source, as the API requires. */
function light(incidence) {
  switch ($("light-type").value) {
    case "extended": {
      const half = num("half-width");
      const range = half === null || incidence === null ? null : [incidence - half, incidence + half];
      return { type: "extended", incidence_range_deg: range, weighting: $("weighting").value };
    }
    case "point":
      return { type: "point", distance: num("distance"), sample_radius: num("sample-radius") };
    default:
      return { type: "collimated" };
  }
}

function scene(incidence) {
  const s = {
    material: material(),
    roughness: roughness(),
    varnish: varnish(),
    model: $("model").value,
    light: light(incidence),
  };
  // Only with an ink: a scene without one stays the request it always was.
  const p = print();
  if (p) s.print = p;
  return s;
}

/** The picture's request: the scene without its `light` (a picture has its
 *  own `lights`), the can, and one collimated directional light ψ to the
 *  left of the camera around the can's axis, in the camera's horizontal
 *  plane (where a cylinder's mirror highlight is). Collimated whatever the
 *  source: an extended light's integral at every pixel takes tens of seconds,
 *  too long for a preview that follows the controls. */
function renderRequest() {
  const psi = num("incidence");
  const rest = scene(psi);
  delete rest.light;
  const r = ((psi === null ? 0 : psi) * Math.PI) / 180;
  const art = artwork();
  return {
    ...rest,
    ...(art ? { artwork: art } : {}),
    object: CAN,
    camera: CAMERA,
    lights: [
      {
        type: "directional",
        direction: [-Math.sin(r), -Math.cos(r), 0],
        irradiance: 1,
        illuminant: $("illuminant").value,
      },
    ],
    observer: $("observer").value,
    output: { color_space: "srgb", bit_depth: 8, exposure: num("exposure"), tone_map: $("tone-map").value },
  };
}

/** The body of each view's request, from the controls as they are now. */
function requests() {
  const psi = num("incidence");
  const colour = { illuminant: $("illuminant").value, observer: $("observer").value };
  return {
    // Observation 0…89° at azimuth 0 (the mirror side) and 180 (the
    // light's side): one scan, plotted as a signed angle −89…89°.
    brdf: {
      ...scene(psi),
      geometry: {
        incidence_deg: psi,
        observation_deg: { start: 0, stop: 89, step: CURVE_STEP_DEG },
        azimuth_deg: { start: 0, stop: 180, step: 180 },
      },
      wavelengths_nm: [num("wavelength")],
    },
    color: {
      ...scene(psi),
      geometry: [{ incidence_deg: psi, observation_deg: num("observation"), azimuth_deg: num("azimuth") }],
      ...colour,
      include_spectrum: true,
    },
    multiangle: { ...scene(MULTIANGLE_INCIDENCE_DEG), ...colour },
    render: renderRequest(),
  };
}

// ---------------------------------------------------------------------------
// Talking to the API

function headers(extra) {
  const h = { "Content-Type": "application/json", ...extra };
  const key = $("api-key").value.trim();
  if (key) h.Authorization = `Bearer ${key}`;
  return h;
}

function post(path, body, signal) {
  return fetch(path, { method: "POST", headers: headers(), body: JSON.stringify(body), signal });
}

/** The error of a non-2xx answer: the API's own body, or what the status
 *  says when the body is not one (a proxy's page, say). */
async function apiError(response) {
  let error = null;
  try {
    error = (await response.json()).error;
  } catch (_) {
    // Not JSON: the status alone.
  }
  return {
    status: response.status,
    code: (error && error.code) || `http_${response.status}`,
    message: (error && error.message) || `the server answered ${response.status} ${response.statusText}`,
    field: (error && error.field) || null,
  };
}

/** A failure of the request itself (the server is unreachable). */
function networkError(e) {
  return { status: 0, code: "network", message: `the server could not be reached (${e.message})`, field: null };
}

// ---------------------------------------------------------------------------
// Errors next to their controls

/** Control of each `data-field` token: a JSON path (`material.n`), or a
 *  path for one view only (`color:geometry.observation_deg`); and of each
 *  `data-field-exact`, one path that may hold spaces. */
const fieldControls = new Map();
/** The current error of each view (absent: none). */
const errors = new Map();

function indexFields() {
  // Again after every change of the layers and inks (added, removed, renamed,
  // renumbered): the map is rebuilt, each control's note made once.
  fieldControls.clear();
  for (const control of document.querySelectorAll("[data-field], [data-field-exact]")) {
    for (const token of (control.dataset.field || "").split(/\s+/)) if (token) fieldControls.set(token, control);
    // One field, spaces and all (`artwork.<ink name>`, a name being any text).
    if (control.dataset.fieldExact) fieldControls.set(control.dataset.fieldExact, control);
    if (document.getElementById(`${control.id}-error`)) continue;
    const field = control.closest(".field");
    const note = document.createElement("p");
    note.className = "field-error";
    note.id = `${control.id}-error`;
    note.hidden = true;
    field.append(note);
    control.setAttribute("aria-describedby", note.id);
  }
}

const visible = (el) => el.closest("[hidden]") === null;

/** `path` without its last member or index (`a.b[2]` → `a.b` → `a`). */
function parentPath(path) {
  const last = path.match(/(\[\d+\]|\.[^.[\]]*)$/);
  return last ? path.slice(0, path.length - last[0].length) : "";
}

/** The visible control an error of `view` belongs to, or null: the error's
 *  field as it is (`print.inks[1].coverage`, `artwork.cyan`), then without
 *  its indices (`geometry[0].incidence_deg` → `geometry.incidence_deg`),
 *  then each enclosing path likewise, first for the view, then for any view.
 *  A 401 belongs to the API key. */
function controlFor(view, error) {
  if (error.status === 401) return $("api-key");
  let path = error.field || "";
  while (path) {
    for (const p of [path, path.replace(/\[\d+\]/g, "")]) {
      for (const token of [`${view}:${p}`, p]) {
        const control = fieldControls.get(token);
        if (control && visible(control)) return control;
      }
    }
    path = parentPath(path);
  }
  return null;
}

/** A control's label: its <label>, or a group's (aria-labelledby). */
function labelOf(control) {
  const label = (control.labels && control.labels[0]) || document.getElementById(control.getAttribute("aria-labelledby"));
  return label ? label.textContent.trim() : control.id;
}

/** Shows every view's error next to its control (each message once). */
function showFieldErrors() {
  const byControl = new Map();
  for (const [view, error] of errors) {
    const control = controlFor(view, error);
    if (!control) continue;
    const messages = byControl.get(control) || new Set();
    messages.add(error.message);
    byControl.set(control, messages);
  }
  for (const control of fieldControls.values()) {
    const note = $(`${control.id}-error`);
    const messages = byControl.get(control);
    note.hidden = !messages;
    note.textContent = messages ? [...messages].join(" ") : "";
    if (messages) control.setAttribute("aria-invalid", "true");
    else control.removeAttribute("aria-invalid");
  }
}

/** Marks `card` failed by `error` (or clears it with null): the message in
 *  the card's status when no control owns it, else a pointer to the control. */
function setError(view, error) {
  if (error) errors.set(view, error);
  else errors.delete(view);
  showFieldErrors();
  if (!error) return;
  const card = $(`${view}-card`);
  card.dataset.state = "error";
  const control = controlFor(view, error);
  const status = $(`${view}-status`);
  const not = view === "fit" ? "Not fitted" : "Not updated";
  if (!control) {
    status.textContent = `${not}: ${error.message}`;
    return;
  }
  // A link to the control, whose note says what is wrong.
  const link = document.createElement("a");
  link.href = `#${control.id}`;
  link.textContent = labelOf(control);
  link.addEventListener("click", (e) => {
    e.preventDefault();
    control.focus();
  });
  status.replaceChildren(`${not}: see `, link, ".");
}

function setReady(view, text) {
  setError(view, null);
  $(`${view}-card`).dataset.state = "ready";
  $(`${view}-status`).textContent = text;
}

// ---------------------------------------------------------------------------
// Charts (inline SVG)

function svg(tag, attrs, parent) {
  const el = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, v);
  if (parent) parent.append(el);
  return el;
}

function text(parent, x, y, content, attrs) {
  const t = svg("text", { x, y, ...attrs }, parent);
  t.textContent = content;
  return t;
}

/** About `count` round tick values covering [lo, hi]. */
function ticks(lo, hi, count) {
  const span = hi - lo || 1;
  const raw = span / count;
  const power = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((f) => f * power).find((s) => s >= raw);
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(+v.toPrecision(12));
  return out;
}

function format(v) {
  if (v === 0) return "0";
  const a = Math.abs(v);
  if (a >= 1e4 || a < 1e-3) return v.toExponential(0).replace("e+", "e").replace(/-/g, "−");
  return String(+v.toPrecision(4)).replace(/-/g, "−");
}

const SUPERSCRIPT = { "-": "⁻", 0: "⁰", 1: "¹", 2: "²", 3: "³", 4: "⁴", 5: "⁵", 6: "⁶", 7: "⁷", 8: "⁸", 9: "⁹" };
const decade = (e) => `10${String(e).replace(/./g, (c) => SUPERSCRIPT[c])}`;

/**
 * Draws a line chart into `el`: `xs` and `ys` (equal lengths), on a linear
 * or (with `log`) a logarithmic y axis whose floor is six decades below the
 * peak, axes labelled `xLabel` and `yLabel`, vertical `marks` ({x, label,
 * kind}) and single `points` ({x, y, kind, title}) drawn over the line.
 * Replaces what was drawn before.
 */
function lineChart(el, { xs, ys, xDomain, xLabel, yLabel, log, marks = [], points: dots = [] }) {
  const W = 640, H = 320, L = 66, R = 14, T = 16, B = 46;
  el.replaceChildren();
  const [x0, x1] = xDomain;
  const peak = Math.max(...ys.filter(Number.isFinite), ...dots.map((d) => d.y).filter(Number.isFinite), 0);
  let y0, y1, yOf, yTicks;
  if (log) {
    const top = Math.ceil(Math.log10(peak > 0 ? peak : 1));
    const bottom = top - 6;
    y0 = 10 ** bottom;
    y1 = 10 ** top;
    yOf = (v) => T + ((top - Math.log10(Math.max(v, y0))) / (top - bottom)) * (H - T - B);
    yTicks = [];
    for (let e = bottom; e <= top; e++) yTicks.push(e);
  } else {
    y0 = 0;
    y1 = peak > 0 ? peak * 1.08 : 1;
    yOf = (v) => T + (1 - (v - y0) / (y1 - y0)) * (H - T - B);
    yTicks = ticks(y0, y1, 5);
  }
  const xOf = (v) => L + ((v - x0) / (x1 - x0)) * (W - L - R);

  const grid = svg("g", { class: "grid" }, el);
  const axes = svg("g", { class: "axes" }, el);
  for (const t of yTicks) {
    const v = log ? 10 ** t : t;
    const y = yOf(v);
    svg("line", { x1: L, x2: W - R, y1: y, y2: y }, grid);
    text(axes, L - 8, y + 4, log ? decade(t) : format(t), { "text-anchor": "end" });
  }
  for (const t of ticks(x0, x1, 8)) {
    const x = xOf(t);
    svg("line", { x1: x, x2: x, y1: T, y2: H - B }, grid);
    text(axes, x, H - B + 18, format(t), { "text-anchor": "middle" });
  }
  svg("rect", { class: "frame", x: L, y: T, width: W - L - R, height: H - T - B }, el);
  text(axes, (L + W - R) / 2, H - 8, xLabel, { "text-anchor": "middle", class: "label" });
  text(axes, 0, 0, yLabel, {
    "text-anchor": "middle",
    class: "label",
    transform: `translate(16 ${(T + H - B) / 2}) rotate(-90)`,
  });

  for (const mark of marks) {
    const x = xOf(mark.x);
    svg("line", { class: `mark ${mark.kind}`, x1: x, x2: x, y1: T, y2: H - B }, el);
    // The label on the side of the line with room for it.
    const right = x < L + 0.75 * (W - L - R);
    text(el, right ? x + 5 : x - 5, T + 14, mark.label, {
      class: `mark-label ${mark.kind}`,
      "text-anchor": right ? "start" : "end",
    });
  }

  const points = xs.map((x, i) => `${xOf(x).toFixed(2)},${yOf(ys[i]).toFixed(2)}`);
  const base = yOf(y0).toFixed(2);
  svg("path", { class: "area", d: `M${xOf(xs[0]).toFixed(2)},${base}L${points.join("L")}L${xOf(xs[xs.length - 1]).toFixed(2)},${base}Z` }, el);
  svg("path", { class: "curve", d: `M${points.join("L")}` }, el);
  for (const d of dots) {
    const dot = svg("circle", { class: `point ${d.kind}`, cx: xOf(d.x).toFixed(2), cy: yOf(d.y).toFixed(2), r: 4.5 }, el);
    if (d.title) svg("title", {}, dot).textContent = d.title;
  }
}

// ---------------------------------------------------------------------------
// The views

/** `v` with `digits` decimals, without the sign of a value that rounds to 0
 *  ("-0.00"). */
function fixed(v, digits) {
  const t = v.toFixed(digits);
  return /^-0\.?0*$/.test(t) ? t.slice(1) : t;
}

/** In-flight requests of the current refresh, cancelled by the next one. */
let inflight = null;
/** The last successful answers, redrawn without a request (the log toggle). */
let lastCurve = null;
/** The picture shown, and its object URL (revoked when replaced). */
let picture = null;
let pictureUrl = null;
/** The colour of the spectrum's geometry, for ΔE00. */
let lastLab = null;

async function updateCurve(body, signal) {
  const response = await post("v1/brdf", body, signal);
  if (!response.ok) return setError("brdf", await apiError(response));
  const answer = await response.json();
  // Azimuth 0 is the mirror side (+θ), 180 the light's side (−θ); θ = 0 is
  // in both, once.
  const points = answer.results
    .filter((r) => !(r.azimuth_deg === 180 && r.observation_deg === 0))
    .map((r) => ({ x: r.azimuth_deg === 180 ? -r.observation_deg : r.observation_deg, y: r.brdf[0], rs: r.varnish_specular }))
    .sort((a, b) => a.x - b.x);
  lastCurve = { points, incidence: body.geometry.incidence_deg, wavelength: answer.wavelengths_nm[0] };
  drawCurve();
  const plan = answer.plan || {};
  setReady("brdf", `${points.length} directions, ${(plan.compute_ms || 0).toFixed(1)} ms`);
}

function drawCurve() {
  if (!lastCurve) return;
  const { points, incidence, wavelength } = lastCurve;
  lineChart($("brdf-chart"), {
    xs: points.map((p) => p.x),
    ys: points.map((p) => p.y),
    xDomain: [-90, 90],
    xLabel: "signed observation angle (°): light's side ← 0 → mirror side",
    yLabel: "BRDF (1/sr)",
    log: $("log-scale").checked,
    marks: [
      { x: incidence, label: `mirror ${incidence}°`, kind: "mirror" },
      { x: -incidence, label: "light", kind: "light" },
    ],
  });
  const rs = points[0].rs;
  $("brdf-caption").textContent =
    `At ${wavelength} nm, incidence ${incidence}°.` +
    (rs ? ` The varnish's own mirror reflection (R_s = ${(rs[0] * 100).toFixed(2)} %) is a Dirac peak at the mirror direction, not part of the curve.` : "");
}

async function updateColor(body, signal) {
  const response = await post("v1/color", body, signal);
  if (!response.ok) {
    lastLab = null;
    return setError("color", await apiError(response));
  }
  const answer = await response.json();
  const r = answer.results[0];
  lineChart($("spectrum-chart"), {
    xs: answer.wavelengths_nm,
    ys: r.radiance_factor,
    xDomain: [answer.wavelengths_nm[0], answer.wavelengths_nm[answer.wavelengths_nm.length - 1]],
    xLabel: "wavelength (nm)",
    yLabel: "radiance factor β = π·BRDF",
    log: false,
  });
  $("color-swatch").style.background = r.srgb_hex;
  const rows = [
    ["Geometry", `${r.incidence_deg}° / ${r.observation_deg}° / φ ${r.azimuth_deg}°`],
    ["L* a* b*", r.lab.map((v) => fixed(v, 2)).join("  ")],
    ["L* C* h", r.lch.map((v) => fixed(v, 2)).join("  ")],
    ["X Y Z", r.xyz.map((v) => fixed(v, 2)).join("  ")],
    ["sRGB", `${r.srgb_hex}${r.in_gamut ? "" : " (outside the gamut, clipped)"}`],
    ["Light", `${answer.illuminant}, ${answer.observer.replace("_", " ")}°`],
  ];
  $("color-values").replaceChildren(
    ...rows.flatMap(([k, v]) => {
      const dt = document.createElement("dt");
      dt.textContent = k;
      const dd = document.createElement("dd");
      dd.textContent = v;
      return [dt, dd];
    }),
  );
  lastLab = r.lab;
  setReady("color", `${answer.wavelengths_nm.length} wavelengths`);
}

/** ΔE00 of the spectrum's colour against the target, when one is typed. */
async function updateDifference(signal) {
  const target = [num("target-l"), num("target-a"), num("target-b")];
  const out = $("de-result");
  if (!lastLab || target.some((v) => v === null)) {
    errors.delete("difference");
    showFieldErrors();
    out.textContent = lastLab ? "Type a target L* a* b* for ΔE00." : "";
    return;
  }
  const response = await post("v1/difference", { pairs: [{ lab1: lastLab, lab2: target }] }, signal);
  if (!response.ok) {
    errors.set("difference", await apiError(response));
    showFieldErrors();
    out.textContent = "";
    return;
  }
  errors.delete("difference");
  showFieldErrors();
  const d = (await response.json()).results[0];
  out.textContent = `ΔE00 = ${fixed(d.de2000, 2)} against the target (ΔE*ab = ${fixed(d.de76, 2)})`;
}

async function updateMultiangle(body, signal) {
  const response = await post("v1/multiangle", body, signal);
  if (!response.ok) return setError("multiangle", await apiError(response));
  const answer = await response.json();
  const items = answer.results.map((r) => {
    const li = document.createElement("li");
    li.dataset.aspecular = r.aspecular_deg;
    const swatch = document.createElement("div");
    swatch.className = "swatch";
    swatch.style.background = r.srgb_hex;
    if (r.lab[0] > 100) {
      swatch.classList.add("clipped");
      swatch.title = "brighter than white: shown clipped";
    }
    const angle = document.createElement("p");
    angle.className = "angle";
    angle.textContent = `γ ${r.aspecular_deg}°`;
    const lab = document.createElement("p");
    lab.className = "lab";
    ["L", "a", "b"].forEach((name, i) => {
      const span = document.createElement("span");
      span.className = `lab-${name.toLowerCase()}`;
      span.dataset.name = `${name}*`;
      span.textContent = fixed(r.lab[i], 2);
      lab.append(span);
    });
    li.append(swatch, angle, lab);
    return li;
  });
  $("multiangle-swatches").replaceChildren(...items);
  // null when the flop index is undefined; the note says why.
  $("flop-index").textContent =
    answer.flop_index === null ? `undefined (${answer.flop_index_note})` : fixed(answer.flop_index, 2);
  setReady("multiangle", `${answer.illuminant}, ${answer.observer.replace("_", " ")}°`);
}

async function updatePicture(body, signal) {
  const response = await post("v1/render", body, signal);
  const placeholder = $("render-placeholder");
  if (response.status === 404) {
    // No /v1/render on this server (yet): a placeholder, not an error.
    const error = await apiError(response);
    if (error.code === "not_found") {
      setError("render", null);
      $("render-img").hidden = true;
      placeholder.hidden = false;
      placeholder.textContent =
        "No picture: this server does not offer POST /v1/render (it answered 404). The curve, the spectrum and the multi-angle values below do not need it.";
      $("render-card").dataset.state = "unavailable";
      $("render-status").textContent = "Not available on this server";
      $("dl-png").disabled = true;
      return;
    }
    return setError("render", error);
  }
  if (!response.ok) return setError("render", await apiError(response));
  const blob = await response.blob();
  // Decoded off screen, then shown only if no newer refresh began meanwhile
  // (which would show its own).
  const url = URL.createObjectURL(blob);
  const decoded = new Image();
  decoded.src = url;
  try {
    await decoded.decode();
  } catch (_) {
    URL.revokeObjectURL(url);
    signal.throwIfAborted();
    return setError("render", { status: 200, code: "bad_image", message: "the server's picture is not an image this browser can show", field: null });
  }
  if (signal.aborted) {
    URL.revokeObjectURL(url);
    signal.throwIfAborted();
  }
  // The decoded image takes the place of the shown one (so it is loaded
  // the moment it appears).
  const shown = $("render-img");
  decoded.id = shown.id;
  decoded.alt = shown.alt;
  decoded.width = body.camera.width;
  decoded.height = body.camera.height;
  shown.replaceWith(decoded);
  if (pictureUrl) URL.revokeObjectURL(pictureUrl);
  picture = blob;
  pictureUrl = url;
  placeholder.hidden = true;
  $("dl-png").disabled = false;
  const plan = response.headers.get("X-Glint-Plan");
  let planText = plan || "";
  try {
    planText = JSON.stringify(JSON.parse(plan), null, 2);
  } catch (_) {
    // Not JSON: shown as it came.
  }
  $("render-plan").textContent = planText;
  setReady("render", `${body.camera.width} × ${body.camera.height} px`);
}

/** Recomputes every view from the controls; a change during it cancels it. */
async function refresh() {
  if (inflight) inflight.abort();
  const controller = new AbortController();
  inflight = controller;
  const { signal } = controller;
  document.body.dataset.busy = "true";
  const bodies = requests();
  showRequest();
  for (const view of ["render", "brdf", "color", "multiangle"]) $(`${view}-card`).dataset.state = "loading";
  const guard = (view, work) =>
    work.catch((e) => {
      if (e.name !== "AbortError") setError(view, networkError(e));
    });
  await Promise.all([
    guard("render", updatePicture(bodies.render, signal)),
    guard("brdf", updateCurve(bodies.brdf, signal)),
    guard("color", updateColor(bodies.color, signal).then(() => updateDifference(signal))),
    guard("multiangle", updateMultiangle(bodies.multiangle, signal)),
  ]);
  if (signal.aborted) return;
  inflight = null;
  document.body.dataset.busy = "false";
  document.body.dataset.updates = String(Number(document.body.dataset.updates) + 1);
}

let timer = null;
/** What the last scheduled refresh computes: a change event that follows an
 *  input event (or a box that loses focus) changes nothing, and is skipped. */
let scheduled = null;

/** Refreshes the views `DEBOUNCE_MS` after the last call, unless the
 *  requests are those already scheduled (`force`: even then). */
function schedule(force) {
  const key = JSON.stringify([requests(), num("target-l"), num("target-a"), num("target-b")]);
  if (key === scheduled && !force) return;
  scheduled = key;
  clearTimeout(timer);
  document.body.dataset.busy = "true";
  timer = setTimeout(refresh, DEBOUNCE_MS);
}

// ---------------------------------------------------------------------------
// Downloads

function save(blob, filename) {
  const url = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = url;
  a.download = filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 60000);
}

/** Downloads view `view`'s answer in `format` (the same request as shown). */
async function downloadAnswer(view, format, filename) {
  const status = $("downloads-status");
  status.textContent = `Preparing ${filename}…`;
  try {
    const response = await post(`v1/${view}?format=${format}`, requests()[view]);
    if (!response.ok) {
      const error = await apiError(response);
      status.textContent = `${filename} failed: ${error.message}`;
      return;
    }
    save(await response.blob(), filename);
    status.textContent = `Saved ${filename}.`;
  } catch (e) {
    status.textContent = `${filename} failed: ${networkError(e).message}`;
  }
}

const shellQuote = (s) => `'${s.replace(/'/g, `'\\''`)}'`;

/** The selected request as a curl command (the body in a here-document). */
function curlCommand(view, body) {
  const url = new URL(`v1/${view}`, document.baseURI).href;
  const lines = [`curl -sS -X POST ${shellQuote(url)} \\`, "  -H 'Content-Type: application/json' \\"];
  if ($("api-key").value.trim()) lines.push('  -H "Authorization: Bearer $GLINT_API_KEY" \\');
  if (view === "render") lines.push("  -o glint-render.png \\");
  lines.push("  --data-binary @- <<'JSON'", JSON.stringify(body, null, 2), "JSON");
  return lines.join("\n");
}

function showRequest() {
  const view = $("request-kind").value;
  $("request-text").textContent = curlCommand(view, requests()[view]);
}

function wireDownloads() {
  $("dl-color-cgats").addEventListener("click", () => downloadAnswer("color", "cgats", "glint-color.cgats"));
  $("dl-multiangle-cgats").addEventListener("click", () => downloadAnswer("multiangle", "cgats", "glint-multiangle.cgats"));
  $("dl-brdf-npy").addEventListener("click", () => downloadAnswer("brdf", "npy", "glint-brdf.npy"));
  // The picture shown, as it came (the policy forbids fetching a blob: URL).
  $("dl-png").addEventListener("click", () => picture && save(picture, "glint-render.png"));
  $("request-kind").addEventListener("change", showRequest);
  $("dl-json").addEventListener("click", () => {
    const view = $("request-kind").value;
    const json = JSON.stringify(requests()[view], null, 2) + "\n";
    save(new Blob([json], { type: "application/json" }), `glint-${view}.json`);
  });
  $("dl-curl").addEventListener("click", () => {
    const view = $("request-kind").value;
    const sh = `#!/bin/sh\n${curlCommand(view, requests()[view])}\n`;
    save(new Blob([sh], { type: "text/x-shellscript" }), `glint-${view}.sh`);
  });
  $("copy-curl").addEventListener("click", async () => {
    const status = $("downloads-status");
    try {
      await navigator.clipboard.writeText($("request-text").textContent);
      status.textContent = "Copied the curl command.";
    } catch (_) {
      status.textContent = "The browser refused the clipboard: select the command below and copy it.";
    }
  });
}

// ---------------------------------------------------------------------------
// Fit to measurements: POST /v1/fit on an uploaded file, run when asked (it
// evaluates the scene thousands of times: no preview follows the controls)

/** The aspecular angles /v1/fit predicts that a multi-angle instrument does
 *  not measure: too near the mirror direction. */
const NEAR_SPECULAR_DEG = [5, 10];
/** Names of the fitted parameters (the answer's keys) beyond `metal`. */
const FIT_PARAMETER_LABELS = {
  m: "Slope rms m",
  m_parallel: "Along the strokes m∥",
  m_perpendicular: "Across the strokes m⊥",
  stroke_azimuth_deg: "Stroke azimuth σ (°)",
  varnish_index: "Varnish refractive index",
  n_scale: "n scale",
  k_scale: "κ scale",
};

/** The file chosen, {name, kind, measurements} (the request's), or null. */
let fitFile = null;
/** The running fit's AbortController, or null. */
let fitting = null;
/** The last fit sent ({request}) and, once it answered, its `answer`. */
let lastFit = null;
/** The viewing controls the user has set (`illuminant`, `observer`): only
 *  those are sent with a fit (see `fitRequest`). The page never sets one by
 *  an event, so only the user's own changes reach the form's listener. */
const viewingChosen = new Set();

/** How the file `name` holding `text` is sent: by its extension, else by its
 *  first character. */
function fileKind(name, text) {
  const extension = (/\.([^.]*)$/.exec(name) || ["", ""])[1].toLowerCase();
  if (extension === "cgats" || extension === "txt") return "cgats";
  if (extension === "cxf" || extension === "xml") return "cxf";
  if (extension === "json") return "json";
  const first = text.trimStart()[0];
  if (first === "<") return "cxf";
  return first === "[" || first === "{" ? "json" : "cgats";
}

/** The request's `measurements` of a file: a document as it is (the server
 *  reads it and says what is wrong, next to the upload), a JSON list parsed
 *  here (or the `measurements` of a JSON fit request, e.g. one downloaded). */
function measurementsOf(kind, text) {
  if (kind !== "json") return { [kind]: text };
  const parsed = JSON.parse(text);
  const isRequest = parsed !== null && typeof parsed === "object" && !Array.isArray(parsed) && "measurements" in parsed;
  return isRequest ? parsed.measurements : parsed;
}

const FILE_KINDS = { cgats: "sent as CGATS", cxf: "sent as CxF3", json: "sent as a JSON list" };

async function readFitFile() {
  const input = $("fit-file");
  const chosen = input.files[0];
  fitFile = null;
  clearFitError();
  showFitInputs();
  if (!chosen) return;
  let text;
  try {
    text = await chosen.text();
  } catch (e) {
    return setError("fit", fileError(`${chosen.name} could not be read: ${e.message}`));
  }
  // Another file chosen meanwhile: that one's reading counts.
  if (input.files[0] !== chosen) return;
  const kind = fileKind(chosen.name, text);
  try {
    fitFile = { name: chosen.name, kind, measurements: measurementsOf(kind, text) };
  } catch (e) {
    setError("fit", fileError(`${chosen.name} is not JSON: ${e.message}`));
  }
  showFitInputs();
}

/** An error of the file found here, shown as the API's would be. */
function fileError(message) {
  return { status: 0, code: "bad_file", message, field: "measurements" };
}

/** The free parameters checked, of those shown (the roughness's by its kind). */
function fitFree() {
  return [...document.querySelectorAll("#fit-free input[type=checkbox]")]
    .filter((box) => box.checked && visible(box))
    .map((box) => box.value);
}

/** The /v1/fit request of the inputs: the page's scene as the start (its
 *  light at the instruments' 45°), the parameters checked, the file's
 *  measurements; `metal` free means among every metal (no `metals`).
 *  The viewing: an illuminant or observer the user has set on the page is
 *  sent, one left as the page loaded is not, so that a file naming its own
 *  (CGATS's ILLUMINATION_NAME and OBSERVER_ANGLE) is fitted under the viewing
 *  its values were measured in; a file naming none then gets the API's
 *  default, D50 and 2°, which are the page's defaults too. */
function fitRequest() {
  const body = {
    scene: scene(MULTIANGLE_INCIDENCE_DEG),
    free: fitFree(),
    measurements: fitFile ? fitFile.measurements : null,
  };
  for (const id of ["illuminant", "observer"]) if (viewingChosen.has(id)) body[id] = $(id).value;
  return body;
}

/** The fit's error with its field as the page's controls name it: the
 *  scene's (`scene.roughness.m`) are those of every view (`roughness.m`),
 *  in the message too, which is then the views' own (shown once). */
function fitError(error) {
  if (!error.field || !error.field.startsWith("scene.")) return error;
  const field = error.field.slice("scene.".length);
  return { ...error, field, message: error.message.split(error.field).join(field) };
}

/** Forgets the last fit's error (its inputs changed); its results stay. */
function clearFitError() {
  if (!errors.has("fit")) return;
  setError("fit", null);
  const answered = Boolean(lastFit && lastFit.answer);
  $("fit-card").dataset.state = answered ? "ready" : "idle";
  $("fit-status").textContent = answered ? "The last fit's results" : "Not fitted yet";
}

/** Enables what the fit's state allows and shows the roughness's choices. */
function showFitInputs() {
  const brushed = $("roughness-kind").value === "brushed";
  $("fit-free-isotropic").hidden = brushed;
  $("fit-free-brushed").hidden = !brushed;
  // While a fit runs its inputs stay as sent; the button stops it.
  const running = fitting !== null;
  for (const input of $("fit-inputs").querySelectorAll("input")) input.disabled = running;
  $("fit-run").textContent = running ? "Stop the fit" : "Fit";
  $("fit-file-name").textContent = fitFile
    ? `${fitFile.name}, ${FILE_KINDS[fitFile.kind]}.`
    : "No file: a multi-angle instrument's export (CGATS.17 or CxF3), or a JSON list of measurements.";
  const answered = Boolean(lastFit && lastFit.answer);
  $("fit-use").disabled = running || !answered;
  $("dl-fit-answer").disabled = !answered;
  $("dl-fit-json").disabled = !lastFit;
  $("dl-fit-curl").disabled = !lastFit;
}

/** The Fit button: starts a fit, or stops the one running. The server may
 *  finish the abandoned one (within its time limit); its answer is dropped. */
async function runFit() {
  if (fitting) return fitting.abort();
  if (!fitFile) return setError("fit", fileError("Choose a file of measurements first."));
  const request = fitRequest();
  const controller = new AbortController();
  fitting = controller;
  lastFit = { request, answer: lastFit && lastFit.answer };
  setError("fit", null);
  $("fit-card").dataset.state = "fitting";
  $("fit-status").textContent = "Fitting…";
  const started = performance.now();
  const seconds = () => ((performance.now() - started) / 1000).toFixed(0);
  const elapsed = $("fit-elapsed");
  elapsed.textContent = "0 s";
  const ticking = setInterval(() => (elapsed.textContent = `${seconds()} s`), 1000);
  showFitInputs();
  try {
    const response = await post("v1/fit", request, controller.signal);
    if (!response.ok) setError("fit", fitError(await apiError(response)));
    else showFit(request, await response.json(), performance.now() - started);
  } catch (e) {
    if (e.name !== "AbortError") setError("fit", networkError(e));
    else {
      $("fit-card").dataset.state = lastFit.answer ? "ready" : "idle";
      $("fit-status").textContent = `Stopped after ${seconds()} s`;
    }
  } finally {
    clearInterval(ticking);
    elapsed.textContent = "";
    fitting = null;
    showFitInputs();
  }
}

/** A ΔE00 (or a spectral RMS) with two decimals, or two significant digits
 *  below 1 (a good fit's are hundredths or less). */
function residualText(v) {
  if (v >= 1 || v === 0) return fixed(v, 2);
  return fixed(v, Math.min(12, 1 - Math.floor(Math.log10(v))));
}

/** A fitted value with its uncertainty: both to the uncertainty's second
 *  significant digit; without one, why (the API's note). */
function parameterText(p) {
  if (typeof p.uncertainty === "number" && p.uncertainty > 0) {
    const digits = Math.max(0, Math.min(12, 1 - Math.floor(Math.log10(p.uncertainty))));
    return `${fixed(p.value, digits)} ± ${fixed(p.uncertainty, digits)}`;
  }
  return `${format(p.value)} (uncertainty ${p.uncertainty_note || "none"})`;
}

function parameterLabel(name) {
  const layer = /^layer_optical_depth_(\d+)nm$/.exec(name);
  if (layer) return `Layer τ, coefficient at ${layer[1]} nm`;
  return FIT_PARAMETER_LABELS[name] || name;
}

/** The name of metal `id` as the material list gives it. */
function metalName(id) {
  const option = [...$("material").options].find((o) => o.value === id);
  return option ? option.textContent : id;
}

/** The fitted scene's material, as text. */
function materialText(material) {
  if (material.metal) return metalName(material.metal);
  if (typeof material.n === "number") return `n + iκ = ${format(material.n)} + ${format(material.k)}i`;
  return "a table of n and κ (the metal's, scaled)";
}

/** A <dl>'s rows from [term, description, attributes of the dd] lists. */
function definitions(rows) {
  return rows.flatMap(([term, description, attrs = {}]) => [make("dt", { text: term }), make("dd", { ...attrs, text: description })]);
}

function showFitSummary(request, answer) {
  const de = answer.de2000 || answer.spectral_rms;
  const deName = answer.de2000 ? "ΔE00" : "Spectral RMS";
  const metal = answer.scene.material.metal;
  const rows = [
    ["Material", materialText(answer.scene.material), { id: "fit-metal", "data-metal": metal || null }],
    [
      deName,
      `rms ${residualText(de.rms)}, mean ${residualText(de.mean)}, max ${residualText(de.max)}`,
      { id: "fit-de", "data-max": residualText(de.max) },
    ],
    [
      "Ended",
      `${answer.converged ? "converged" : "not converged"}: ${answer.termination} (${answer.iterations} iterations, ${answer.evaluations} evaluations, ${answer.starts} starts)`,
      { id: "fit-termination" },
    ],
    ["Viewing", `${answer.illuminant}, ${answer.observer.replace("_", " ")}°${request.illuminant || request.observer ? "" : " (the file's, or the default)"}`],
  ];
  const tried = (answer.metals_tried || []).filter((t) => typeof t.rms === "number").sort((a, b) => a.rms - b.rms);
  if (tried.length > 1) {
    const next = tried.find((t) => t.metal !== metal) || tried[1];
    rows.push(["Metals tried", `${answer.metals_tried.length}; the next best ${metalName(next.metal)}, RMS ${residualText(next.rms)}`]);
  }
  $("fit-summary").replaceChildren(...definitions(rows));
  const parameters = Object.entries(answer.parameters).filter(([name]) => name !== "metal");
  $("fit-parameters").replaceChildren(
    ...definitions(parameters.map(([name, p]) => [parameterLabel(name), parameterText(p), { "data-parameter": name }])),
  );
}

function showResiduals(answer) {
  const spectral = !answer.de2000;
  $("fit-residual-kind").textContent = spectral ? "RMS β" : "ΔE00";
  const lab = (v) => (v ? v.map((x) => fixed(x, 2)) : ["–", "–", "–"]);
  $("fit-residuals").replaceChildren(
    ...answer.residuals.map((r) =>
      make(
        "tr",
        {},
        make("th", { scope: "row", text: r.name }),
        make("td", { text: fixed(r.aspecular_deg, 1) }),
        make("td", { text: fixed(r.azimuth_deg, 1) }),
        ...lab(r.measured_lab).map((v) => make("td", { text: v })),
        ...lab(r.predicted_lab).map((v) => make("td", { text: v })),
        make("td", { text: residualText(spectral ? r.spectral_rms : r.de2000) }),
      ),
    ),
  );
}

/** L* over γ: the prediction's eight angles as the line (5° and 10°, which
 *  no instrument measures, hollow and marked), the measurements as points
 *  (hollow when in another plane than the prediction's: 45°, its azimuth). */
function showFitChart(answer) {
  const { predicted, residuals } = answer;
  const inPlane = (r) => r.incidence_deg === predicted.incidence_deg && r.azimuth_deg === predicted.azimuth_deg;
  const measured = residuals.filter((r) => r.measured_lab);
  const xs = predicted.results.map((r) => r.aspecular_deg);
  const all = [...xs, ...measured.map((r) => r.aspecular_deg)];
  lineChart($("fit-chart"), {
    xs,
    ys: predicted.results.map((r) => r.lab[0]),
    xDomain: [Math.min(...all) - 5, Math.max(...all) + 5],
    xLabel: `aspecular angle γ (°), at ${predicted.incidence_deg}° incidence`,
    yLabel: "L*",
    log: false,
    marks: NEAR_SPECULAR_DEG.map((x, i) => ({ x, label: i ? "beyond the instrument" : "", kind: "beyond" })),
    points: [
      ...predicted.results.map((r) => ({
        x: r.aspecular_deg,
        y: r.lab[0],
        kind: NEAR_SPECULAR_DEG.includes(r.aspecular_deg) ? "predicted beyond" : "predicted",
        title: `γ ${r.aspecular_deg}°: L* ${fixed(r.lab[0], 2)} predicted`,
      })),
      ...measured.map((r) => ({
        x: r.aspecular_deg,
        y: r.measured_lab[0],
        kind: inPlane(r) ? "measured" : "measured other-plane",
        title: `${r.name}: L* ${fixed(r.measured_lab[0], 2)} measured, ${fixed(r.predicted_lab[0], 2)} predicted`,
      })),
    ],
  });
  $("fit-chart-caption").textContent =
    `L* measured (points${measured.every(inPlane) ? "" : "; hollow: another plane"}) and predicted by the fitted scene (the line, at φ ${predicted.azimuth_deg}°), ` +
    `flop index ${predicted.flop_index === null ? "undefined" : fixed(predicted.flop_index, 2)}. 5° and 10° from the mirror (hollow) are beyond a multi-angle instrument.`;
}

function showFit(request, answer, ms) {
  lastFit = { request, answer };
  showFitSummary(request, answer);
  showResiduals(answer);
  showFitChart(answer);
  for (const id of ["fit-results", "fit-plot", "fit-table"]) $(id).hidden = false;
  $("fit-use-note").textContent = "";
  setReady("fit", `${answer.residuals.length} measurements, ${(ms / 1000).toFixed(1)} s`);
}

/** Shows the fitted material; what the controls cannot hold, as a sentence. */
function loadMaterial(material) {
  if (material.metal) {
    if (![...$("material").options].some((o) => o.value === material.metal))
      return `The metal ${material.metal} is not in the page's list of metals: the material is unchanged.`;
    $("material").value = material.metal;
    return null;
  }
  if (typeof material.n === "number" && typeof material.k === "number") {
    $("material").value = CONSTANT;
    setBox($("n"), material.n);
    setBox($("k"), material.k);
    return null;
  }
  return "The fitted material is a table of n and κ (the metal's, scaled), which the material control cannot hold: it is unchanged (the fit's answer, downloaded, has the table).";
}

function loadRoughness(r) {
  if (typeof r.m === "number") {
    $("roughness-kind").value = "isotropic";
    setBox($("m"), r.m);
    return;
  }
  $("roughness-kind").value = "brushed";
  setBox($("m-par"), r.m_parallel);
  setBox($("m-perp"), r.m_perpendicular);
  setBox($("stroke"), typeof r.stroke_azimuth_deg === "number" ? r.stroke_azimuth_deg : 0);
}

/** Shows the fitted varnish and its layers (the page's own layers are part
 *  of it: the fit adds its layer after them); what the controls cannot
 *  hold, as sentences. */
function loadVarnish(v) {
  $("varnish-on").checked = Boolean(v);
  if (!v) return [];
  const notes = [];
  if (typeof v.index === "number") setBox($("varnish-index"), v.index);
  else notes.push("The varnish's index is not a constant, which the page cannot show: it is unchanged.");
  const layers = v.layers || [];
  clearLayers();
  layers.slice(0, MAX_LAYERS).forEach((layer, i) => {
    const thinned = addLayer(layer.optical_depth);
    if (thinned)
      notes.push(
        `Layer ${i + 1}'s table of ${thinned.of} wavelengths is shown as ${thinned.rows} rows (linear in between), ` +
          `its τ up to ${format(thinned.off)} from the fitted table's.`,
      );
  });
  if (layers.length > MAX_LAYERS) notes.push(`The page holds ${MAX_LAYERS} layers; the fitted scene has ${layers.length}.`);
  return notes;
}

/** Loads the fitted scene into the controls, so that every view shows the
 *  fitted surface: its material, roughness and varnish with its layers (what
 *  a fit changes; the light, the model and the inks are the page's, which
 *  the fit started from), and the viewing it was fitted under (the
 *  instrument's, so that the swatches compare with the file). */
function useFittedScene() {
  if (!lastFit || !lastFit.answer) return;
  const { scene: fitted, illuminant, observer } = lastFit.answer;
  const notes = [loadMaterial(fitted.material), loadRoughness(fitted.roughness), ...loadVarnish(fitted.varnish)].filter(Boolean);
  // Not the user's choice: a later fit still lets its file's viewing win.
  $("illuminant").value = illuminant;
  $("observer").value = observer;
  showSections();
  schedule();
  $("fit-use-note").textContent = notes.length
    ? `Loaded, but: ${notes.join(" ")}`
    : "Loaded: the picture, the curve and the swatches show the fitted surface.";
}

function wireFit() {
  $("fit-file").addEventListener("change", readFitFile);
  $("fit-free").addEventListener("change", clearFitError);
  $("fit-run").addEventListener("click", runFit);
  $("fit-use").addEventListener("click", useFittedScene);
  $("dl-fit-answer").addEventListener("click", () => {
    const json = JSON.stringify(lastFit.answer, null, 2) + "\n";
    save(new Blob([json], { type: "application/json" }), "glint-fit-answer.json");
  });
  // The request of the last fit sent (which the answer shown is of, unless
  // that one failed or was stopped).
  $("dl-fit-json").addEventListener("click", () => {
    const json = JSON.stringify(lastFit.request, null, 2) + "\n";
    save(new Blob([json], { type: "application/json" }), "glint-fit.json");
  });
  $("dl-fit-curl").addEventListener("click", () => {
    const sh = `#!/bin/sh\n${curlCommand("fit", lastFit.request)}\n`;
    save(new Blob([sh], { type: "text/x-shellscript" }), "glint-fit.sh");
  });
  showFitInputs();
}

// ---------------------------------------------------------------------------
// Absorbing layers and inks: lists the user adds to and removes from

/** The layers under the varnish and the inks, in order: each
 *  { root, key, ... } with its controls (see `addLayer`, `addInk`). */
const layerItems = [];
const inkItems = [];
const MAX_LAYERS = 16;
const MAX_INKS = 8;
/** The most rows a spectrum's table editor holds (a short table to type). */
const MAX_TABLE_ROWS = 16;
/** A new spectrum's wavelengths: the colour grid's ends and two between. */
const TABLE_NM = [380, 500, 600, 780];
/** Makes each new control's id unique (never reused after a removal). */
let nextKey = 1;

/** An element `tag` with `attrs` (`text`: its text) and `children`. */
function make(tag, attrs = {}, ...children) {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "text") el.textContent = v;
    else if (v !== false && v !== null && v !== undefined) el.setAttribute(k, v === true ? "" : v);
  }
  el.append(...children);
  return el;
}

/** A number box with a visible label and a slider (a `.field`). */
function sliderField(id, label, { min, max, step, value, sliderMax }) {
  const box = make("input", { id, type: "number", min, max, step, value });
  const range = make("input", { id: `${id}-range`, type: "range", min, max: sliderMax, step, "data-for": id });
  const field = make(
    "div",
    { class: "field" },
    make("label", { for: id, text: label }),
    make("div", { class: "slider" }, make("label", { for: range.id, class: "visually-hidden", text: `${label}, slider` }), range, box),
  );
  wireSlider(range, box);
  return { field, box };
}

/**
 * A spectral value edited as a constant (a slider and a box) or as a table
 * of wavelength/value rows: `read()` gives the number or
 * {wavelengths_nm, values} the API takes, `write(value)` shows one;
 * `fields(path)` names its controls for the errors of `path`.
 */
function spectrumEditor(id, label, { max, sliderMax, step, value, table }) {
  const form = make(
    "select",
    { id: `${id}-form` },
    make("option", { value: "constant", text: "Constant" }),
    make("option", { value: "table", text: "Spectrum (a table)" }),
  );
  const constant = sliderField(id, `${label}, constant`, { min: 0, max, step, value, sliderMax });
  const rows = make("div", { class: "rows", role: "group", "aria-label": `${label} by wavelength` });
  const head = make("div", { class: "row head", "aria-hidden": "true" }, make("span", { text: "λ (nm)" }), make("span", { text: label }));
  const more = make("button", { type: "button", id: `${id}-more`, text: "Add a row" });
  const fewer = make("button", { type: "button", id: `${id}-fewer`, text: "Remove the last row" });
  const tableBox = make("div", { class: "table" }, head, rows, make("div", { class: "buttons small" }, more, fewer));
  let count = 0;
  const addRow = (nm, v) => {
    count++;
    const n = rows.children.length + 1;
    const w = make("input", { id: `${id}-nm-${count}`, type: "number", min: 1, step: 10, value: nm });
    const x = make("input", { id: `${id}-v-${count}`, type: "number", min: 0, max, step, value: v });
    rows.append(
      make(
        "div",
        { class: "row" },
        make("div", { class: "field" }, make("label", { for: w.id, class: "visually-hidden", text: `${label}, row ${n}: wavelength (nm)` }), w),
        make("div", { class: "field" }, make("label", { for: x.id, class: "visually-hidden", text: `${label}, row ${n}: value` }), x),
      ),
    );
  };
  TABLE_NM.forEach((nm, i) => addRow(nm, table[i]));
  const rowCount = () => {
    more.disabled = rows.children.length >= MAX_TABLE_ROWS;
    fewer.disabled = rows.children.length <= 2;
  };
  more.addEventListener("click", () => {
    const last = rows.lastElementChild.querySelectorAll("input");
    addRow(last[0].valueAsNumber + 50, last[1].value);
    rowCount();
    rows.lastElementChild.querySelector("input").focus();
    changedItems();
  });
  fewer.addEventListener("click", () => {
    rows.lastElementChild.remove();
    rowCount();
    fewer.disabled ? more.focus() : fewer.focus();
    changedItems();
  });
  rowCount();
  const root = make(
    "div",
    { class: "editor" },
    make("div", { class: "field" }, make("label", { for: form.id, text: label }), form),
    constant.field,
    tableBox,
  );
  const inputs = () => [...rows.children].map((row) => row.querySelectorAll("input"));
  return {
    root,
    read() {
      if (form.value === "constant") return num(constant.box.id);
      const cells = inputs().map(([w, x]) => [w.valueAsNumber, x.valueAsNumber]);
      const n = (v) => (Number.isFinite(v) ? v : null);
      return { wavelengths_nm: cells.map((c) => n(c[0])), values: cells.map((c) => n(c[1])) };
    },
    /** Shows `value` as `read` gives it (a fitted scene's, say). A table of
     *  more rows than the editor holds is thinned (`thinTable`): returns
     *  {rows, of, off} then, how far the rows shown are from it; else null. */
    write(value) {
      if (typeof value === "number") {
        form.value = "constant";
        setBox(constant.box, value);
        return null;
      }
      form.value = "table";
      const { keep, off } = thinTable(value.wavelengths_nm, value.values, MAX_TABLE_ROWS);
      rows.replaceChildren();
      for (const i of keep) addRow(value.wavelengths_nm[i], value.values[i]);
      rowCount();
      return keep.length < value.values.length ? { rows: keep.length, of: value.values.length, off } : null;
    },
    /** Shows the chosen form and names the controls of `path` (the whole
     *  value on the box, or on the form's select with a table, whose rows
     *  own their entries); `extra` are further fields for the select. */
    fields(path, extra = "") {
      const isTable = form.value === "table";
      constant.field.hidden = isTable;
      tableBox.hidden = !isTable;
      constant.box.dataset.field = path;
      form.dataset.field = `${extra} ${isTable ? path : ""}`.trim();
      inputs().forEach(([w, x], i) => {
        w.dataset.field = `${path}.wavelengths_nm[${i}]`;
        x.dataset.field = `${path}.values[${i}]`;
      });
    },
  };
}

/** An item's head: its title and its remove button. */
function itemHead(key, onRemove) {
  const title = make("h4", { id: `${key}-title` });
  const remove = make("button", { type: "button", id: `${key}-remove`, class: "remove", text: "Remove" });
  remove.addEventListener("click", onRemove);
  return { head: make("div", { class: "item-head" }, title, remove), title, remove };
}

/** The rows that show a table (wavelengths `ws`, values `vs`) in at most
 *  `max` rows: both ends, then, again and again, the entry farthest from the
 *  line through the rows kept (the API reads a table linearly in between).
 *  `off`: the largest difference left (0 when the rows are the table). */
function thinTable(ws, vs, max) {
  const keep = vs.length <= max ? vs.map((_, i) => i) : [0, vs.length - 1];
  const gap = (i) => {
    const k = keep.findIndex((j) => j >= i);
    if (keep[k] === i) return 0;
    const [a, b] = [keep[k - 1], keep[k]];
    return Math.abs(vs[i] - (vs[a] + ((ws[i] - ws[a]) / (ws[b] - ws[a])) * (vs[b] - vs[a])));
  };
  const farthest = () => vs.reduce((far, _, i) => (gap(i) > far.off ? { i, off: gap(i) } : far), { i: -1, off: 0 });
  for (let far = farthest(); keep.length < max && far.off > 1e-12; far = farthest()) {
    keep.push(far.i);
    keep.sort((a, b) => a - b);
  }
  return { keep, off: farthest().off };
}

/** Adds a layer under the varnish, of optical depth `depth` (a number or a
 *  table, as the API takes it: a fitted scene's) or else the editor's
 *  default, which then takes the focus (the user asked for it). Returns what
 *  the editor's `write` says. */
function addLayer(depth) {
  if (layerItems.length >= MAX_LAYERS) return null;
  const key = `layer-${nextKey++}`;
  const editor = spectrumEditor(`${key}-depth`, "Optical depth τ", {
    max: 1000,
    sliderMax: 3,
    step: 0.01,
    value: 0.3,
    // A yellow lacquer: absorbs the blue.
    table: [1.4, 0.25, 0.05, 0.02],
  });
  const item = { key, depth: editor };
  const { head, title, remove } = itemHead(key, () => removeItem(layerItems, item, $("add-layer")));
  Object.assign(item, { title, remove, root: make("li", { class: "item", id: key }, head, editor.root) });
  const written = depth === undefined ? null : editor.write(depth);
  layerItems.push(item);
  $("layers").append(item.root);
  changedItems();
  if (depth === undefined) editor.root.querySelector("select").focus();
  return written;
}

/** Removes every layer (before a fitted scene's are shown). */
function clearLayers() {
  for (const item of layerItems.splice(0)) item.root.remove();
}

/** A name no ink has yet. */
function freshInkName() {
  for (let i = 1; ; i++) {
    const name = `ink ${i}`;
    if (!inkItems.some((item) => item.name.value === name)) return name;
  }
}

function addInk() {
  if (inkItems.length >= MAX_INKS) return;
  const key = `ink-${nextKey++}`;
  const name = make("input", { id: `${key}-name`, type: "text", value: freshInkName(), maxlength: 64, spellcheck: "false", autocomplete: "off" });
  const kind = make(
    "select",
    { id: `${key}-kind` },
    make("option", { value: "transparent", text: "Transparent (an optical depth)" }),
    make("option", { value: "opaque", text: "Opaque (an albedo, like a white)" }),
  );
  const depth = spectrumEditor(`${key}-depth`, "Optical depth τ", {
    max: 1000,
    sliderMax: 3,
    step: 0.01,
    value: 0.5,
    // A cyan: absorbs the red.
    table: [0.05, 0.1, 0.9, 1.1],
  });
  const albedo = spectrumEditor(`${key}-albedo`, "Albedo ρ", {
    max: 1,
    sliderMax: 1,
    step: 0.01,
    value: 0.85,
    table: [0.8, 0.85, 0.85, 0.85],
  });
  const coverage = sliderField(`${key}-coverage`, "Coverage (0–1)", { min: 0, max: 1, step: 0.01, value: 0.5, sliderMax: 1 });
  const file = make("input", { id: `${key}-file`, type: "file", accept: "image/png" });
  const fileName = make("p", { id: `${key}-file-name`, class: "hint" });
  const clear = make("button", { type: "button", id: `${key}-clear`, text: "Clear the separation" });
  const item = { key, name, kind, depth, albedo, coverage: coverage.box, file, fileName, clear, separation: null };
  const { head, title, remove } = itemHead(key, () => removeItem(inkItems, item, $("add-ink")));
  const upload = make(
    "div",
    { class: "field upload" },
    make("label", { for: file.id, text: "Separation (greyscale PNG, picture only)" }),
    file,
    make("div", { class: "file-row" }, fileName, clear),
  );
  Object.assign(item, {
    title,
    remove,
    root: make(
      "li",
      { class: "item", id: key },
      head,
      make("div", { class: "field" }, make("label", { for: name.id, text: "Name" }), name),
      make("div", { class: "field" }, make("label", { for: kind.id, text: "Kind" }), kind),
      depth.root,
      albedo.root,
      coverage.field,
      upload,
    ),
  });
  file.addEventListener("change", () => readSeparation(item));
  clear.addEventListener("click", () => {
    item.separation = null;
    file.value = "";
    changedItems();
    file.focus();
  });
  inkItems.push(item);
  $("inks").append(item.root);
  changedItems();
  name.focus();
}

/** Reads the chosen file of `item` as base64 (sent as artwork[name] on the
 *  picture's request; the server says whether it is a greyscale PNG). */
function readSeparation(item) {
  const chosen = item.file.files[0];
  if (!chosen) return;
  const reader = new FileReader();
  reader.addEventListener("load", () => {
    const url = String(reader.result);
    item.separation = { file: chosen.name, base64: url.slice(url.indexOf(",") + 1) };
    changedItems();
  });
  reader.addEventListener("error", () => {
    item.separation = null;
    item.fileName.textContent = `${chosen.name} could not be read: ${reader.error && reader.error.message}`;
  });
  reader.readAsDataURL(chosen);
}

function removeItem(list, item, focus) {
  list.splice(list.indexOf(item), 1);
  item.root.remove();
  changedItems();
  focus.focus();
}

/** Numbers the layers and inks, shows each one's chosen forms, names their
 *  controls for the errors of their fields, and indexes those again. */
function syncItems() {
  $("layers-section").hidden = !$("varnish-on").checked;
  layerItems.forEach((item, i) => {
    item.title.textContent = `Layer ${i + 1}`;
    item.remove.setAttribute("aria-label", `Remove layer ${i + 1}`);
    item.depth.fields(`varnish.layers[${i}].optical_depth`, `varnish.layers[${i}]`);
  });
  $("add-layer").disabled = layerItems.length >= MAX_LAYERS;
  inkItems.forEach((item, i) => {
    const path = `print.inks[${i}]`;
    item.title.textContent = `Ink ${i + 1}: ${item.name.value}`;
    item.remove.setAttribute("aria-label", `Remove ink ${i + 1} (${item.name.value})`);
    item.name.dataset.field = `${path}.name`;
    item.kind.dataset.field = path;
    const opaque = item.kind.value === "opaque";
    item.depth.root.hidden = opaque;
    item.albedo.root.hidden = !opaque;
    item.depth.fields(`${path}.optical_depth`);
    item.albedo.fields(`${path}.albedo`);
    item.coverage.dataset.field = `${path}.coverage`;
    item.file.dataset.fieldExact = `artwork.${item.name.value}`;
    item.fileName.textContent = item.separation
      ? `${item.separation.file}: the picture's coverage of this ink.`
      : "No separation: the coverage applies everywhere.";
    item.clear.disabled = !item.separation;
  });
  $("add-ink").disabled = inkItems.length >= MAX_INKS;
  indexFields();
  showFieldErrors();
}

/** After a layer or an ink was added, removed or given a file. */
function changedItems() {
  syncItems();
  schedule();
}

// ---------------------------------------------------------------------------
// Controls

/** Shows the controls of the chosen material, roughness and light. */
function showSections() {
  $("constant-index").hidden = $("material").value !== CONSTANT;
  const brushed = $("roughness-kind").value === "brushed";
  $("isotropic").hidden = brushed;
  $("brushed").hidden = !brushed;
  $("varnish-index").disabled = !$("varnish-on").checked;
  syncItems();
  $("extended").hidden = $("light-type").value !== "extended";
  $("point").hidden = $("light-type").value !== "point";
  // The metal's provenance (unless the list failed: then that message).
  const option = $("material").selectedOptions[0];
  if (!errors.has("metals")) $("metal-info").textContent = (option && option.dataset.info) || "";
  showFitInputs();
}

/** Sets number box `box` to `value` as if typed: its slider follows, and (in
 *  the page) the form's listener refreshes the views. */
function setBox(box, value) {
  box.value = String(value);
  box.dispatchEvent(new Event("input", { bubbles: true }));
}

/** Couples each slider to its number box (`data-for`); a `data-log="lo hi"`
 *  slider moves logarithmically between lo and hi. */
function wireSliders() {
  for (const slider of document.querySelectorAll("input[type=range][data-for]")) wireSlider(slider);
}

/** Couples `slider` to `box` (by default its `data-for`). */
function wireSlider(slider, box = document.getElementById(slider.dataset.for)) {
  const [lo, hi] = (slider.dataset.log || "").split(" ").map(Number);
  const max = Number(slider.max);
  const toSlider = (v) => (slider.dataset.log ? (Math.log(v / lo) / Math.log(hi / lo)) * max : v);
  const fromSlider = (s) => (slider.dataset.log ? +(lo * (hi / lo) ** (s / max)).toPrecision(3) : s);
  const sync = () => {
    const v = box.valueAsNumber;
    // A log slider cannot show 0 or less: it stays where it was.
    if (!Number.isFinite(v) || (slider.dataset.log && v <= 0)) return;
    slider.value = toSlider(v);
  };
  slider.addEventListener("input", () => {
    box.value = fromSlider(slider.valueAsNumber);
  });
  box.addEventListener("input", sync);
  sync();
}

async function loadMetals() {
  const select = $("material");
  const chosen = select.value;
  try {
    const response = await fetch("v1/metals", { headers: headers() });
    if (!response.ok) {
      const error = await apiError(response);
      errors.set("metals", error);
      showFieldErrors();
      if (!controlFor("metals", error)) $("metal-info").textContent = `The list of metals failed: ${error.message}`;
      return;
    }
    errors.delete("metals");
    showFieldErrors();
    const { metals } = await response.json();
    const options = metals.map((m) => {
      const o = document.createElement("option");
      o.value = m.id;
      o.textContent = `${m.name} (${m.id})`;
      const [lo, hi] = m.wavelength_range_nm;
      o.dataset.info = `${m.source}; ${+lo.toPrecision(4)}–${+hi.toPrecision(4)} nm.`;
      return o;
    });
    const constant = select.querySelector(`option[value=${CONSTANT}]`);
    select.replaceChildren(...options, constant);
    const keep = [chosen, "al"].find((id) => id !== CONSTANT && metals.some((m) => m.id === id));
    select.value = keep || (metals[0] ? metals[0].id : CONSTANT);
  } catch (e) {
    errors.set("metals", networkError(e));
    showFieldErrors();
  }
}

async function start() {
  indexFields();
  wireSliders();
  wireDownloads();
  wireFit();
  $("add-layer").addEventListener("click", () => addLayer());
  $("add-ink").addEventListener("click", addInk);
  const form = $("controls");
  // Enter in a box must not submit (and reload) the page.
  form.addEventListener("submit", (e) => e.preventDefault());
  // Browsers fire `input` as a value changes and `change` when it is
  // committed (some, and WebDriver, only `change` for a select): both
  // schedule, and `schedule` skips what changes nothing.
  const changed = (e) => {
    if (e.target.id === "illuminant" || e.target.id === "observer") viewingChosen.add(e.target.id);
    // A fit's error about the scene is the old scene's.
    const fitError = errors.get("fit");
    if (fitError && form.contains(controlFor("fit", fitError))) clearFitError();
    showSections();
    if (e.target.id === "log-scale") return e.type === "change" && drawCurve();
    // A new key: the metals again (they may have failed for the old one),
    // then every view, even though no request body changed.
    if (e.target.id === "api-key") return e.type === "change" && loadMetals().then(() => schedule(true));
    schedule();
  };
  form.addEventListener("input", changed);
  form.addEventListener("change", changed);
  $("material").value = CONSTANT;
  await loadMetals();
  showSections();
  schedule(true);
}

start();
