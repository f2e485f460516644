// The live dashboard's script: the job list, one job's facts, its load curve drawn on a canvas
// and grown from /api/jobs/{id}/loads?from=N once a second while the job runs, its results.
// No libraries: everything the page runs is this file, served by the server itself.
//
// The token: a server with --token-file answers 401 to every /api request without
// "Authorization: Bearer <token>". The page takes it from the URL fragment (#token=...; a
// fragment is never sent to a server, so it is in no access log) or from a form when the server
// says 401, keeps it in this tab's sessionStorage (gone when the tab closes) and removes it from
// the address bar at once.
"use strict";

(() => {
  const TOKEN_KEY = "sabodem-token";
  const POLL_MS = 1000;      // while a job runs
  const IDLE_POLL_MS = 5000;  // the list, when nothing runs

  // The curves, one per method the server computes (Eqs. 20, 21, 23, the load cell) and the
  // one that stands for the experiment's measurement, drawn wide and pale beneath the others.
  const SERIES = [
    { key: "measured_n", label: "measured", color: "rgba(36, 86, 166, 0.22)", width: 7 },
    { key: "eq20_n", label: "Eq. 20 (element contacts)", color: "#d1495b", width: 1.6 },
    { key: "eq21_n", label: "Eq. 21 (member shear)", color: "#edae49", width: 1.6 },
    { key: "eq23_n", label: "Eq. 23 (base shear)", color: "#00798c", width: 1.6 },
    { key: "load_cell_n", label: "load cell", color: "#7b4ea3", width: 1.6 },
  ];
  const DESIGN_COLOR = "#1d2330";
  const METHOD_NAMES = { load_cell: "load cell", eq23: "Eq. 23", eq20: "Eq. 20" };

  const $ = (id) => document.getElementById(id);
  const page = {
    token: sessionStorage.getItem(TOKEN_KEY) || "",
    jobs: [],
    selected: "",   // job id
    job: null,      // /api/jobs/{id}
    samples: [],    // every sample of the selected job, in order
    next: 0,        // the first sample not fetched yet
    done: false,    // the selected job has ended and every sample is here
    files: null,
    timer: 0,
    generation: 0,  // a job chosen anew discards the answers still arriving for the previous one
  };

  // --- the fragment: #token=...&job=... -----------------------------------------------------

  function readFragment() {
    const f = new URLSearchParams(location.hash.slice(1));
    if (f.has("token")) {
      page.token = f.get("token");
      sessionStorage.setItem(TOKEN_KEY, page.token);
    }
    if (f.has("job")) page.selected = f.get("job");
    writeFragment();
  }

  function writeFragment() {
    const f = page.selected ? "#job=" + encodeURIComponent(page.selected) : "";
    history.replaceState(null, "", location.pathname + location.search + f);
  }

  // --- the API ------------------------------------------------------------------------------

  class Unauthorized extends Error {}

  async function api(path) {
    const headers = page.token ? { Authorization: "Bearer " + page.token } : {};
    const r = await fetch(path, { headers, cache: "no-store" });
    if (r.status === 401) {
      const body = await r.json().catch(() => ({}));
      throw new Unauthorized(body.error || "the server needs its bearer token");
    }
    if (!r.ok) {
      const body = await r.json().catch(() => ({}));
      throw new Error(path + ": " + (body.error || r.status));
    }
    return r.json();
  }

  // --- formatting ---------------------------------------------------------------------------

  function fmt(v, digits = 3) {
    if (v === undefined || v === null || !isFinite(v)) return "–";
    if (v === 0) return "0";
    const a = Math.abs(v);
    if (a >= 1e5 || a < 1e-3) return v.toExponential(digits - 1);
    return Number(v.toPrecision(digits)).toString();
  }
  function force(v) {
    if (v === undefined || !isFinite(v)) return "–";
    return Math.abs(v) > 1e4 ? fmt(v / 1000) + " kN" : fmt(v) + " N";
  }
  function duration(s) {
    if (!isFinite(s) || s <= 0) return "–";
    if (s < 60) return s.toFixed(0) + " s";
    if (s < 3600) return (s / 60).toFixed(1) + " min";
    return (s / 3600).toFixed(1) + " h";
  }
  function el(tag, cls, text) {
    const e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;  // text, never markup: names are the user's
    return e;
  }
  const isFinal = (state) =>
    ["SUCCEEDED", "FAILED", "CANCELLED", "INTERRUPTED", "DAMAGED"].includes(state);

  // --- the job list -------------------------------------------------------------------------

  // One row per entry, drawn by its kind. A sweep (a later issue) will be a kind of its own, its
  // row followed by one row per point; "job" and "ensemble" share the plain row.
  const ROWS = { job: jobRow, ensemble: jobRow };

  function jobRow(j) {
    const tr = el("tr");
    tr.dataset.id = j.id;
    if (j.id === page.selected) tr.classList.add("selected");
    tr.append(el("td", "id", j.id), el("td", "", j.name || "–"));
    tr.append(el("td", "", j.kind === "ensemble" ? j.ensemble_members + " members" : "run"));
    const st = el("td");
    st.append(el("span", "state " + j.state, j.state));
    tr.append(st);
    const pr = el("td");
    const bar = el("span", "bar");
    const fill = el("span");
    fill.style.width = (100 * Math.min(1, Math.max(0, j.progress || 0))).toFixed(1) + "%";
    bar.append(fill);
    pr.append(bar, document.createTextNode((100 * (j.progress || 0)).toFixed(0) + " %"));
    tr.append(pr);
    tr.append(el("td", "", fmt(j.sim_time_s) + " / " + fmt(j.end_time_s) + " s"));
    tr.append(el("td", "", j.created ? new Date(j.created).toLocaleString() : "–"));
    tr.addEventListener("click", () => select(j.id));
    return tr;
  }

  function drawJobs() {
    const body = $("jobs").querySelector("tbody");
    body.replaceChildren(...page.jobs.map((j) => (ROWS[j.kind] || jobRow)(j)));
    $("jobs").dataset.count = page.jobs.length;
    $("no-jobs").hidden = page.jobs.length > 0;
  }

  // --- one job ------------------------------------------------------------------------------

  function select(id) {
    if (id === page.selected && page.job) return;
    page.selected = id;
    page.job = null;
    page.samples = [];
    page.next = 0;
    page.done = false;
    page.files = null;
    page.generation++;
    writeFragment();
    const sel = $("member-select");
    sel.replaceChildren(el("option", "", "every member"));
    sel.firstChild.value = "all";
    drawJobs();
    drawChart();
    schedule(0);
  }

  function fact(dl, name, value) {
    const d = el("div");
    d.append(el("dt", "", name), el("dd", "", value));
    dl.append(d);
  }

  function drawJob() {
    const j = page.job;
    $("job-panel").hidden = !j;
    if (!j) return;
    $("job-name").textContent = (j.name || "job") + " · " + j.id;
    const st = $("job-state");
    st.textContent = j.state;
    st.className = "state " + j.state;
    $("job-error").hidden = !j.error;
    $("job-error").textContent = j.error || "";
    const dl = $("job-facts");
    dl.replaceChildren();
    fact(dl, "progress", (100 * (j.progress || 0)).toFixed(1) + " %");
    fact(dl, "sim time", fmt(j.sim_time_s) + " / " + fmt(j.end_time_s) + " s");
    fact(dl, "steps", String(j.steps || 0));
    fact(dl, "steps per second", fmt(j.steps_per_s));
    if (j.state === "RUNNING") fact(dl, "time left", duration(j.eta_s));
    fact(dl, "samples", String(page.samples.length));
    fact(dl, "boulders", String(j.boulders || 0));
    fact(dl, "dam elements", String(j.structure_elements || 0));
    fact(dl, "design load (Eq. 24)", j.design_load_n ? force(j.design_load_n) : "no dam");
    fact(dl, "measured by", METHOD_NAMES[j.measured_by] || j.measured_by);
    const s = j.summary;
    if (s) {
      fact(dl, "peak load", force(s.peak_load_n));
      fact(dl, "plateau load", force(s.plateau_load_n));
      if (s.design_ratio) fact(dl, "plateau / design", fmt(s.design_ratio));
      if (s.front_arrived) fact(dl, "front arrival", fmt(s.front_arrival_s) + " s");
      fact(dl, "trapped boulders", String(s.trapped_boulders || 0));
    }
    const members = j.members || [];
    $("members-panel").hidden = members.length === 0;
    $("members").replaceChildren(
      ...members.map((m) => el("li", "", "member " + m.index + ": " + m.state)));
    const sel = $("member-select");
    for (let i = sel.options.length - 1; i < members.length; i++) {
      const o = el("option", "", "member " + i);
      o.value = String(i);
      sel.append(o);
    }
  }

  // The results listing: the folder's own files, then each subfolder (vtk/: a file per
  // snapshot, hundreds of them) folded under one line.
  function drawFiles() {
    const ul = $("files");
    const files = page.files || [];
    const top = files.filter((f) => !f.name.includes("/"));
    const folders = new Map();
    for (const f of files.filter((f) => f.name.includes("/"))) {
      const d = f.name.slice(0, f.name.indexOf("/") + 1);
      if (!folders.has(d)) folders.set(d, []);
      folders.get(d).push(f);
    }
    const items = top.map(fileItem);
    for (const [d, list] of folders) {
      const li = el("li");
      const det = el("details");
      det.append(el("summary", "", d + " (" + list.length + " files)"));
      const inner = el("ul");
      inner.append(...list.map(fileItem));
      det.append(inner);
      li.append(det);
      items.push(li);
    }
    ul.replaceChildren(...items);
    $("no-files").hidden = files.length > 0;
  }

  function fileItem(f) {
    const li = el("li");
    const a = el("a", "", f.name);
    const url = "/api/jobs/" + encodeURIComponent(page.selected) + "/files/" +
                f.name.split("/").map(encodeURIComponent).join("/");
    a.href = url;
    a.download = f.name.split("/").pop();
    // A link cannot carry the Authorization header: with a token the file is fetched here and
    // handed to the browser as a download.
    a.addEventListener("click", (ev) => {
      if (!page.token) return;
      ev.preventDefault();
      download(url, a.download).catch(showError);
    });
    li.append(a, el("span", "muted", " " + fmt(f.bytes / 1024) + " KiB"));
    return li;
  }

  async function download(url, name) {
    const r = await fetch(url, { headers: { Authorization: "Bearer " + page.token } });
    if (!r.ok) throw new Error(name + ": " + r.status);
    const blob = URL.createObjectURL(await r.blob());
    const a = el("a");
    a.href = blob;
    a.download = name;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(blob), 10000);
  }

  // --- the chart ----------------------------------------------------------------------------

  // A step of 1, 2 or 5 times a power of ten giving about `count` ticks over the span.
  function niceStep(span, count) {
    const raw = span / Math.max(1, count);
    const p = Math.pow(10, Math.floor(Math.log10(raw)));
    const m = raw / p;
    return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
  }

  function drawChart() {
    const canvas = $("chart");
    const job = page.job;
    const member = $("member-select").value;
    const shown = member === "all" ? page.samples
                                   : page.samples.filter((s) => String(s.ensemble_member) === member);
    // what a test (or a person with the inspector) reads off the page
    canvas.dataset.points = page.samples.length;
    canvas.dataset.job = page.selected;
    canvas.dataset.state = job ? job.state : "";
    canvas.dataset.done = page.done ? "true" : "false";

    const dpr = window.devicePixelRatio || 1;
    const w = canvas.clientWidth || 800, h = canvas.clientHeight || 420;
    canvas.width = Math.round(w * dpr);
    canvas.height = Math.round(h * dpr);
    const g = canvas.getContext("2d");
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, w, h);
    const L = 72, R = 16, T = 14, B = 44;
    const pw = w - L - R, ph = h - T - B;

    let tMax = job && job.end_time_s > 0 ? job.end_time_s : 1;
    let lo = 0, hi = 0;
    for (const s of shown) {
      if (s.t_s > tMax) tMax = s.t_s;
      for (const c of SERIES) {
        const v = s[c.key];
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
    }
    const design = job && job.design_load_n > 0 ? job.design_load_n : 0;
    if (design > hi) hi = design;
    if (hi - lo <= 0) hi = lo + 1;
    const pad = 0.05 * (hi - lo);
    hi += pad;
    if (lo < 0) lo -= pad;
    // kN once the values pass 10 kN, so that the labels stay short
    const kN = Math.max(Math.abs(lo), Math.abs(hi)) > 1e4;
    const scale = kN ? 1000 : 1;
    const x = (t) => L + (t / tMax) * pw;
    const y = (v) => T + ph - ((v - lo) / (hi - lo)) * ph;

    g.font = "12px system-ui, sans-serif";
    g.lineWidth = 1;
    g.strokeStyle = "#e4e7ec";
    g.fillStyle = "#667085";
    // grid and tick labels
    const ys = niceStep((hi - lo) / scale, 6) * scale;
    g.textAlign = "right";
    g.textBaseline = "middle";
    for (let v = Math.ceil(lo / ys) * ys; v <= hi + 1e-9 * ys; v += ys) {
      g.beginPath();
      g.moveTo(L, y(v));
      g.lineTo(L + pw, y(v));
      g.stroke();
      g.fillText(fmt(v / scale, 4), L - 6, y(v));
    }
    const xs = niceStep(tMax, 10);
    g.textAlign = "center";
    g.textBaseline = "top";
    for (let t = 0; t <= tMax + 1e-9 * xs; t += xs) {
      g.beginPath();
      g.moveTo(x(t), T);
      g.lineTo(x(t), T + ph);
      g.stroke();
      g.fillText(fmt(t, 4), x(t), T + ph + 6);
    }
    // axes and their units
    g.strokeStyle = "#1d2330";
    g.beginPath();
    g.moveTo(L, T);
    g.lineTo(L, T + ph);
    g.lineTo(L + pw, T + ph);
    g.stroke();
    g.fillStyle = "#1d2330";
    g.fillText("time (s)", L + pw / 2, T + ph + 24);
    g.save();
    g.translate(16, T + ph / 2);
    g.rotate(-Math.PI / 2);
    g.textBaseline = "middle";
    g.fillText(kN ? "load along the flow (kN)" : "load along the flow (N)", 0, 0);
    g.restore();

    // the design load, dashed across the whole plot
    if (design > 0) {
      g.save();
      g.setLineDash([8, 5]);
      g.strokeStyle = DESIGN_COLOR;
      g.lineWidth = 1.4;
      g.beginPath();
      g.moveTo(L, y(design));
      g.lineTo(L + pw, y(design));
      g.stroke();
      g.restore();
    }
    // one polyline per method; a new ensemble member starts a new line (its time starts at 0)
    g.save();
    g.beginPath();
    g.rect(L, T, pw, ph);
    g.clip();
    g.lineJoin = "round";
    for (const c of SERIES) {
      g.strokeStyle = c.color;
      g.lineWidth = c.width;
      g.beginPath();
      let prev = -1;
      for (const s of shown) {
        const px = x(s.t_s), py = y(s[c.key]);
        if (s.ensemble_member !== prev) g.moveTo(px, py);
        else g.lineTo(px, py);
        prev = s.ensemble_member;
      }
      g.stroke();
    }
    g.restore();
    if (shown.length === 0) {
      g.textAlign = "center";
      g.fillStyle = "#667085";
      g.fillText(job && job.state === "QUEUED" ? "queued: no samples yet" : "no samples yet",
                 L + pw / 2, T + ph / 2);
    }
    drawLegend(shown, design, job);
  }

  function drawLegend(shown, design, job) {
    const last = shown.length ? shown[shown.length - 1] : null;
    const items = SERIES.map((c) => {
      const li = el("li");
      const sw = el("span", "swatch");
      sw.style.borderTopColor = c.color;
      sw.style.borderTopWidth = Math.max(3, Math.min(c.width, 6)) + "px";
      let label = c.label;
      if (c.key === "measured_n" && job) label += " (= " + (METHOD_NAMES[job.measured_by] || job.measured_by) + ")";
      li.append(sw, el("span", "", label), el("span", "value", last ? force(last[c.key]) : ""));
      return li;
    });
    if (design > 0) {
      const li = el("li");
      const sw = el("span", "swatch dashed");
      sw.style.borderTopColor = DESIGN_COLOR;
      li.append(sw, el("span", "", "design load, Eq. 24"), el("span", "value", force(design)));
      items.push(li);
    }
    $("legend").replaceChildren(...items);
  }

  // --- polling ------------------------------------------------------------------------------

  async function refreshJob() {
    const gen = page.generation;
    const id = page.selected;
    const job = await api("/api/jobs/" + encodeURIComponent(id));
    if (gen !== page.generation) return;
    page.job = job;
    // every sample since the last poll, in as many requests as the server's batches need
    for (;;) {
      const r = await api("/api/jobs/" + encodeURIComponent(id) + "/loads?from=" + page.next);
      if (gen !== page.generation) return;
      for (const s of r.samples) page.samples.push(s);
      page.next = r.next;
      // over once the job record read before these samples said the job had ended: nothing
      // lands in the log after a final state, so these were the last samples
      page.done = r.done && isFinal(page.job.state);
      if (!r.more) break;
    }
    if (page.done && !page.files) {
      page.files = (await api("/api/jobs/" + encodeURIComponent(id) + "/files")).files;
      if (gen !== page.generation) return;
    }
    drawJob();
    drawFiles();
    drawChart();
  }

  async function tick() {
    page.timer = 0;
    try {
      const r = await api("/api/jobs");
      page.jobs = r.jobs;
      $("auth").hidden = true;
      $("forget-token").hidden = !page.token;
      if (!page.selected && page.jobs.length) {
        // the running job if there is one, else the newest
        const running = page.jobs.find((j) => j.state === "RUNNING");
        select((running || page.jobs[page.jobs.length - 1]).id);
        return;
      }
      drawJobs();
      // the chart is polled until its job has ended and every sample is drawn
      if (page.selected && !page.done) await refreshJob();
      $("status").textContent = "updated " + new Date().toLocaleTimeString();
    } catch (e) {
      showError(e);
      if (e instanceof Unauthorized) return;  // until a token is given
    }
    const busy = page.jobs.some((j) => !isFinal(j.state)) || (page.selected && !page.done);
    schedule(busy ? POLL_MS : IDLE_POLL_MS);
  }

  function schedule(ms) {
    if (page.timer) clearTimeout(page.timer);
    page.timer = setTimeout(tick, ms);
  }

  function showError(e) {
    if (e instanceof Unauthorized) {
      $("auth").hidden = false;
      $("auth-message").textContent = e.message;
      $("token-input").focus();
    }
    $("status").textContent = e.message;
  }

  // --- start --------------------------------------------------------------------------------

  $("token-form").addEventListener("submit", (ev) => {
    ev.preventDefault();
    page.token = $("token-input").value.trim();
    $("token-input").value = "";
    sessionStorage.setItem(TOKEN_KEY, page.token);
    schedule(0);
  });
  $("forget-token").addEventListener("click", () => {
    sessionStorage.removeItem(TOKEN_KEY);
    page.token = "";
    location.reload();
  });
  $("member-select").addEventListener("change", drawChart);
  window.addEventListener("resize", drawChart);
  window.addEventListener("hashchange", () => {
    const f = new URLSearchParams(location.hash.slice(1));
    if (f.has("token")) readFragment();
    if (f.get("job") && f.get("job") !== page.selected) select(f.get("job"));
  });
  readFragment();
  tick();
})();
