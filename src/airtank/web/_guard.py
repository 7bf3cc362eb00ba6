"""The web app's guard at the edge (issue 15): what every request passes before a route sees it,
and the bounds every input passes before a parser sees it.

:class:`Guard` is a plain ASGI middleware:

* the ``Host`` header must name this machine — ``localhost``, ``127.0.0.1``, ``[::1]`` or another
  IP literal — with the served port (when known), else 421: a DNS-rebinding page (a domain
  name that resolves to 127.0.0.1) cannot reach the API;
* a state-changing request (POST, PUT, PATCH, DELETE) needs ``Content-Type: application/json``
  or the app's per-process token in ``X-Airtank-Token`` (the pages read it from their
  ``<meta name="airtank-token">``), and a cross-site ``Origin`` / ``Sec-Fetch-Site`` is refused
  (403): a form on another site cannot post (browsers send such forms as urlencoded or
  multipart without custom headers);
* the body is read here, counting the bytes received (chunked bodies included), and refused
  with 413 past the limit; a JSON body nested deeper than :data:`MAX_DEPTH` gets 422 before it
  is parsed;
* every response gets ``Content-Security-Policy`` (scripts, styles, images and connections
  from the app itself only, no framing), ``X-Content-Type-Options: nosniff``,
  ``X-Frame-Options: DENY`` and ``Referrer-Policy: no-referrer``, unless the route set its own
  (the run report, shown in a sandboxed frame of the app's pages).

:func:`check_data` bounds a parsed case (nesting, string length, unbalanced brackets in the
values a unit parser reads) so that a parser never sees what would make it fail with
something other than :class:`~airtank.errors.InputError`.

>>> check_depth(b'{"a": [[1]]}'), check_depth(b'"[[[["')
(3, 0)
>>> check_data({"tank": {"volume": "10 l/(s"}})
Traceback (most recent call last):
...
airtank.errors.InputError: tank.volume: '10 l/(s' has an unbalanced '(': close every bracket, e.g. '10 l/s' or 'C=1 dm3/(s*bar)'
"""

from __future__ import annotations

import ipaddress
import json
from collections.abc import Awaitable, Callable
from typing import Any

from ..errors import InputError

__all__ = ["CSP", "MAX_DEPTH", "MAX_STRING", "Guard", "check_data", "check_depth", "check_text_depth"]

MAX_DEPTH = 32  #: nesting of JSON / TOML documents (a case needs about 5)
MAX_STRING = 10_000  #: characters of one value of a case (a whole TOML text is bounded by the body limit)

#: the hash of an empty ``<style>`` element: plotly.js creates one and fills it through the CSSOM
#: (``insertRule``, which CSP does not govern); an empty element carries nothing
_EMPTY_STYLE = "'sha256-47DEQpj8HBSa+/TImW+5JCeuQeRkm5NMpJWZG3hSuFU='"
#: scripts and style sheets from the app only; plotly.js positions its plot with style attributes
#: (``style-src-attr``), which cannot run code
CSP = (f"default-src 'self'; script-src 'self'; style-src 'self'; style-src-elem 'self' {_EMPTY_STYLE}; "
       "style-src-attr 'unsafe-inline'; img-src 'self' data: blob:; "
       "font-src 'self'; connect-src 'self'; object-src 'none'; base-uri 'none'; form-action 'self'; "
       "frame-src 'self'; frame-ancestors 'none'")
#: the run report: a self-contained page (inline plotly), shown in a frame of the app's pages;
#: sandboxed (an opaque origin: its scripts cannot call the API) and with no network access
REPORT_CSP = ("default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data: blob:; "
              "font-src data:; sandbox allow-scripts allow-popups allow-downloads; frame-ancestors 'self'")

_STATE_CHANGING = {"POST", "PUT", "PATCH", "DELETE"}
_LOOPBACK_NAMES = {"localhost", "localhost."}
#: values read as text, not parsed as quantities (brackets in them are fine)
_FREE_TEXT = {"title", "description", "name", "notes", "note", "label", "comment", "command", "log", "csv",
              "toml", "example"}


def check_depth(raw: bytes) -> int:
    """The nesting depth of a JSON document (brackets outside strings), without parsing it."""
    depth = best = 0
    in_str = esc = False
    for c in raw:
        if in_str:
            if esc:
                esc = False
            elif c == 0x5C:  # backslash
                esc = True
            elif c == 0x22:
                in_str = False
        elif c == 0x22:
            in_str = True
        elif c in (0x5B, 0x7B):
            depth += 1
            best = max(best, depth)
        elif c in (0x5D, 0x7D):
            depth -= 1
    return best


