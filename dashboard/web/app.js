// The dashboard page: one view per part of the API (docs/dashboard.md), chosen by the URL's hash
// (#campaign, #fig4, #runs, #variants, #run/ID, #replay/RUN/success/SEQ or
// #replay/RUN/lineage/ORDINAL), kept up to date by polling while the campaign runs; no reload. A
// campaign of several variants gets a variant picker (Fig. 4, the runs) and the Variants view; it
// follows a campaign that grows (more runs, more variants) while it is shown.
"use strict";

const POLL_MS = 1500;          // the campaign's numbers
const VIEW_POLL_MS = 3000;     // the current view's data
const REPLAY_POLL_MS = 700;    // a replay that is queued or running
const SENSORS = [["claw_rotation", "#1f5fbf", "claw base rotation"], ["distance_back", "#111", "back distance"],
                 ["distance_left", "#c0392b", "left tip distance"], ["distance_right", "#27ae60", "right tip distance"]];

const page = { campaign: null, runs: [], sort: { key: "run_id", asc: true }, run: null, replayKey: null, models: {},
               updates: 0, replay: null,
               variant: "",       // the picker's choice: "" (all) or a variant's index
               variantsKey: "",   // the variants the picker lists, to notice new ones
               fig4: null, comparison: null };  // the last answers, drawn again when the picker changes
window.dashboard = page;  // for the browser tests

const $ = (id) => document.getElementById(id);
const fmt = (v, digits = 4) => (v === null || v === undefined || Number.isNaN(v)) ? "n/a" : Number(v).toFixed(digits);
const int = (v) => Number(v).toLocaleString("en-US");

function duration(seconds) {
  if (seconds === null || seconds === undefined) return "unknown";
  const s = Math.round(seconds);
  if (s < 60) return s + " s";
  if (s < 3600) return Math.floor(s / 60) + " min " + (s % 60) + " s";
  if (s < 86400) return Math.floor(s / 3600) + " h " + Math.floor((s % 3600) / 60) + " min";
  return Math.floor(s / 86400) + " d " + Math.floor((s % 86400) / 3600) + " h";
}

async function api(path) {
  const res = await fetch(path, { credentials: "same-origin", cache: "no-store" });
  const body = await res.json().catch(() => ({ error: "not JSON (" + res.status + ")" }));
  if (!res.ok && res.status !== 202) throw new Error(body.error || ("HTTP " + res.status));
  return { status: res.status, body };
}

function showError(message) {
  $("error").hidden = !message;
  $("error").textContent = message || "";
}

function cell(row, text, cls) {
  const td = document.createElement("td");
  td.textContent = text;
  if (cls) td.className = cls;
  row.appendChild(td);
  return td;
}

function card(parent, id, label, value) {
  const div = document.createElement("div");
  div.className = "card";
  div.innerHTML = '<div class="label"></div><div class="value"></div>';
  div.firstChild.textContent = label;
  div.lastChild.textContent = value;
  div.lastChild.id = id;
  parent.appendChild(div);
}

// ----- the variants ---------------------------------------------------------------------------------
// The campaign's variants ([{variant, name, settings}]; one, "default", for a campaign without).
const variants = () => (page.campaign && page.campaign.variants) || [];
// The picker's variant (a number), or null for all.
const chosenVariant = () => page.variant === "" ? null : Number(page.variant);
function variantName(v, list = variants()) {
  const found = list.find((w) => w.variant === v);
  return found ? found.name : "variant " + v;
}
const VARIANT_COLOURS = ["#1f5fbf", "#c0392b", "#27ae60", "#8e44ad", "#e08a1e", "#16a085", "#7f8c8d", "#2c3e50"];
const variantColour = (v) => VARIANT_COLOURS[v % VARIANT_COLOURS.length];

