// The live view's script: follows the event stream and draws the panels and the SVG plots.
// Everything from the server goes into the page as text (textContent), never as markup.
"use strict";
(function () {
  const token = new URLSearchParams(location.search).get("token") || "";
  const q = "?token=" + encodeURIComponent(token);
  const $ = (id) => document.getElementById(id);
  const NS = "http://www.w3.org/2000/svg";
  let updates = 0, last = null, ended = false;

  function hms(s) {
    if (s == null || !isFinite(s)) return "-";
    s = Math.max(0, Math.round(s));
    const h = Math.floor(s / 3600), m = Math.floor((s % 3600) / 60), r = s % 60;
    return (h ? h + " h " : "") + (h || m ? m + " min " : "") + r + " s";
  }
  const num = (v, d) => (v == null || !isFinite(v) ? "-" : Number(v).toFixed(d));
  const text = (id, t) => { $(id).textContent = t; };

  // --- SVG plots -------------------------------------------------------------------------
  function el(name, attrs, parent) {
    const e = document.createElementNS(NS, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function ticks(lo, hi, n) {
    if (!(hi > lo)) { hi = lo + 1; }
    const raw = (hi - lo) / n, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((f) => f * mag).find((s) => raw <= s);
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(+v.toPrecision(12));
    return out;
  }
  function extent(values, pad) {
    let lo = Infinity, hi = -Infinity;
    for (const v of values) if (isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    if (lo === Infinity) return [0, 1];
    if (lo === hi) { lo -= 0.5; hi += 0.5; }
    const p = (hi - lo) * pad;
    return [lo - p, hi + p];
  }
  // opt: {xlabel, ylabel, series: [{pts: [[x, y]], color, line, label, y2}], hlines: [{y, color,
  // label}], marks: [{x, y, label, color}], ylabel2}
  function plot(svg, opt) {
    while (svg.firstChild) svg.removeChild(svg.firstChild);
    const W = 600, H = 300, L = 56, R = opt.ylabel2 ? 56 : 14, T = 14, B = 40;
    const main = opt.series.filter((s) => !s.y2), right = opt.series.filter((s) => s.y2);
    const xs = [], ys = [], y2s = [];
    for (const s of opt.series) for (const p of s.pts) { xs.push(p[0]); (s.y2 ? y2s : ys).push(p[1]); }
    for (const h of opt.hlines || []) ys.push(h.y);
    for (const m of opt.marks || []) { xs.push(m.x); ys.push(m.y); }
    if (!xs.length) {
      el("text", { x: W / 2, y: H / 2, "text-anchor": "middle" }, svg).textContent = opt.empty || "no data yet";
      return;
    }
    const [x0, x1] = extent(xs, 0.02), [y0, y1] = opt.yFrom0 ? [0, extent(ys, 0.08)[1]] : extent(ys, 0.08);
    const [z0, z1] = extent(y2s, 0.08);
    const sx = (x) => L + ((x - x0) / (x1 - x0)) * (W - L - R);
    const sy = (y) => H - B - ((y - y0) / (y1 - y0)) * (H - T - B);
    const sz = (y) => H - B - ((y - z0) / (z1 - z0)) * (H - T - B);
    for (const t of ticks(x0, x1, 6)) {
      el("line", { x1: sx(t), x2: sx(t), y1: T, y2: H - B, class: "grid" }, svg);
      el("text", { x: sx(t), y: H - B + 14, "text-anchor": "middle" }, svg).textContent = +t.toPrecision(6);
    }
    for (const t of ticks(y0, y1, 5)) {
      el("line", { x1: L, x2: W - R, y1: sy(t), y2: sy(t), class: "grid" }, svg);
      el("text", { x: L - 5, y: sy(t) + 4, "text-anchor": "end" }, svg).textContent = +t.toPrecision(6);
    }
    if (right.length) for (const t of ticks(z0, z1, 5)) {
      el("text", { x: W - R + 5, y: sz(t) + 4 }, svg).textContent = +t.toPrecision(6);
    }
    el("path", { d: `M${L} ${T}V${H - B}H${W - R}`, class: "axis", fill: "none" }, svg);
    el("text", { x: (L + W - R) / 2, y: H - 6, "text-anchor": "middle" }, svg).textContent = opt.xlabel;
    el("text", { x: 12, y: (T + H - B) / 2, "text-anchor": "middle",
      transform: `rotate(-90 12 ${(T + H - B) / 2})` }, svg).textContent = opt.ylabel;
    if (opt.ylabel2) el("text", { x: W - 8, y: (T + H - B) / 2, "text-anchor": "middle",
      transform: `rotate(90 ${W - 8} ${(T + H - B) / 2})` }, svg).textContent = opt.ylabel2;
    for (const h of opt.hlines || []) {
      el("line", { x1: L, x2: W - R, y1: sy(h.y), y2: sy(h.y), stroke: h.color,
        "stroke-dasharray": "6 4", "stroke-width": 1.5 }, svg);
      el("text", { x: L + 6, y: sy(h.y) - 4, style: `fill:${h.color}` }, svg).textContent = h.label;
    }
    for (const s of opt.series) {
      const fy = s.y2 ? sz : sy;
      const d = s.pts.filter((p) => isFinite(p[1])).map((p, i) =>
        (s.line ? (i ? "L" : "M") : "M") + sx(p[0]).toFixed(1) + " " + fy(p[1]).toFixed(1) + (s.line ? "" : "h0")).join("");
      el("path", s.line ? { d, stroke: s.color, fill: "none", "stroke-width": 1.4 }
        : { d, stroke: s.color, fill: "none", "stroke-width": 4, "stroke-linecap": "round", opacity: 0.75 }, svg);
    }
    for (const m of opt.marks || []) {
      el("circle", { cx: sx(m.x), cy: sy(m.y), r: 7, fill: "none", stroke: m.color, "stroke-width": 2.5 }, svg);
      el("text", { x: sx(m.x) - 10, y: sy(m.y) - 10, "text-anchor": "end", style: `fill:${m.color}` }, svg).textContent = m.label;
    }
    // The legend, top right.
    let lx = W - R - 10 - opt.series.filter((s) => s.label).reduce((w, s) => w + 24 + 6.5 * s.label.length, 0);
    for (const s of opt.series) {
      if (!s.label) continue;
      el("rect", { x: lx, y: T + 4, width: 10, height: 10, fill: s.color }, svg);
      const t = el("text", { x: lx + 14, y: T + 13 }, svg);
      t.textContent = s.label;
      lx += 24 + 6.5 * s.label.length;
    }
  }

  // --- panels -----------------------------------------------------------------------------
  const css = getComputedStyle(document.documentElement);
  const color = (v) => css.getPropertyValue(v).trim();
  function drawTrace(tr) {
    text("trace-op", !tr ? "" : "(operation " + tr.op + (tr.kept ? ", kept in trace_" + tr.op + ".csv)" : ")"));
    $("trace-op").dataset.op = tr ? tr.op : "";
    const pts = (ys) => tr.t_ms.map((t, i) => [t, ys[i]]);
    plot($("plot-trace"), tr ? {
      xlabel: "time from trigger (ms)", ylabel: "contact voltage (V)", ylabel2: "load current (A)",
      series: [{ pts: pts(tr.volts), color: color("--elec"), line: true, label: "voltage" },
        { pts: pts(tr.amps), color: color("--mech"), line: true, label: "current", y2: true }],
    } : { series: [], empty: "no recorded make yet" });
  }
  function drawBounce(b) {
    const s = (pts, i, c, label, line) => ({ pts: pts.map((p) => [p[0], p[i]]), color: c, label });
    plot($("plot-bounce"), {
      xlabel: "operation", ylabel: "bounce time (ms)", yFrom0: true,
      series: [s(b.mechanical, 1, color("--mech"), "mechanical T"), s(b.electrical, 1, color("--elec"), "electrical T"),
        s(b.electrical, 2, "#f59f00", "electrical T'")],
    });
  }
  function drawCycles(c) {
    const max = Math.max(0, ...c.map((p) => Math.max(p[0], p[1])));
    plot($("plot-cycles"), {
      xlabel: "T'm, mean subsequent mechanical bounce (ms)", ylabel: "T'e (ms)",
      series: [{ pts: c.map((p) => [p[0], p[1]]), color: color("--elec"), label: "cycle means" },
        { pts: [[0, 0], [max, max]], color: "#adb5bd", line: true, label: "T'e = T'm" }],
      empty: "no cycle yet",
    });
  }
  function drawResistance(r, s) {
    const eol = r.end_of_life;
    const at = eol && r.points.find((p) => p[0] >= eol.op);
    plot($("plot-resistance"), {
      xlabel: "operation", ylabel: "contact resistance (mOhm)", yFrom0: true,
      series: [{ pts: r.points.filter((p) => !p[2]).map((p) => [p[0], p[1]]), color: color("--mech"), line: true, label: "measured" },
        { pts: r.points.filter((p) => p[2]).map((p) => [p[0], p[1]]), color: color("--warn"), label: "lower bound" }],
      hlines: r.limit_mohm != null ? [{ y: r.limit_mohm, color: color("--bad"), label: "limit " + num(r.limit_mohm, 2) + " mOhm" }] : [],
      marks: at ? [{ x: at[0], y: at[1], color: color("--bad"), label: "end of life, op " + eol.op }] : [],
      empty: s.experiment === "exp2" ? "no measurement yet" : "this campaign measures no resistance",
    });
  }
  function drawFaults(s) {
    const body = $("faults").tBodies[0];
    while (body.firstChild) body.removeChild(body.firstChild);
    for (const f of s.faults.slice().reverse()) {
      const tr = body.insertRow();
      const what = f.stopped ? "stopped the campaign" : "retried " + f.retry + ", went on";
      for (const [v, cls] of [[f.op], [f.cycle], [num(f.time_s, 3)], [f.fault], [what, f.stopped ? "stopped" : ""]]) {
        const td = tr.insertCell();
        td.textContent = v;
        if (cls) td.className = cls;
      }
    }
    $("no-faults").hidden = s.faults_total > 0;
    text("fault-count", (s.faults_total - s.retries) + " / " + s.retries);
  }
  function flatten(prefix, v, rows) {
    if (v && typeof v === "object" && !Array.isArray(v)) {
      for (const k of Object.keys(v)) flatten(prefix ? prefix + "." + k : k, v[k], rows);
    } else rows.push([prefix, Array.isArray(v) ? JSON.stringify(v) : String(v)]);
  }
  function drawSettings(s) {
    if (last && JSON.stringify(last.campaign) === JSON.stringify(s.campaign)) return;
    const body = $("settings").tBodies[0];
    while (body.firstChild) body.removeChild(body.firstChild);
    const rows = [];
    flatten("", s.campaign, rows);
    for (const [k, v] of rows) { const tr = body.insertRow(); tr.insertCell().textContent = k; tr.insertCell().textContent = v; }
  }
  function drawFiles(s) {
    if (last && last.files.join() === s.files.join()) return;
    const ul = $("files");
    while (ul.firstChild) ul.removeChild(ul.firstChild);
    for (const f of s.files) {
      const a = document.createElement("a");
      a.href = "files/" + encodeURIComponent(f) + q;
      a.textContent = f;
      ul.appendChild(document.createElement("li")).appendChild(a);
    }
  }
  function drawHead(s) {
    text("name", s.name);
    document.title = s.name + ": live view";
    text("experiment", s.experiment === "exp1" ? "Experiment 1: d.c. bounce" : "Experiment 2: a.c. endurance");
    const st = String(s.status);
    text("status", st);
    $("status").className = "badge " + st.split(":")[0];
    const stop = $("stop");
    stop.hidden = !s.can_stop && !stop.classList.contains("sent");
    if (s.finished) { stop.disabled = true; }
  }
  function drawProgress(s) {
    const p = s.progress;
    text("ops", p.ops_done.toLocaleString("en") + " of " + p.ops_total.toLocaleString("en"));
    $("ops").dataset.done = p.ops_done;
    text("cycles", p.cycle.toLocaleString("en") + " of " + p.cycles_total.toLocaleString("en"));
    $("bar-fill").style.width = (p.ops_total ? (100 * p.ops_done) / p.ops_total : 0) + "%";
    text("eta", s.finished ? "ended" : p.quiet ? "no news from the run for " + hms(p.quiet_s) : hms(p.eta_s));
    text("simulated", p.timed ? hms(p.simulated_s) : "-");
    text("wall", p.timed ? hms(p.wall_s) : "-");
    $("dropped").hidden = !s.dropped;
    text("dropped", s.dropped + " updates were skipped while the view was behind (the files have every row)");
  }
  function drawVerdict(s) {
    const v = s.verdict, v$ = $("verdict");
    const word = v ? v.verdict : s.finished ? String(s.status) : "running";
    v$.textContent = word;
    v$.className = "verdict " + word.split(":")[0];
    // The firmware's reason says where; without a verdict, the summary's words on the stop.
    const detail = s.summary && s.summary.stop_detail;
    text("verdict-reason", v ? v.reason : detail || "");
  }
  function render(s) {
    drawHead(s); drawProgress(s); drawVerdict(s); drawFaults(s); drawSettings(s); drawFiles(s);
    drawTrace(s.trace); drawBounce(s.bounce);
    $("cycles-panel").hidden = s.experiment !== "exp1";
    if (s.experiment === "exp1") drawCycles(s.cycles);
    $("resistance-panel").hidden = s.experiment !== "exp2" && !s.resistance.points.length;
    drawResistance(s.resistance, s);
    last = s;
    ended = s.finished;
    updates += 1;
    $("updates").dataset.count = updates;
    text("updates", updates + " updates");
  }

  // --- the stop button: one press arms it, a second within 5 s sends the stop ----------------
  let armed = null;
  $("stop").addEventListener("click", () => {
    const b = $("stop");
    if (!armed) {
      b.classList.add("armed");
      b.textContent = "Press again to stop";
      armed = setTimeout(() => { armed = null; b.classList.remove("armed"); b.textContent = "Stop the run"; }, 5000);
      return;
    }
    clearTimeout(armed); armed = null;
    b.disabled = true;
    b.classList.add("sent");
    b.textContent = "Stopping...";
    fetch("stop" + q, { method: "POST" }).then((r) => {
      b.textContent = r.ok ? "Stop requested" : "Stop refused (" + r.status + ")";
    }).catch(() => { b.textContent = "Stop failed"; b.disabled = false; });
  });

  // --- the event stream ------------------------------------------------------------------------
  const es = new EventSource("events" + q);
  es.addEventListener("snapshot", (e) => {
    text("conn", "live");
    try { render(JSON.parse(e.data)); } catch (err) { text("conn", "bad update: " + err); }
  });
  es.onerror = () => {
    if (ended) { text("conn", "run ended; the last state is shown"); es.close(); }
    else text("conn", "reconnecting...");
  };
})();
