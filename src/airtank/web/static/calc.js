// airtank web app, calculators: each form posts its options to /api/calc/GROUP/COMMAND (the CLI
// command run with --json) and shows the JSON as a table; refused values are shown at their field.
"use strict";
(function () {
  const sel = document.getElementById("calc-select");
  const forms = Array.from(document.querySelectorAll("form.calc"));

  function showForm(id) {
    forms.forEach(function (f) { f.hidden = f.id !== "calc-" + id; });
    if (sel.value !== id) sel.value = id;
  }
  sel.addEventListener("change", function () { showForm(sel.value); history.replaceState(null, "", "#" + sel.value); });
  if (location.hash && document.getElementById("calc" + "-" + location.hash.slice(1))) showForm(location.hash.slice(1));

  function options(form) {
    const o = {};
    form.querySelectorAll("input[name]").forEach(function (el) {
      if (el.type === "checkbox") { if (el.checked) o[el.name] = true; return; }
      const v = el.value.trim();
      if (v !== "") o[el.name] = v;
    });
    return o;
  }

  function flatten(obj, prefix, rows) {
    Object.keys(obj).forEach(function (k) {
      const v = obj[k];
      const key = prefix ? prefix + "." + k : k;
      if (v !== null && typeof v === "object" && !Array.isArray(v)) flatten(v, key, rows);
      else rows.push([key, v]);
    });
    return rows;
  }

  function fmt(v) {
    if (typeof v === "number") return Number.isInteger(v) ? String(v) : Number(v.toPrecision(6)).toString();
    if (Array.isArray(v)) return v.map(fmt).join(", ");
    return String(v);
  }

  function clear(form) {
    form.querySelectorAll("[data-error]").forEach(function (el) { el.textContent = ""; });
    form.querySelectorAll("[aria-invalid]").forEach(function (el) { el.removeAttribute("aria-invalid"); });
  }

  async function run(form, live) {
    const st = form.querySelector(".status");
    const opts = options(form);
    st.textContent = "running…";
    const mine = (form._seq = (form._seq || 0) + 1);
    const r = await fetch("/api/calc/" + form.dataset.path, { method: "POST", headers: { "Content-Type": "application/json" },
                                                            body: JSON.stringify({ options: opts, units: form.querySelector("select.units").value }) });
    const data = await r.json();
    if (mine !== form._seq) return;      // a newer request is on its way
    clear(form);
    if (r.status !== 200) {
      (data.detail || []).forEach(function (d) {
        const el = form.querySelector('[data-error="' + d.param + '"]') || form.querySelector('[data-error="body"]');
        const input = form.querySelector('input[name="' + d.param + '"]');
        // while typing (live), a missing value is not an error yet
        if (live && input && input.value.trim() === "") { return; }
        el.textContent = d.msg;
        if (input) input.setAttribute("aria-invalid", "true");
      });
      st.textContent = "not run: see the message";
      return;
    }
    const rows = flatten(data.result, "", []);
    const tbl = form.querySelector(".numbers");
    tbl.innerHTML = "";
    rows.forEach(function (row) {
      const tr = document.createElement("tr");
      const th = document.createElement("th"); th.textContent = row[0];
      const td = document.createElement("td"); td.textContent = fmt(row[1]); td.dataset.key = row[0];
      tr.appendChild(th); tr.appendChild(td); tbl.appendChild(tr);
    });
    const json = JSON.stringify(data.result, null, 2);
    form.querySelector(".dl-json").href = URL.createObjectURL(new Blob([json], { type: "application/json" }));
    const csv = "key,value\n" + rows.map(function (row) { return row[0] + "," + JSON.stringify(fmt(row[1])); }).join("\n") + "\n";
    form.querySelector(".dl-csv").href = URL.createObjectURL(new Blob([csv], { type: "text/csv" }));
    form.querySelector(".cli").textContent = data.command.map(function (a) { return /\s/.test(a) ? "'" + a + "'" : a; }).join(" ");
    form.querySelector(".warnings").textContent = data.warnings || "";
    form.querySelector(".human").textContent = data.text || "";
    form.querySelector(".calc-results").hidden = false;
    st.textContent = "done";
  }

  forms.forEach(function (form) {
    let timer = null;
    form.addEventListener("submit", function (ev) { ev.preventDefault(); clearTimeout(timer); run(form, false); });
    form.addEventListener("input", function () {
      clearTimeout(timer);
      timer = setTimeout(function () { run(form, true); }, 400);
    });
  });
})();