// The picker and the Variants view's link: shown only for a campaign of several variants; the list
// follows the campaign (a variant added by `chainlab grow` appears at the next poll).
function renderVariantPicker() {
  const list = variants();
  const several = list.length > 1;
  document.body.classList.toggle("single-variant", !several);
  $("variant-picker").hidden = !several;
  $("nav-variants").hidden = !several;
  $("campaign-variants-box").hidden = !several;
  const key = list.map((v) => v.variant + ":" + v.name).join("|");
  if (key === page.variantsKey) return false;
  page.variantsKey = key;
  const select = $("variant-select");
  select.replaceChildren(new Option("all", ""));
  for (const v of list) select.add(new Option(v.name, String(v.variant)));
  if (!list.some((v) => String(v.variant) === page.variant)) page.variant = "";
  select.value = page.variant;
  const body = $("campaign-variants").tBodies[0];
  body.replaceChildren();
  for (const v of list) {
    const tr = body.insertRow();
    cell(tr, String(v.variant)); cell(tr, v.name); cell(tr, v.settings || "(nothing: the model as it is)", "settings");
  }
  return true;
}

// Draws the current view again from the last answers (the picker changed).
function redraw() {
  if (page.view === "fig4" && page.fig4) renderFig4(page.fig4);
  if (page.view === "runs") renderRuns();
  if (page.view === "variants" && page.comparison) renderVariants(page.comparison);
}

// ----- the campaign --------------------------------------------------------------------------------
function renderCampaign(c) {
  $("campaign-title").textContent = c.name;
  document.title = "chainlab: " + c.name;
  const live = $("live");
  const running = c.rate && c.rate.master_running;
  live.textContent = c.runs_active === 0 ? "finished" : (running ? "live" : "master not running");
  live.className = "pill " + (c.runs_active > 0 && running ? "live" : "idle");
  const cards = $("campaign-cards");
  cards.replaceChildren();
  const budget = c.budget_unit === "steps" ? int(c.budget_per_run) + " steps per run"
                                           : int(c.budget_per_run) + " CPU s per run";
  card(cards, "campaign-name", "campaign", c.name);
  card(cards, "campaign-seed", "seed", String(c.seed));
  card(cards, "campaign-budget", "budget", budget);
  card(cards, "campaign-runs-active", "runs active", String(c.runs_active));
  card(cards, "campaign-runs-done", "runs done", String(c.runs_done));
  card(cards, "campaign-evaluations", "evaluations", String(c.evaluations));
  // A rate only while the master runs: a stopped or finished campaign's last minute is history.
  const rate = !c.rate ? "n/a"
             : running && c.runs_active > 0 ? c.rate.evaluations_per_second.toFixed(1)
             : "none (" + (c.runs_active === 0 ? "finished" : "master not running") + "; last seen " +
               duration(c.master_seen_seconds_ago) + " ago)";
  card(cards, "campaign-rate", "evaluations/s (last minute)", rate);
  card(cards, "campaign-budget-spent", "budget spent", (100 * c.budget_spent).toFixed(1) + " %");
  card(cards, "campaign-eta", "ETA", c.runs_active === 0 ? "done" : duration(c.eta_seconds));
  card(cards, "campaign-successes", "successes", String(c.successes));
  card(cards, "campaign-best", "furthest progress (m)", fmt(c.best_progress, 2));
  card(cards, "campaign-cpu", "CPU hours", (c.cpu_seconds_spent / 3600).toFixed(3));
  card(cards, "campaign-workers", "workers seen recently", c.workers_recent + " (" + c.slots_recent + " slots)");
  $("campaign-config").textContent = c.config_toml;
  // Growths (chainlab grow) apart from settings the master changed while it ran (a scheduler.
  // field: confirm_machines going to 2, docs/verification.md).
  const changeText = (g) => g.field + " " + g.old_value + " → " + g.new_value + " (" + g.at + ")";
  const grown = (c.changes || []).filter((g) => !g.field.startsWith("scheduler."));
  const settings = (c.changes || []).filter((g) => g.field.startsWith("scheduler."));
  $("campaign-changes").textContent = [
    grown.length ? "Grown (chainlab grow): " + grown.map(changeText).join("; ") : "",
    settings.length ? "Changed by the master: " + settings.map(changeText).join("; ") : "",
  ].filter((t) => t).join(". ");
  const body = $("workers").tBodies[0];
  body.replaceChildren();
  for (const w of c.workers) {
    const tr = body.insertRow();
    cell(tr, w.worker_id); cell(tr, w.host); cell(tr, String(w.slots));
    cell(tr, duration(w.seen_seconds_ago) + " ago"); cell(tr, String(w.evaluations)); cell(tr, w.status);
  }
  // The variants (more of them after a growth: the current view is fetched again).
  if (renderVariantPicker() && page.updates > 0) refreshView();
  // The filter choices follow the campaign (the trials by distance; a trial grown in is added).
  const regime = $("filter-regime"), trial = $("filter-trial");
  if (regime.options.length === 1) c.regimes.forEach((m, g) => regime.add(new Option(regimeName(g, m), String(g))));
  if (trial.options.length !== c.initial_distances.length + 1) {
    const chosen = trial.value;
    trial.replaceChildren(new Option("all", ""));
    for (const t of trialOrder()) {
      trial.add(new Option(trialNumber(t) + " (d = " + c.initial_distances[t].toFixed(1) + " m)", String(t)));
    }
    trial.value = chosen;
  }
}

