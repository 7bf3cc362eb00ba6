// airtank web app, API docs: Swagger UI from the package (static/swagger-ui/, no CDN) on /openapi.json.
// "Try it out" sends the page's token, as the app's own pages do, so that uploads (multipart) are accepted.
"use strict";
window.addEventListener("load", function () {
  const token = document.querySelector('meta[name="airtank-token"]').content;
  window.ui = SwaggerUIBundle({
    url: "/openapi.json",
    dom_id: "#swagger-ui",
    deepLinking: true,
    presets: [SwaggerUIBundle.presets.apis],
    layout: "BaseLayout",
    validatorUrl: null,
    requestInterceptor: function (req) { req.headers["X-Airtank-Token"] = token; return req; },
  });
});
