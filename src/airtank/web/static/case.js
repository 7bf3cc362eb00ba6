// airtank web app, "case file": sends a TOML case to /api/case/run and shows its report.
"use strict";
(function () {
  const form = document.getElementById("case-file-form");
  const statusEl = document.getElementById("status");
  function base64(file) {  // a binary side file (.xlsx) travels in the JSON as base64
    return new Promise(function (resolve, reject) {
      const rd = new FileReader();
      rd.onload = function () { resolve(String(rd.result).split(",", 2)[1] || ""); };
      rd.onerror = reject;
      rd.readAsDataURL(file);
    });
  }
  function show(msg) { document.getElementById("general-error").textContent = msg; }
  form.addEventListener("submit", async function (ev) {
    ev.preventDefault();
    const file = document.getElementById("f-case").files[0];
    if (!file) { show("choose a .toml case file"); return; }
    show("");
    statusEl.textContent = "running " + file.name + "…";
    const files = {};
    for (const f of Array.from(document.getElementById("f-side").files)) {
      files[f.name] = /\.(xlsx|xlsm|xls|ods)$/i.test(f.name) ? "base64:" + (await base64(f)) : await f.text();
    }
    const r = await fetch("/api/case/run", { method: "POST", headers: { "Content-Type": "application/json" },
                                             body: JSON.stringify({ toml: await file.text(), name: file.name, files: files }) });
    const data = await r.json();
    if (r.status !== 200) {
      show((data.detail || []).map(function (d) { return d.msg; }).join(" · ") || JSON.stringify(data));
      statusEl.textContent = "not run: see the message";
      return;
    }
    document.getElementById("case-title").textContent = (data.title || file.name) + " (" + data.kind + ")";
    const dl = document.getElementById("downloads");
    dl.innerHTML = "";
    Object.keys(data.links).forEach(function (k) {
      const a = document.createElement("a");
      a.href = data.links[k]; a.textContent = data.links[k].split("/").pop(); a.download = a.textContent;
      a.id = "dl-" + k; dl.appendChild(a);
    });
    document.getElementById("report").src = data.links.report + "?inline=true";
    document.getElementById("results").hidden = false;
    statusEl.textContent = "done in " + Number(data.elapsed_s).toPrecision(3) + " s";
  });
})();