// A regime's name as the paper names it (campaign/campaign_config.h RegimeNames, /api/campaign
// regime_names: "regime I (quadruped)"), else by its place in the campaign.
function regimeName(g, morphology) {
  const names = page.campaign && page.campaign.regime_names;
  return "regime " + (names && names[g] !== undefined ? names[g] : String(g + 1)) + " (" + morphology + ")";
}

// A trial's number as the paper names it (campaign/campaign_config.h TrialNumbers): trial k at
// d = 0.5 (k - 1) m where every distance of the campaign is one of the paper's seven, else 1, 2, ...
function trialNumber(t) {
  const numbers = page.campaign && page.campaign.trial_numbers;
  return numbers && numbers[t] !== undefined ? numbers[t] : t + 1;
}

// The trials (positions in the config's initial_distances) by distance, nearest first, ties by position:
// the order every view lists them in, whatever the config's order (campaign/campaign_config.h TrialOrder;
// /api/fig4 and /api/variants come in it). A trial keeps its number (trialNumber).
function trialOrder() {
  const d = (page.campaign && page.campaign.initial_distances) || [];
  return d.map((_, t) => t).sort((a, b) => d[a] - d[b] || a - b);
}
// A trial's place in that order (the runs table sorts its trial column by it).
const trialRank = (t) => { const k = trialOrder().indexOf(t); return k < 0 ? t : k; };

// Beside the absolute performance: per trial of regime `g` (and per variant with `byVariant`), how
// many runs ever succeeded and the distance the runs gained (target minus initial distance), from
// /api/runs; only variant `v`'s runs unless it is null.
function gainTable(g, v, byVariant, list) {
  const table = document.createElement("table");
  table.id = "fig4-gain-" + g;
  const head = table.createTHead().insertRow();
  for (const h of ["trial"].concat(byVariant ? ["variant"] : [],
                                   ["d (m)", "runs", "ever succeeded", "mean gained (m)", "best gained (m)"])) {
    const th = document.createElement("th"); th.textContent = h; head.appendChild(th);
  }
  const body = table.createTBody();
  const mine = page.runs.filter((r) => r.regime === g && (v === null || r.variant === v));
  const groups = [...new Set(mine.map((r) => r.trial + "/" + (byVariant ? r.variant : 0)))]
    .map((k) => k.split("/").map(Number)).sort((a, b) => trialRank(a[0]) - trialRank(b[0]) || a[1] - b[1]);
  for (const [t, w] of groups) {
    const runs = mine.filter((r) => r.trial === t && (!byVariant || r.variant === w));
    const gained = runs.map((r) => r.target_distance - r.initial_distance);
    const tr = body.insertRow();
    cell(tr, String(trialNumber(t)));
    if (byVariant) cell(tr, variantName(w, list));
    cell(tr, runs[0].initial_distance.toFixed(2)); cell(tr, String(runs.length));
    cell(tr, String(runs.filter((r) => r.successes > 0).length));
    cell(tr, (gained.reduce((a, b) => a + b, 0) / gained.length).toFixed(2)); cell(tr, Math.max(...gained).toFixed(2));
  }
  return table;
}

