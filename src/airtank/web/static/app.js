// airtank web app: builds the case JSON from the form, validates it live through
// /api/validate, runs it through /api/run and shows the plot and the numbers.
"use strict";
(function () {
  const form = document.getElementById("case-form");
  const kindSel = document.getElementById("f-kind");
  const thermalSel = document.getElementById("f-thermal");
  const statusEl = document.getElementById("status");
  const P_ATM = 101325;
  let timer = null;
  let seq = 0;

  function kind() { return kindSel.value; }
  function resolve(key) { return key.startsWith("@.") ? kind() + key.slice(1) : key; }

  function visible(el) {
    for (let e = el; e && e !== form; e = e.parentElement) {
      if (e.hidden) return false;
    }
    return true;
  }

  function updateVisibility() {
    const k = kind();
    form.querySelectorAll(".only").forEach(function (el) {
      el.hidden = el.dataset.kinds.split(" ").indexOf(k) < 0;
    });
    form.querySelectorAll(".only-thermal").forEach(function (el) {
      el.hidden = el.dataset.thermal !== thermalSel.value;
    });
  }

  function buildCase() {
    const c = { kind: kind() };
    form.querySelectorAll("[data-key]").forEach(function (el) {
      if (el.dataset.key === "kind" || !visible(el)) return;
      let v = el.value.trim();
      if (v === "") return;
      const key = resolve(el.dataset.key);
      const parts = key.split(".");
      let val = v;
      if (el.dataset.number) {
        const x = Number(v);
        val = Number.isFinite(x) ? x : v;
      }
      if (parts.length === 1) { c[parts[0]] = val; return; }
      c[parts[0]] = c[parts[0]] || {};
      c[parts[0]][parts[1]] = val;
    });
    if (!c.tank) c.tank = {};
    if (!c[kind()]) c[kind()] = {};
    return c;
  }

  function clearErrors() {
    form.querySelectorAll("[data-error]").forEach(function (el) { el.textContent = ""; });
    form.querySelectorAll("[aria-invalid]").forEach(function (el) { el.removeAttribute("aria-invalid"); });
  }

  function showErrors(errors) {
    clearErrors();
    const general = [];
    errors.forEach(function (e) {
      let key = e.param || "case";
      const k = kind();
      let slot = form.querySelector('[data-error="' + CSS.escape(key) + '"]');
      if (!slot && key.startsWith(k + ".")) {
        slot = form.querySelector('[data-error="' + CSS.escape("@" + key.slice(k.length)) + '"]');
      }
      if (slot && slot.id !== "general-error" && visible(slot)) {
        slot.textContent = e.msg;
        const input = slot.parentElement.querySelector("input, select");
        if (input) input.setAttribute("aria-invalid", "true");
      } else {
        general.push(e.msg);
      }
    });
    document.getElementById("general-error").textContent = general.join(" · ");
  }

  async function post(url, body) {
    const r = await fetch(url, { method: "POST", headers: { "Content-Type": "application/json" },
                                 body: JSON.stringify(body) });
    let data = null;
    const ct = r.headers.get("content-type") || "";
    data = ct.indexOf("json") >= 0 ? await r.json() : await r.text();
    return { status: r.status, data: data };
  }

  function detailErrors(data) {
    if (data && Array.isArray(data.detail)) return data.detail;
    return [{ param: "case", msg: typeof data === "string" ? data : JSON.stringify(data) }];
  }

  async function validate() {
    const my = ++seq;
    try {
      const r = await post("/api/validate", buildCase());
      if (my !== seq) return false;
      if (r.status === 200) { showErrors(r.data.errors); return r.data.valid; }
      showErrors(detailErrors(r.data));
    } catch (err) {
      showErrors([{ param: "case", msg: "cannot reach the airtank server: " + err }]);
    }
    return false;
  }

  function schedule() {
    clearTimeout(timer);
    timer = setTimeout(validate, 250);
  }

  function fmt(x, d) { return Number(x).toPrecision(d || 5).replace(/\.?0+(e|$)/, "$1"); }

  function row(name, value, id) {
    const tr = document.createElement("tr");
    const th = document.createElement("th"); th.textContent = name;
    const td = document.createElement("td"); td.textContent = value;
    if (id) td.id = id;
    tr.appendChild(th); tr.appendChild(td);
    return tr;
  }

  function showResults(res) {
    const sec = document.getElementById("results");
    sec.hidden = false;
    const tbl = document.getElementById("numbers");
    tbl.innerHTML = "";
    const ul = document.getElementById("assumptions");
    ul.innerHTML = "";
    (res.result.steps || []).forEach(function (st, i) {
      const f = st.final;
      const pfx = res.result.steps.length > 1 ? st.name + ": " : "";
      tbl.appendChild(row(pfx + (st.reached ? "time to target" : "run time"), fmt(st.time_s) + " s", i === 0 ? "r-time" : null));
      tbl.appendChild(row(pfx + "final pressure", fmt(f.p_Pa / 1e5) + " bar(a) = " + fmt((f.p_Pa - P_ATM) / 1e5) + " bar(g)", i === 0 ? "r-p" : null));
      tbl.appendChild(row(pfx + "final gas temperature", fmt(f.T_K - 273.15, 4) + " °C", i === 0 ? "r-T" : null));
      tbl.appendChild(row(pfx + "min / max gas temperature", fmt(st.T_min_K - 273.15, 4) + " / " + fmt(st.T_max_K - 273.15, 4) + " °C"));
      tbl.appendChild(row(pfx + "mass of air at the end", fmt(f.m_kg) + " kg"));
      const ph = st.phases.map(function (p) { return p.port + " " + p.regime + " " + fmt(p.t_end_s - p.t_start_s, 4) + " s"; });
      tbl.appendChild(row(pfx + "phases", ph.join(", "), i === 0 ? "r-phases" : null));
      const en = Array.isArray(st.energy) ? st.energy[0] : st.energy;
      tbl.appendChild(row(pfx + "heat from the wall Q", fmt(en.Q_J / 1e3) + " kJ (balance residual " + fmt(en.energy_balance_error_J, 2) + " J)"));
      tbl.appendChild(row(pfx + "model", st.thermal + ", " + st.gas.backend + " (" + st.gas.fluid + ")", i === 0 ? "r-model" : null));
      if (st.steady_state) tbl.appendChild(row(pfx + "steady state", fmt(st.steady_state.p_Pa / 1e5) + " bar(a)"));
      st.assumptions.forEach(function (a) {
        const li = document.createElement("li"); li.textContent = pfx + a; ul.appendChild(li);
      });
    });
    document.getElementById("dl-json").href = res.links.json;
    document.getElementById("dl-csv").href = res.links.csv;
    document.getElementById("dl-report").href = res.links.report;
    document.getElementById("dl-toml").href = res.links.toml;
    if (res.figure && window.Plotly) {
      Plotly.newPlot("plot", res.figure.data, res.figure.layout, { responsive: true, displaylogo: false });
    }
  }

  form.addEventListener("submit", async function (ev) {
    ev.preventDefault();
    statusEl.textContent = "running…";
    document.getElementById("run").disabled = true;
    try {
      const r = await post("/api/run", buildCase());
      if (r.status === 200) {
        clearErrors();
        showResults(r.data);
        statusEl.textContent = "done in " + fmt(r.data.elapsed_s, 3) + " s";
      } else {
        showErrors(detailErrors(r.data));
        statusEl.textContent = "not run: see the messages";
      }
    } catch (err) {
      statusEl.textContent = "error: " + err;
    } finally {
      document.getElementById("run").disabled = false;
    }
  });

  // starting values that make each scenario runnable; fields the user typed into are kept
  const PRESETS = {
    "discharge": { "f-tank-p0": "7 bar(g)", "f-until": "1 bar(g)", "f-duration": "" },
    "charge": { "f-tank-p0": "0 bar(g)", "f-until": "7 bar(g)", "f-duration": "" },
    "charge-discharge": { "f-tank-p0": "3 bar(g)", "f-until": "", "f-duration": "2 min" },
    "transfer": { "f-tank-p0": "12 bar(g)", "f-until": "", "f-duration": "" },
  };
  const touched = new Set();
  function applyPreset() {
    const p = PRESETS[kind()] || {};
    Object.keys(p).forEach(function (id) {
      const el = document.getElementById(id);
      if (el && !touched.has(id)) el.value = p[id];
    });
  }

  form.addEventListener("input", function (ev) {
    if (ev.target.type === "file") return;
    if (ev.target.id) touched.add(ev.target.id);
    schedule();
  });
  kindSel.addEventListener("change", function () { applyPreset(); updateVisibility(); schedule(); });
  thermalSel.addEventListener("change", function () { updateVisibility(); schedule(); });

  document.getElementById("save-case").addEventListener("click", async function () {
    const r = await fetch("/api/case/toml", { method: "POST", headers: { "Content-Type": "application/json" },
                                              body: JSON.stringify(buildCase()) });
    if (r.status !== 200) { showErrors(detailErrors(await r.json())); return; }
    const blob = await r.blob();
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = "case.toml";
    document.body.appendChild(a); a.click(); a.remove();
  });

  function fill(c) {
    form.querySelectorAll("[data-key]").forEach(function (el) {
      if (el.tagName === "INPUT") el.value = "";
    });
    if (c.kind && c.kind !== "sequence") kindSel.value = c.kind;
    updateVisibility();
    form.querySelectorAll("[data-key]").forEach(function (el) {
      const key = resolve(el.dataset.key);
      const parts = key.split(".");
      let v = parts.length === 1 ? c[parts[0]] : (c[parts[0]] || {})[parts[1]];
      if (v === undefined || key === "kind") return;
      el.value = String(v);
      if (el.id) touched.add(el.id);
    });
    updateVisibility();
    validate();
  }

  document.getElementById("load-case").addEventListener("change", async function (ev) {
    const file = ev.target.files[0];
    if (!file) return;
    const text = await file.text();
    const r = await post("/api/case/parse", { toml: text });
    seq++;  // a validation still in flight must not overwrite these messages
    clearTimeout(timer);
    if (r.status === 200 && r.data.case.kind === "sequence") {
      showErrors([{ param: "case", msg: file.name + " is a sequence of steps: the form holds one scenario; " +
                   "run it with 'airtank run " + file.name + " --out DIR' (or POST it to /api/run)" }]);
      statusEl.textContent = "cannot load " + file.name;
    } else if (r.status === 200) { fill(r.data.case); statusEl.textContent = "loaded " + file.name; }
    else { showErrors(detailErrors(r.data)); statusEl.textContent = "cannot load " + file.name; }
    ev.target.value = "";
  });

  updateVisibility();
  validate();
})();