def check_text_depth(text: str, what: str = "toml") -> None:
    """Refuse a TOML text nested deeper than :data:`MAX_DEPTH` (inline arrays/tables, dotted keys)
    before :mod:`tomllib` (recursive) reads it."""
    depth = 0
    quote = ""
    for line in text.splitlines():
        quote = ""
        for ch in line:
            if quote:
                if ch == quote:
                    quote = ""
                continue
            if ch in "\"'":
                quote = ch
            elif ch == "#":
                break
            elif ch in "[{":
                depth += 1
                if depth > MAX_DEPTH:
                    raise InputError(f"{what}: nested more than {MAX_DEPTH} levels deep; a case file needs a "
                                     "few levels (tables, arrays of tables)", param=what)
            elif ch in "]}":
                depth = max(0, depth - 1)
        if line.count(".") > MAX_DEPTH and "=" in line and line.split("=", 1)[0].count(".") > MAX_DEPTH:
            raise InputError(f"{what}: a dotted key more than {MAX_DEPTH} levels deep", param=what)
        if depth == 0:
            continue


_HEADERS = {"host", "origin", "content-type"}


def _loc(key: str) -> list[Any]:
    import re

    return [int(a) if a else b for a, b in re.findall(r"\[(\d+)\]|([^.\[\]]+)", key)]


def _fmt_key(path: list[Any]) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "case"


def _balanced(s: str) -> str | None:
    """The first bracket of ``s`` that is not closed (or closed without being opened)."""
    stack: list[str] = []
    pairs = {")": "(", "]": "["}
    for ch in s:
        if ch in "([":
            stack.append(ch)
        elif ch in ")]":
            if not stack or stack[-1] != pairs[ch]:
                return ch
            stack.pop()
    return stack[-1] if stack else None


def check_data(data: Any, *, max_depth: int = MAX_DEPTH, max_string: int = MAX_STRING) -> None:
    """Bound a parsed case before it is validated: nesting depth, string length, and no unbalanced
    brackets in a value that the unit or SPEC parsers read (they name the key).  Iterative, so a
    deep document cannot exhaust the stack here."""
    stack: list[tuple[Any, list[Any]]] = [(data, [])]
    while stack:
        v, path = stack.pop()
        if len(path) > max_depth:
            raise InputError(f"{_fmt_key(path[:max_depth])}: nested more than {max_depth} levels deep",
                             param="case")
        if isinstance(v, dict):
            for k, x in v.items():
                stack.append((x, [*path, str(k)]))
        elif isinstance(v, list):
            for i, x in enumerate(v):
                stack.append((x, [*path, i]))
        elif isinstance(v, str):
            key = _fmt_key(path)
            if len(v) > max_string:
                raise InputError(f"{key}: a value of {len(v):,} characters is longer than the limit of "
                                 f"{max_string:,}", param=key)
            last = next((p for p in reversed(path) if isinstance(p, str)), "")
            if last in _FREE_TEXT:
                continue
            bad = _balanced(v)
            if bad is not None:
                raise InputError(f"{key}: {v!r} has an unbalanced {bad!r}: close every bracket, e.g. '10 l/s' "
                                 "or 'C=1 dm3/(s*bar)'", param=key)


def _hostname_port(host: str) -> tuple[str, int | None] | None:
    host = host.strip().lower()
    if not host:
        return None
    if host.startswith("["):
        end = host.find("]")
        if end < 0:
            return None
        name, rest = host[1:end], host[end + 1:]
    else:
        name, _, port_s = host.partition(":")
        rest = ":" + port_s if _ else ""
    if rest and not rest.startswith(":"):
        return None
    port: int | None = None
    if rest:
        try:
            port = int(rest[1:])
        except ValueError:
            return None
    return name, port


def host_ok(host: str, port: int | None) -> bool:
    """``Host`` names this machine by an IP literal or ``localhost`` (and the served port; an app
    used in-process, ``port=None``, also answers Starlette's TestClient, ``testserver``)."""
    hp = _hostname_port(host)
    if hp is None:
        return False
    name, p = hp
    if port is not None and p is not None and p != port:
        return False
    if name in _LOOPBACK_NAMES or (port is None and name == "testserver"):  # in-process (TestClient)
        return True
    try:
        ipaddress.ip_address(name)
    except ValueError:
        return False
    return True


Send = Callable[[dict[str, Any]], Awaitable[None]]
Receive = Callable[[], Awaitable[dict[str, Any]]]