// ----- Fig. 4 ---------------------------------------------------------------------------------------
const TRIAL_COLOURS = ["#1f5fbf", "#c0392b", "#27ae60", "#8e44ad", "#e08a1e", "#16a085", "#7f8c8d", "#2c3e50"];
const TRIAL_DASHES = [[], [7, 4], [2, 3], [9, 3, 2, 3], [4, 4], [12, 4]];

// Fig. 4 per regime: of the picker's variant (the chart and table of a campaign without variants),
// or with every variant (all, several variants): one line per trial and variant, a colour per
// variant and a dash per trial; a variant's best runs are its own best 30 %.
function renderFig4(f) {
  page.fig4 = f;
  const list = f.variants || [];
  const several = list.length > 1, v = several ? chosenVariant() : null;
  const byVariant = several && v === null;
  $("fig4-note").textContent = "Mean ± standard error of the best " + Math.round(100 * f.best_fraction) +
    " % of the runs per regime and trial" + (several ? " and variant" : "") + " (target distance, m), at each point of the budget (" +
    f.x_label + "), as in chainlab report's Fig. 4 table; (n=k) where fewer of those runs have reached the point." +
    (several ? (v === null ? " Every variant: a colour per variant, a dash per trial." : " Variant " + variantName(v, list) + " alone.") : "");
  const root = $("fig4-regimes");
  root.replaceChildren();
  for (const r of f.regimes) {
    const entries = r.trials.filter((t) => v === null || t.variant === v);
    const h = document.createElement("h2");
    h.textContent = regimeName(r.regime, r.morphology) + (v !== null ? ", variant " + variantName(v, list) : "");
    root.appendChild(h);
    const box = document.createElement("div");
    box.className = "fig4";
    const canvas = document.createElement("canvas");
    canvas.width = 560; canvas.height = 300; canvas.id = "fig4-chart-" + r.regime;
    box.appendChild(canvas);
    const table = document.createElement("table");
    table.id = "fig4-table-" + r.regime;
    const head = table.createTHead().insertRow();
    for (const h of ["trial"].concat(byVariant ? ["variant"] : [], ["d (m)", "best runs", "run ids"], f.labels)) {
      const th = document.createElement("th"); th.textContent = h; head.appendChild(th);
    }
    const body = table.createTBody();
    const series = [];
    entries.forEach((t) => {
      const tr = body.insertRow();
      tr.dataset.variant = t.variant;
      cell(tr, String(trialNumber(t.trial)));
      if (byVariant) cell(tr, variantName(t.variant, list));
      cell(tr, t.initial_distance.toFixed(2));
      cell(tr, t.best_runs.length + " of " + t.runs); cell(tr, t.best_runs.join(" "));
      t.cells.forEach((c, k) => {
        let text = fmt(c.mean) + " ± " + fmt(c.se);
        if (c.n !== t.best_runs.length) text += " (n=" + c.n + ")";
        if (k === t.cells.length - 1 && c.not_done) text += " (" + c.not_done + " not done)";
        const td = cell(tr, text);
        td.dataset.regime = r.regime; td.dataset.trial = t.trial; td.dataset.point = k;
      });
      const colour = byVariant ? variantColour(t.variant) : TRIAL_COLOURS[t.trial % TRIAL_COLOURS.length];
      series.push({ x: t.cells.map((_, k) => k), y: t.cells.map((c) => c.mean), color: colour, dots: true,
                    dash: byVariant ? TRIAL_DASHES[t.trial % TRIAL_DASHES.length] : [],
                    lo: t.cells.map((c) => c.mean === null ? null : c.mean - (c.se || 0)),
                    hi: t.cells.map((c) => c.mean === null ? null : c.mean + (c.se || 0)) });
    });
    box.appendChild(table);
    if (page.runs.length) box.appendChild(gainTable(r.regime, v, byVariant, list));
    root.appendChild(box);
    const trialLabel = (t) => "trial " + trialNumber(t.trial) + " (d = " + t.initial_distance.toFixed(1) + " m)";
    Charts.draw(canvas, { series, xTickLabels: f.labels, yLabel: "target distance (m)", xLabel: f.x_label,
                          legend: entries.map((t, k) => [byVariant ? trialLabel(t) + ", " + variantName(t.variant, list) : trialLabel(t),
                                                         series[k].color, series[k].dash]) });
  }
}

