// airtank web app, "fit a log": uploads the log to /api/fit/flow and shows the values and the plot.
"use strict";
(function () {
  const form = document.getElementById("fit-form");
  const statusEl = document.getElementById("status");

  function fmt(x, d) { return Number(x).toPrecision(d || 5).replace(/\.?0+(e|$)/, "$1"); }

  function showErrors(detail) {
    form.querySelectorAll("[data-error]").forEach(function (el) { el.textContent = ""; });
    const general = [];
    detail.forEach(function (e) {
      const slot = form.querySelector('[data-error="' + CSS.escape(e.param || "") + '"]');
      if (slot) slot.textContent = e.msg; else general.push(e.msg);
    });
    document.getElementById("general-error").textContent = general.join(" · ");
  }

  function row(tbl, name, value, id) {
    const tr = document.createElement("tr");
    const th = document.createElement("th"); th.textContent = name;
    const td = document.createElement("td"); td.textContent = value; if (id) td.id = id;
    tr.appendChild(th); tr.appendChild(td); tbl.appendChild(tr);
  }

  form.addEventListener("submit", async function (ev) {
    ev.preventDefault();
    const fd = new FormData();
    const file = document.getElementById("f-log").files[0];
    if (!file) { showErrors([{ param: "log", msg: "choose a log file (CSV or .xlsx)" }]); return; }
    fd.append("log", file);
    ["volume", "back", "supply", "thermal", "n"].forEach(function (k) {
      const v = form.elements[k].value.trim();
      if (v !== "") fd.append(k, v);
    });
    statusEl.textContent = "fitting…";
    const token = document.querySelector('meta[name="airtank-token"]').content;
    const r = await fetch("/api/fit/flow", { method: "POST", body: fd, headers: { "X-Airtank-Token": token } });
    const data = await r.json();
    if (r.status !== 200) {
      showErrors(Array.isArray(data.detail) ? data.detail : [{ param: "", msg: JSON.stringify(data) }]);
      statusEl.textContent = "not fitted: see the messages";
      return;
    }
    showErrors([]);
    const res = data.result;
    const tbl = document.getElementById("numbers");
    tbl.innerHTML = "";
    row(tbl, "scenario", res.scenario + " (" + res.thermal + ")");
    row(tbl, "C", fmt(res.C_dm3_s_bar) + " dm³/(s·bar)  [" + fmt(res.C_dm3_s_bar_ci[0]) + ", " + fmt(res.C_dm3_s_bar_ci[1]) + "]", "r-C");
    row(tbl, "b", fmt(res.b, 4) + (res.b_ci ? "  [" + fmt(res.b_ci[0], 4) + ", " + fmt(res.b_ci[1], 4) + "]" : " (fixed)"), "r-b");
    row(tbl, "m", fmt(res.m, 3));
    if (res.S_mm2 !== undefined) row(tbl, "S = 5 C", fmt(res.S_mm2) + " mm²");
    const ul = document.getElementById("assumptions");
    ul.innerHTML = "";
    (res.warnings || []).concat(res.assumptions || []).forEach(function (a) {
      const li = document.createElement("li"); li.textContent = a; ul.appendChild(li);
    });
    document.getElementById("results").hidden = false;
    Plotly.newPlot("plot", data.figure.data, data.figure.layout, { responsive: true, displaylogo: false });
    statusEl.textContent = "fitted " + file.name;
  });
})();
