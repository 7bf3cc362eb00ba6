// airtank web app, workflow pages (/workflow/KIND): a form generated from a case file (GET
// /api/workflow/KIND), assembled back into TOML (/api/workflow/toml), checked live
// (/api/case/check) and run (/api/case/run) through the case API; the report shows the plots.
"use strict";
(function () {
  const kind = document.body.dataset.kind;
  const form = document.getElementById("workflow-form");
  const box = document.getElementById("sections");
  const statusEl = document.getElementById("status");
  const exSel = document.getElementById("w-example");
  let caseName = "case.toml";
  let timer = null;
  let seq = 0;

  function el(tag, attrs, text) {
    const e = document.createElement(tag);
    Object.keys(attrs || {}).forEach(function (k) { e.setAttribute(k, attrs[k]); });
    if (text !== undefined) e.textContent = text;
    return e;
  }
  function idOf(key) { return "w-" + key.replace(/[^A-Za-z0-9_-]+/g, "-"); }

  function fieldEl(f, sub) {
    const wide = f.type === "toml" || ((f.type === "array" || f.type === "str") && String(f.value).length > 40 && !f.choices);
    const d = el("div", { "class": "field" + (wide ? " wide" : "") });
    const id = idOf(f.key);
    let input;
    if (f.type === "bool") {
      const lab = el("label", { "class": "check", "for": id });
      input = el("input", { type: "checkbox", id: id });
      input.checked = !!f.value;
      lab.appendChild(input); lab.appendChild(document.createTextNode(" " + f.label));
      d.appendChild(lab);
    } else {
      d.appendChild(el("label", { "for": id }, f.label));
      if (f.choices) {  // an enumeration of the schema: a dropdown (empty = the default)
        input = el("select", { id: id });
        const opts = f.optional && f.choices.indexOf("") < 0 ? [""].concat(f.choices) : f.choices;
        opts.forEach(function (c) { input.appendChild(el("option", { value: c }, c === "" ? "(default)" : c)); });
        input.value = f.value;
      } else {
        const lines = String(f.value).split("\n").length;
        input = f.type === "toml" || lines > 1 ? el("textarea", { id: id, rows: String(Math.min(Math.max(lines, 3), 16)) })
                                               : el("input", { id: id });
        input.value = f.value;
      }
      d.appendChild(input);
    }
    input.dataset.type = f.type;
    input.dataset.key = f.key;
    if (f.help) input.dataset.help = f.help;
    if (f.help) {
      const h = el("div", { "class": "help", id: id + "-help" }, f.help);
      input.setAttribute("aria-describedby", id + "-help");
      d.appendChild(h);
    }
    if (sub !== undefined) input.dataset.sub = sub; else input.dataset.path = JSON.stringify(f.path);
    const err = el("div", { "class": "error" }); err.dataset.error = f.key;
    d.appendChild(err);
    if (f.type === "array") tableEditor(d, input, f);
    return d;
  }

  // ---- a table of [x, y] rows (demand schedule, power curve, drive cycle) with a live plot
  const SVG = "http://www.w3.org/2000/svg";
  function rowsOf(text) {  // the TOML array as written by the server: strings in double quotes
    try {
      const v = JSON.parse(String(text).replace(/,\s*\]/g, "]"));
      if (Array.isArray(v) && v.length && v.every(function (r) {
        return Array.isArray(r) && r.length === 2 && r.every(function (c) { return typeof c === "string"; });
      })) return v;
    } catch (e) { /* not a table of two columns: the text stays */ }
    return null;
  }
  function columnsOf(help) {  // "rows of [flow, power]" / "Steps of [start time, flow]" in the help
    const m = /\[([^\[\]"]+?),\s*([^\[\]"]+?)\]/.exec(help || "");
    return m ? [m[1].trim(), m[2].trim()] : ["x", "y"];
  }
  function split(q) {  // "6 h" -> [6, "h"]; null if not a number with a unit
    const m = /^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$/.exec(q);
    return m ? [parseFloat(m[1]), m[2]] : null;
  }
  function tableEditor(d, input, f) {
    const rows = rowsOf(f.value);
    if (!rows) return;
    d.classList.add("wide", "table-field");
    input.hidden = true;                       // the TOML text is still what the form sends
    const cols = columnsOf(f.help);
    const wrap = el("div", { "class": "table-editor" });
    const tbl = el("table", { "class": "rows" });
    const head = el("tr", {});
    cols.concat([""]).forEach(function (c) { head.appendChild(el("th", {}, c)); });
    tbl.appendChild(head);
    const plot = document.createElementNS(SVG, "svg");
    plot.setAttribute("class", "mini-plot");
    plot.setAttribute("viewBox", "0 0 420 220");
    const note = el("div", { "class": "help" });
    const step = /schedule/.test(f.key);       // a schedule holds each value until the next start
    function values() {
      return Array.from(tbl.querySelectorAll("tr[data-row]")).map(function (tr) {
        return Array.from(tr.querySelectorAll("input")).map(function (i) { return i.value; });
      });
    }
    function sync() {
      const v = values();
      input.value = "[\n" + v.map(function (r) { return "  " + JSON.stringify(r) + ",\n"; }).join("") + "]";
      draw(v);
      input.dispatchEvent(new Event("input", { bubbles: true }));
    }
    function addRow(r, after) {
      const tr = el("tr", {}); tr.dataset.row = "";
      r.forEach(function (c, j) {
        const td = el("td", {});
        const i = el("input", { "aria-label": cols[j] });
        i.value = c;
        i.addEventListener("input", function (ev) { ev.stopPropagation(); sync(); });
        td.appendChild(i); tr.appendChild(td);
      });
      const td = el("td", {});
      const plus = el("button", { type: "button", "class": "row-add", title: "add a row below" }, "+");
      plus.addEventListener("click", function () { addRow(r.slice(), tr); sync(); });
      const minus = el("button", { type: "button", "class": "row-remove", title: "remove this row" }, "−");
      minus.addEventListener("click", function () { if (tbl.querySelectorAll("tr[data-row]").length > 1) { tr.remove(); sync(); } });
      td.appendChild(plus); td.appendChild(minus); tr.appendChild(td);
      if (after) after.after(tr); else tbl.appendChild(tr);
    }
    function draw(v) {
      while (plot.firstChild) plot.removeChild(plot.firstChild);
      const pts = v.map(function (r) { return [split(r[0]), split(r[1])]; });
      const ok = pts.every(function (p) { return p[0] && p[1]; });
      const ux = ok ? pts[0][0][1] : "", uy = ok ? pts[0][1][1] : "";
      if (!ok || !pts.every(function (p) { return p[0][1] === ux && p[1][1] === uy; })) {
        note.textContent = "not plotted: every row needs a number with the same unit in each column";
        return;
      }
      note.textContent = "";
      const xs = pts.map(function (p) { return p[0][0]; }), ys = pts.map(function (p) { return p[1][0]; });
      let x0 = Math.min.apply(null, xs), x1 = Math.max.apply(null, xs);
      const y0 = Math.min(0, Math.min.apply(null, ys)), y1 = Math.max.apply(null, ys) || 1;
      if (step && period()) { const p = split(period()); if (p && p[1] === ux && p[0] > x1) x1 = p[0]; }
      if (x1 === x0) x1 = x0 + 1;
      const L = 50, R = 410, T = 26, B = 185;
      const X = function (x) { return L + (x - x0) / (x1 - x0) * (R - L); };
      const Y = function (y) { return B - (y - y0) / ((y1 - y0) || 1) * (B - T); };
      function line(a, b, c, e, cls) {
        const l = document.createElementNS(SVG, "line");
        [["x1", a], ["y1", b], ["x2", c], ["y2", e]].forEach(function (k) { l.setAttribute(k[0], String(k[1])); });
        l.setAttribute("class", cls); plot.appendChild(l);
      }
      function text(x, y, t, anchor) {
        const e = document.createElementNS(SVG, "text");
        e.setAttribute("x", String(x)); e.setAttribute("y", String(y)); e.setAttribute("text-anchor", anchor);
        e.setAttribute("class", "tick"); e.textContent = t; plot.appendChild(e);
      }
      line(L, B, R, B, "axis"); line(L, B, L, T, "axis");
      text(L, B + 14, String(x0), "middle"); text(R, B + 14, String(x1), "middle");
      text((L + R) / 2, B + 30, cols[0] + " [" + ux + "]", "middle");
      text(L - 4, B, String(y0), "end"); text(L - 4, T + 4, String(y1), "end");
      text(L - 4, 12, cols[1] + " [" + uy + "]", "start");
      const order = xs.map(function (x, i) { return i; }).sort(function (a, b) { return xs[a] - xs[b]; });
      let dpath = "";
      order.forEach(function (i, k) {
        dpath += (k ? (step ? " H " + X(xs[i]) + " V " : " L " + X(xs[i]) + " ") : "M " + X(xs[i]) + " ") + Y(ys[i]);
      });
      if (step) dpath += " H " + X(x1);
      const p = document.createElementNS(SVG, "path");
      p.setAttribute("d", dpath); p.setAttribute("class", "curve"); plot.appendChild(p);
    }
    function period() {  // the schedule's period next to it (same table), for the last step
      const fs = d.closest("fieldset");
      const pin = fs && Array.from(fs.querySelectorAll("[data-key]")).find(function (i) { return /\.period$|^period$/.test(i.dataset.key); });
      return pin ? pin.value : "";
    }
    rows.forEach(function (r) { addRow(r); });
    wrap.appendChild(tbl);
    const side = el("div", { "class": "plot-side" });
    side.appendChild(plot); side.appendChild(note);
    wrap.appendChild(side);
    d.insertBefore(wrap, input);
    setTimeout(function () {  // once the field is in its section: the period sets the last step's end
      const fs = d.closest("fieldset");
      if (step && fs) fs.addEventListener("input", function (ev) {
        if (/period$/.test((ev.target.dataset && ev.target.dataset.key) || "")) draw(values());
      });
      draw(values());
    }, 0);
  }

  // one folding section a TOML table: the keys the case gives, then the schema's other keys
  // folded under "more keys" (empty: the defaults apply)
  function sectionEl(s, sub) {
    const fs = el("fieldset", { "class": "section" });
    const det = el("details", { open: "" });
    det.appendChild(el("summary", {}, s.title));
    const grid = el("div", { "class": "grid" });
    const given = s.fields.filter(function (f) { return !f.optional; });
    const more = s.fields.filter(function (f) { return f.optional; });
    given.forEach(function (f) { grid.appendChild(fieldEl(f, sub ? f.path[f.path.length - 1] : undefined)); });
    det.appendChild(grid);
    if (more.length) {
      const m = el("details", { "class": "more" });
      m.appendChild(el("summary", {}, "more keys (" + more.length + ", empty: the defaults apply)"));
      const g2 = el("div", { "class": "grid" });
      more.forEach(function (f) { g2.appendChild(fieldEl(f, sub ? f.path[f.path.length - 1] : undefined)); });
      m.appendChild(g2);
      det.appendChild(m);
    }
    fs.appendChild(det);
    return fs;
  }

  function render(sections) {
    box.innerHTML = "";
    sections.forEach(function (s, i) {
      const fs = sectionEl(s, !!s.group);
      if (s.group) {
        fs.dataset.group = s.group;
        fs.dataset.groupPath = JSON.stringify(s.group_path);
        const rm = el("button", { type: "button", "class": "remove" }, "remove");
        rm.addEventListener("click", function () { fs.remove(); renumber(); changed(); });
        fs.querySelector("details").appendChild(rm);
      }
      box.appendChild(fs);
      const next = sections[i + 1];
      if (s.group && (!next || next.group !== s.group)) {
        const add = el("button", { type: "button", "class": "add" }, "add " + s.group);
        add.dataset.addGroup = s.group;
        add.addEventListener("click", function () { addGroup(s.group, add); });
        box.appendChild(add);
      }
    });
    renumber();
  }

  function groups(name) {
    return Array.from(box.querySelectorAll("fieldset")).filter(function (g) { return g.dataset.group === name; });
  }

  function renumber() {
    const seen = {};
    box.querySelectorAll("fieldset[data-group]").forEach(function (g) {
      const n = seen[g.dataset.group] = (seen[g.dataset.group] || 0) + 1;
      g.querySelector("summary").textContent = g.dataset.group + " " + n;
      g.querySelectorAll("[data-sub]").forEach(function (inp) {
        const key = g.dataset.group + "[" + (n - 1) + "]." + inp.dataset.sub;
        inp.dataset.key = key;
        inp.id = idOf(key);
        const fd = inp.closest(".field");
        const lab = fd.querySelector("label");
        if (lab && lab.htmlFor !== undefined) lab.htmlFor = inp.id;
        const h = fd.querySelector(".help");
        if (h) { h.id = inp.id + "-help"; inp.setAttribute("aria-describedby", h.id); }
        fd.querySelector("[data-error]").dataset.error = key;
      });
    });
  }

  function addGroup(name, before) {
    const gs = groups(name);
    const last = gs[gs.length - 1];
    const copy = last.cloneNode(true);
    copy.querySelector(".remove").addEventListener("click", function () { copy.remove(); renumber(); changed(); });
    copy.querySelectorAll(".table-field").forEach(function (fd) {  // a clone has no listeners: rebuild its tables
      fd.querySelector(".table-editor").remove();
      const inp = fd.querySelector("[data-type=array]");
      tableEditor(fd, inp, { value: inp.value, help: inp.dataset.help, key: inp.dataset.key });
    });
    box.insertBefore(copy, before);
    renumber();
    changed();
  }

  function fields() {
    const out = [];
    const count = {};
    box.querySelectorAll("fieldset").forEach(function (fs) {
      let idx = null;
      if (fs.dataset.group) { idx = count[fs.dataset.group] = (count[fs.dataset.group] === undefined ? 0 : count[fs.dataset.group] + 1); }
      fs.querySelectorAll("[data-type]").forEach(function (inp) {
        const path = inp.dataset.sub !== undefined ? JSON.parse(fs.dataset.groupPath).concat([idx, inp.dataset.sub])
                                                   : JSON.parse(inp.dataset.path);
        out.push({ path: path, type: inp.dataset.type, value: inp.type === "checkbox" ? inp.checked : inp.value });
      });
    });
    return out;
  }

  function clearErrors() {
    form.querySelectorAll("[data-error]").forEach(function (e) { e.textContent = ""; });
    form.querySelectorAll("[aria-invalid]").forEach(function (e) { e.removeAttribute("aria-invalid"); });
  }

  // the field a message belongs to: the key itself, a key ending with it (messages of a
  // workflow name keys inside its table), or the TOML area holding it; else the general line
  function target(param) {
    const keys = Array.from(form.querySelectorAll("[data-error]")).map(function (e) { return e.dataset.error; });
    if (keys.indexOf(param) >= 0) return param;
    const suffix = keys.filter(function (k) { return k.endsWith("." + param); });
    if (suffix.length === 1) return suffix[0];
    let best = null;
    keys.forEach(function (k) {
      if (k && (param.startsWith(k + ".") || param.startsWith(k + "[")) && (!best || k.length > best.length)) best = k;
    });
    return best || "case";
  }

  function showErrors(detail) {
    clearErrors();
    (detail || []).forEach(function (d) {
      const key = target(d.param || "case");
      const e = form.querySelector('[data-error="' + key + '"]');
      e.textContent = (e.textContent ? e.textContent + " · " : "") + d.msg;
      const inp = form.querySelector('[data-key="' + key + '"]');
      if (inp) inp.setAttribute("aria-invalid", "true");
    });
  }

  async function post(url, body) {
    const r = await fetch(url, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
    let data = null;
    try { data = await r.json(); } catch (e) { data = { detail: [{ param: "case", msg: "HTTP " + r.status }] }; }
    return { status: r.status, data: data };
  }

  async function toml() {
    const r = await post("/api/workflow/toml", { fields: fields() });
    if (r.status !== 200) { showErrors(r.data.detail); return null; }
    return r.data.toml;
  }

  async function check() {
    const mine = ++seq;
    const text = await toml();
    if (text === null || mine !== seq) return;
    statusEl.textContent = "checking…";
    const r = await post("/api/case/check", { toml: text, name: caseName });
    if (mine !== seq) return;
    if (r.status === 200) { clearErrors(); statusEl.textContent = "valid " + r.data.kind + " case"; }
    else { showErrors(r.data.detail); statusEl.textContent = "not valid: see the message"; }
  }

  function changed() { clearTimeout(timer); timer = setTimeout(check, 500); }
  form.addEventListener("input", changed);

  form.addEventListener("submit", async function (ev) {
    ev.preventDefault();
    clearTimeout(timer);
    const mine = ++seq;
    const text = await toml();
    if (text === null) { statusEl.textContent = "not run: see the message"; return; }
    statusEl.textContent = "running…";
    const r = await post("/api/case/run", { toml: text, name: caseName });
    if (mine !== seq) return;
    if (r.status !== 200) { showErrors(r.data.detail); statusEl.textContent = "not run: see the message"; return; }
    clearErrors();
    const data = r.data;
    document.getElementById("case-title").textContent = (data.title || caseName) + " (" + data.kind + ")";
    const dl = document.getElementById("downloads");
    dl.innerHTML = "";
    Object.keys(data.links).forEach(function (k) {
      const a = el("a", { href: data.links[k], id: "dl-" + k }, data.links[k].split("/").pop());
      a.download = a.textContent; dl.appendChild(a);
    });
    const tbl = document.getElementById("summary");
    tbl.innerHTML = "";
    Object.keys(data.summary || {}).forEach(function (k) {
      const v = data.summary[k];
      const tr = el("tr", {});
      tr.appendChild(el("th", {}, k));
      const td = el("td", {}, typeof v === "number" && !Number.isInteger(v) ? Number(v.toPrecision(6)).toString() : String(v));
      td.dataset.key = k;
      tr.appendChild(td); tbl.appendChild(tr);
    });
    document.getElementById("report").src = data.links.report + "?inline=true";
    document.getElementById("results").hidden = false;
    statusEl.textContent = data.elapsed_s >= 0.001 ? "done in " + Number(data.elapsed_s).toPrecision(3) + " s" : "done";
  });

  document.getElementById("save-case").addEventListener("click", async function () {
    const text = await toml();
    if (text === null) return;
    const a = el("a", { href: URL.createObjectURL(new Blob([text], { type: "application/toml" })) });
    a.download = caseName; document.body.appendChild(a); a.click(); a.remove();
  });

  document.getElementById("load-case").addEventListener("change", async function (ev) {
    const file = ev.target.files[0];
    if (!file) return;
    const r = await post("/api/workflow/form", { toml: await file.text(), name: file.name });
    ev.target.value = "";
    if (r.status !== 200) { showErrors(r.data.detail); statusEl.textContent = "cannot load " + file.name; return; }
    caseName = file.name;
    render(r.data.form);
    statusEl.textContent = "loaded " + file.name + (r.data.kind && r.data.kind !== kind ? " (a " + r.data.kind + " case)" : "");
    check();
  });

  async function loadExample(name) {
    const r = await fetch("/api/workflow/" + kind + (name ? "?example=" + encodeURIComponent(name) : ""));
    const data = await r.json();
    if (r.status !== 200) { showErrors(data.detail); statusEl.textContent = "no example: load a case file"; return; }
    if (!exSel.options.length) {
      data.examples.forEach(function (n) { exSel.appendChild(el("option", { value: n }, n)); });
    }
    exSel.value = data.example;
    caseName = data.example;
    render(data.form);
    statusEl.textContent = "example " + data.example;
    check();
  }
  exSel.addEventListener("change", function () { loadExample(exSel.value); });
  loadExample(null);
})();