// ----- the runs ---------------------------------------------------------------------------------------
function renderRuns() {
  const regime = $("filter-regime").value, trial = $("filter-trial").value, status = $("filter-status").value;
  const distance = parseFloat($("filter-distance").value);
  const { key, asc } = page.sort;
  const v = chosenVariant();
  const rows = page.runs.filter((r) => (regime === "" || r.regime === +regime) && (trial === "" || r.trial === +trial) &&
                                       (v === null || r.variant === v) && (status === "" || r.status === status) &&
                                       (Number.isNaN(distance) || r.target_distance >= distance));
  const value = (r) => key === "trial" ? trialRank(r.trial) : r[key];  // a trial by its place: by distance
  rows.sort((a, b) => (value(a) < value(b) ? -1 : value(a) > value(b) ? 1 : a.run_id - b.run_id) * (asc ? 1 : -1));
  const body = $("runs").tBodies[0];
  body.replaceChildren();
  for (const r of rows) {
    const tr = body.insertRow();
    tr.className = "clickable";
    tr.dataset.run = r.run_id;
    tr.onclick = () => { location.hash = "#run/" + r.run_id; };
    cell(tr, String(r.run_id)); cell(tr, r.morphology); cell(tr, String(trialNumber(r.trial)));
    cell(tr, variantName(r.variant), "variant-col"); cell(tr, r.initial_distance.toFixed(2)); cell(tr, r.status); cell(tr, r.target_distance.toFixed(2));
    cell(tr, String(r.successes)); cell(tr, String(r.easings)); cell(tr, String(r.evaluations));
    cell(tr, String(r.generation)); cell(tr, r.cpu_seconds_spent.toFixed(1));
  }
  $("runs-count").textContent = rows.length + " of " + page.runs.length + " runs" +
    (v === null ? "" : " (variant " + variantName(v) + ")");
  for (const th of $("runs").tHead.rows[0].cells) {
    th.classList.toggle("sorted-asc", th.dataset.key === key && asc);
    th.classList.toggle("sorted-desc", th.dataset.key === key && !asc);
  }
}