class Guard:
    """ASGI middleware: Host check, cross-site refusal, bounded body, security headers."""

    def __init__(self, app: Any, *, token: str, port: int | None, max_body: int, max_upload: int,
                 upload_prefixes: tuple[str, ...] = ("/api/fit/",), token_required: bool = True,
                 case_paths: frozenset[str] = frozenset()) -> None:
        self.app, self.token, self.port, self.token_required = app, token, port, token_required
        self.case_paths = case_paths  #: routes whose JSON body is a case: bounded before the schema reads it
        self.max_body, self.max_upload, self.upload_prefixes = max_body, max_upload, upload_prefixes

    @staticmethod
    async def _reply(send: Send, status: int, param: str, msg: str) -> None:
        loc = ["body"] if param in ("body", "case") else ["body", *_loc(param)] if param not in _HEADERS \
            else ["header", param]
        body = json.dumps({"detail": [{"loc": loc,
                                       "param": param, "msg": msg, "type": "request_refused"}]}).encode()
        await send({"type": "http.response.start", "status": status,
                    "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(body)).encode()),
                                *_security_headers()]})
        await send({"type": "http.response.body", "body": body})

    async def __call__(self, scope: dict[str, Any], receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers: dict[str, str] = {}
        for k, v in scope.get("headers", []):
            headers[k.decode("latin-1").lower()] = v.decode("latin-1")
        host = headers.get("host", "")
        if not host_ok(host, self.port):
            await self._reply(send, 421, "host", f"Host {host[:100]!r} is not this machine: open the app as "
                              f"http://127.0.0.1{':' + str(self.port) if self.port else ''}/ (or localhost)")
            return
        method = scope.get("method", "GET").upper()
        if method in _STATE_CHANGING:
            origin = headers.get("origin")
            if origin is not None and origin != "null":
                o = origin.split("://", 1)[-1]
                if not host_ok(o, self.port) or o.lower() != host.lower():
                    await self._reply(send, 403, "origin", "cross-site request refused: use the app's own pages")
                    return
            elif origin == "null" or headers.get("sec-fetch-site") == "cross-site":
                await self._reply(send, 403, "origin", "cross-site request refused: use the app's own pages")
                return
            ctype = headers.get("content-type", "").split(";")[0].strip().lower()
            if (ctype != "application/json" and self.token_required
                    and headers.get("x-airtank-token") != self.token):
                await self._reply(send, 403, "content-type",
                                  "send JSON (Content-Type: application/json), or the app's token in "
                                  "X-Airtank-Token (the pages carry it) for uploads")
                return
            limit = self.max_upload if scope.get("path", "").startswith(self.upload_prefixes) else self.max_body
            cl = headers.get("content-length")
            if cl is not None:
                try:
                    n = int(cl)
                except ValueError:
                    await self._reply(send, 400, "body", "bad Content-Length")
                    return
                if n > limit:
                    await self._reply(send, 413, "body", f"request body of {n} bytes is larger than the limit "
                                                         f"of {limit} bytes")
                    return
            chunks: list[bytes] = []
            total = 0
            while True:
                msg = await receive()
                if msg["type"] == "http.disconnect":
                    return
                b = msg.get("body", b"")
                total += len(b)
                if total > limit:
                    await self._reply(send, 413, "body", f"request body larger than the limit of {limit} bytes")
                    return
                chunks.append(b)
                if not msg.get("more_body", False):
                    break
            raw = b"".join(chunks)
            if ctype == "application/json" and check_depth(raw) > MAX_DEPTH:
                await self._reply(send, 422, "body", f"body: JSON nested more than {MAX_DEPTH} levels deep; a "
                                                     "case needs a few levels")
                return
            if ctype == "application/json" and scope.get("path") in self.case_paths:
                try:
                    check_data(json.loads(raw))
                except InputError as exc:
                    await self._reply(send, 422, exc.param or "body", exc.message)
                    return
                except ValueError:
                    pass  # not JSON: the route's schema says so
            sent = False

            async def replay() -> dict[str, Any]:
                nonlocal sent
                if not sent:
                    sent = True
                    return {"type": "http.request", "body": raw, "more_body": False}
                return await receive()

            await self.app(scope, replay, _with_headers(send))
            return
        await self.app(scope, receive, _with_headers(send))


def _security_headers() -> list[tuple[bytes, bytes]]:
    return [(b"content-security-policy", CSP.encode()), (b"x-content-type-options", b"nosniff"),
            (b"x-frame-options", b"DENY"), (b"referrer-policy", b"no-referrer"),
            (b"cross-origin-opener-policy", b"same-origin"), (b"cross-origin-resource-policy", b"same-origin")]


def _with_headers(send: Send) -> Send:
    async def wrapped(msg: dict[str, Any]) -> None:
        if msg["type"] == "http.response.start":
            hs = list(msg.get("headers", []))
            have = {k.lower() for k, _ in hs}
            for k, v in _security_headers():
                if k not in have:
                    hs.append((k, v))
            msg = {**msg, "headers": hs}
        await send(msg)
    return wrapped