// ----- the variants compared ------------------------------------------------------------------------------
// Per regime and trial: each variant's runs' current distances, their median and the runs past each
// threshold (a table), and the runs paired by place across the variants (a line per run index).
function renderVariants(d) {
  page.comparison = d;
  const list = d.variants, v = chosenVariant();
  const past = d.thresholds_m.map((m) => "≥ " + m.toFixed(1) + " m");
  $("variants-note").textContent = "Per trial and variant: each run's current target distance (m; in run index order), " +
    "their median, and how many runs are at or past " + d.thresholds_m.map((m) => m.toFixed(1) + " m").join(" and ") +
    ". The runs at one place (regime, trial, run index) draw the same random numbers in every variant: " +
    "the plot joins each place's runs across the variants, so a line's slope is the variants' difference.";
  const root = $("variants-groups");
  root.replaceChildren();
  d.groups.forEach((g, i) => {
    const h = document.createElement("h2");
    h.textContent = regimeName(g.regime, g.morphology) + ", trial " +
      trialNumber(g.trial) + " (d = " + g.initial_distance.toFixed(1) + " m)";
    root.appendChild(h);
    const box = document.createElement("div");
    box.className = "variants-group";
    const table = document.createElement("table");
    table.id = "variants-table-" + i;
    const head = table.createTHead().insertRow();
    for (const t of ["variant", "sets", "runs", "done", "distances (m)", "median (m)"].concat(past)) {
      const th = document.createElement("th"); th.textContent = t; head.appendChild(th);
      if (t === "sets") th.className = "settings";
    }
    const body = table.createTBody();
    for (const e of g.variants) {
      const tr = body.insertRow();
      tr.dataset.variant = e.variant;
      if (e.variant === v) tr.className = "selected-variant";
      const settings = (list.find((w) => w.variant === e.variant) || {}).settings;
      cell(tr, variantName(e.variant, list)); cell(tr, settings || "(nothing)", "settings");
      cell(tr, String(e.runs)); cell(tr, String(e.done));
      cell(tr, e.distances.map((x) => x.toFixed(2)).join(" ")); cell(tr, fmt(e.median, 2));
      e.past.forEach((n) => cell(tr, String(n)));
    }
    box.appendChild(table);
    const canvas = document.createElement("canvas");
    canvas.width = 480; canvas.height = 300; canvas.id = "variants-pairs-" + i;
    canvas.dataset.pairs = String(g.pairs.length);
    box.appendChild(canvas);
    root.appendChild(box);
    const names = g.variants.map((e) => variantName(e.variant, list));
    Charts.draw(canvas, {
      series: g.pairs.map((p, k) => ({ x: p.distances.map((_, w) => w), y: p.distances, dots: true, width: 1.5,
                                       color: TRIAL_COLOURS[k % TRIAL_COLOURS.length], label: "index " + p.run_index })),
      xTickLabels: names, xPad: 0.45, endLabels: g.pairs.length <= 12, yMin: 0,
      yLabel: "target distance (m)", xLabel: "variant (a line: the runs at one run index)",
      hlines: d.thresholds_m.map((m) => ({ y: m, label: m.toFixed(1) + " m" })), empty: "no runs yet" });
  });
}

// ----- one run ----------------------------------------------------------------------------------------
function renderRun(data) {
  const r = data.run;
  $("run-title").textContent = "Run " + r.run_id + ": " + r.morphology + ", trial " + trialNumber(r.trial) +
    " (d₀ = " + r.initial_distance.toFixed(1) + " m)" + (variants().length > 1 ? ", variant " + variantName(r.variant) : "");
  const cards = $("run-cards");
  cards.replaceChildren();
  card(cards, "run-card-status", "status", r.status);
  card(cards, "run-card-target", "target distance (m)", r.target_distance.toFixed(2));
  card(cards, "run-card-successes", "successes", String(r.successes));
  card(cards, "run-card-easings", "easings", String(r.easings));
  card(cards, "run-card-evaluations", "evaluations", String(r.evaluations));
  card(cards, "run-card-generation", "generation", String(r.generation));
  card(cards, "run-card-cpu", "CPU s", r.cpu_seconds_spent.toFixed(1));
  card(cards, "run-card-steps", "evaluation time (steps)", String(r.evaluation_steps));
  const cpu = data.curve.map((p) => p.cpu_seconds_spent);
  Charts.draw($("fig3a"), {
    series: [{ x: cpu, y: data.curve.map((p) => p.fitness), color: "#111", width: 1.2, steps: true }],
    marks: data.successes.map((s) => ({ x: s.cpu_seconds_spent, color: "#c0392b" })),
    xLabel: "CPU seconds", yLabel: "parent fitness", empty: "the run has not been evaluated yet" });
  const successes = $("run-successes").tBodies[0];
  successes.replaceChildren();
  for (const s of data.successes.slice().reverse()) {
    const tr = successes.insertRow();
    cell(tr, String(s.seq)); cell(tr, s.target_distance.toFixed(2)); cell(tr, String(s.generation));
    cell(tr, String(s.evaluation_steps)); cell(tr, fmt(s.fitness)); cell(tr, s.cpu_seconds_spent.toFixed(1));
    const button = document.createElement("button");
    button.textContent = "replay";
    button.className = "replay-success";
    button.onclick = () => { location.hash = "#replay/" + r.run_id + "/success/" + s.seq; };
    tr.insertCell().appendChild(button);
  }
  $("lineage-ordinal").max = Math.max(0, r.lineage_length - 1);
  $("lineage-replay").onclick = () => { location.hash = "#replay/" + r.run_id + "/lineage/" + ($("lineage-ordinal").value || 0); };
  const events = $("run-events").tBodies[0];
  events.replaceChildren();
  for (const e of data.events.slice().reverse()) {
    const tr = events.insertRow();
    cell(tr, String(e.seq)); cell(tr, e.kind); cell(tr, String(e.generation));
    cell(tr, e.distance_before.toFixed(2) + " → " + e.distance_after.toFixed(2));
    cell(tr, e.steps_before + " → " + e.steps_after); cell(tr, e.cpu_seconds_spent.toFixed(1));
  }
}

// ----- the replay ---------------------------------------------------------------------------------------
async function model(morphology) {
  if (!page.models[morphology]) page.models[morphology] = (await api("/api/model/" + morphology)).body;
  return page.models[morphology];
}

function drawSensors(rowIndex) {
  const r = page.replay;
  if (!r) return;
  const t = r.trace;
  const bars = [];
  let start = null;
  t.time.forEach((time, i) => {
    const both = t.sensors.touch_left[i] > 0.5 && t.sensors.touch_right[i] > 0.5;
    if (both && start === null) start = time;
    if ((!both || i === t.time.length - 1) && start !== null) { bars.push([start, time]); start = null; }
  });
  Charts.draw($("replay-sensors"), {
    series: SENSORS.map(([name, colour]) => ({ x: t.time, y: t.sensors[name], color: colour })),
    bars, cursor: t.time[rowIndex], yMin: 0, yMax: 1, xLabel: "time (s)", yLabel: "sensor value",
    legend: SENSORS.map(([, colour, label]) => [label, colour]) });
  $("replay-scrub").value = rowIndex;
  $("replay-time").textContent = "step " + t.step[rowIndex] + " (" + t.time[rowIndex].toFixed(2) + " s)";
  $("replay-play").textContent = Replay3D.playing() ? "pause" : "play";
}

// The gait figure (Charts.footfall), its cursor at the 3D view's row; the summary says each foot's
// share of steps on the ground.
function drawGait(rowIndex) {
  const r = page.replay;
  if (!r) return;
  const t = r.trace, contacts = t.contacts || {};
  const feet = (t.feet || []).map((name) => [name.replace("lower_leg_", "").replace("_", " "), contacts[name]]);
  const body = t.bodies.main_body, forward = t.time.map((_, i) => body[7 * i]);
  Charts.footfall($("replay-gait"), { time: t.time, feet, forward, cursor: t.time[rowIndex] });
  $("replay-gait-summary").textContent = feet.length
    ? "On the ground: " + feet.map(([label, down]) => label + " " + Math.round(100 * down.reduce((a, b) => a + b, 0) / down.length) + "%").join(", ") + "."
    : "";
  $("replay-gait").dataset.feet = String(feet.length);
}

async function showReplay(key) {
  page.replayKey = key;
  const [run, kind, number] = key;
  $("replay-title").textContent = "Replay: run " + run + ", " + (kind === "success" ? "success " : "lineage entry ") + number;
  $("replay-status").textContent = "re-evaluating…";
  for (const id of ["replay-fitness", "replay-recorded-fitness", "replay-reproduced", "replay-success", "replay-distance"]) $(id).textContent = "";
  const path = "/api/replay?run=" + run + "&" + kind + "=" + number;
  for (;;) {
    if (page.replayKey !== key) return;  // another replay was asked for meanwhile
    let answer;
    try { answer = await api(path); } catch (e) { $("replay-status").textContent = "replay failed: " + e.message; return; }
    if (answer.status === 200) {
      page.replay = answer.body;
      break;
    }
    $("replay-status").textContent = answer.body.state === "queued" ? "queued (" + answer.body.position + " ahead)" : "re-evaluating…";
    await new Promise((resolve) => setTimeout(resolve, REPLAY_POLL_MS));
  }
  const r = page.replay;
  if (!Replay3D.init($("replay-3d"))) return;
  Replay3D.load(await model(r.morphology), r.trace);
  $("replay-scrub").max = r.trace.rows - 1;
  $("replay-fitness").textContent = r.fitness.toFixed(6);
  $("replay-recorded-fitness").textContent = r.recorded_fitness.toFixed(6);
  $("replay-reproduced").textContent = r.reproduced ? "yes, exactly" : "NO";
  $("replay-success").textContent = r.success ? "yes, first at step " + r.first_success_step : "no";
  $("replay-distance").textContent = r.target_distance.toFixed(2);
  $("replay-status").textContent = r.controller + ": " + r.steps + " steps" + (r.trace.stride > 1 ? " (every " + r.trace.stride + "th drawn)" : "");
  drawSensors(0);
  drawGait(0);
  Replay3D.play();
}

// ----- routing and polling -------------------------------------------------------------------------------
function route() {
  const parts = (location.hash || "#campaign").slice(1).split("/");
  let view = ["campaign", "fig4", "runs", "variants", "run", "replay"].includes(parts[0]) ? parts[0] : "campaign";
  for (const v of document.querySelectorAll(".view")) v.hidden = v.id !== "view-" + view;
  for (const a of document.querySelectorAll("nav a")) a.classList.toggle("active", a.dataset.view === view);
  if (view === "run") { page.run = parseInt(parts[1] || "0", 10); $("nav-run").href = "#run/" + page.run; }
  if (view === "replay" && parts.length === 4) {
    const key = [parseInt(parts[1], 10), parts[2] === "lineage" ? "lineage" : "success", parseInt(parts[3], 10)];
    $("nav-replay").href = location.hash;
    if (!page.replayKey || key.join("/") !== page.replayKey.join("/")) showReplay(key);
  }
  page.view = view;
  refreshView();
}

async function refreshCampaign() {
  try {
    page.campaign = (await api("/api/campaign")).body;
    renderCampaign(page.campaign);
    page.updates += 1;
    showError(null);
  } catch (e) {
    $("live").textContent = "no answer"; $("live").className = "pill down";
    showError("The dashboard does not answer: " + e.message);
  }
}

async function refreshView() {
  try {
    if (page.view === "fig4") {
      const [fig4, runs] = await Promise.all([api("/api/fig4"), api("/api/runs")]);
      page.runs = runs.body;
      renderFig4(fig4.body);
    }
    if (page.view === "runs") { page.runs = (await api("/api/runs")).body; renderRuns(); }
    if (page.view === "variants") renderVariants((await api("/api/variants")).body);
    if (page.view === "run" && !Number.isNaN(page.run)) renderRun((await api("/api/runs/" + page.run)).body);
    if (page.view !== "campaign") showError(null);
  } catch (e) { showError(e.message); }
}

window.addEventListener("DOMContentLoaded", () => {
  for (const th of $("runs").tHead.rows[0].cells) {
    th.onclick = () => {
      page.sort = { key: th.dataset.key, asc: page.sort.key === th.dataset.key ? !page.sort.asc : true };
      renderRuns();
    };
  }
  for (const id of ["filter-regime", "filter-trial", "filter-status", "filter-distance"]) $(id).oninput = renderRuns;
  $("variant-select").onchange = () => { page.variant = $("variant-select").value; redraw(); };
  $("replay-play").onclick = () => { if (Replay3D.playing()) Replay3D.pause(); else Replay3D.play(); };
  $("replay-scrub").oninput = () => { Replay3D.pause(); Replay3D.seek(parseInt($("replay-scrub").value, 10)); };
  $("replay-speed").onchange = () => Replay3D.setSpeed(parseFloat($("replay-speed").value));
  Replay3D.onFrame(drawSensors);
  Replay3D.onFrame(drawGait);
  window.addEventListener("hashchange", route);
  refreshCampaign().then(route);
  setInterval(refreshCampaign, POLL_MS);
  setInterval(refreshView, VIEW_POLL_MS);
});
