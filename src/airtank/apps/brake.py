r"""Air-brake reservoirs (review section 4, Fig. 8; REFERENCE.md §5).

A compressor charges a supply reservoir; a multi-circuit protection valve (check valves)
feeds the service circuits (primary/rear, secondary/front), the parking circuit and,
through the coupling, a trailer's reservoir.  :func:`brake` answers the recurring
questions with the valve–tank–valve engine:

* **applications** — the pressure left in every reservoir after N full brake
  applications without replenishment: each application connects every service
  reservoir through its brake valve to its chambers at maximum travel, runs the engine
  to equalisation (the supply reservoir refills the circuits through the check valves),
  then exhausts the chambers;
* **charging** — the time the compressor's delivery curve needs between two pressures,
  the FMVSS 121 85 → 100 psi build-up in particular;
* **leak-down** — the pressure drop over 5 min at idle from cut-out through a stated leak;
* **checks** — FMVSS 121 reservoir volume ≥ 12 × service chambers, the build-up time
  ≤ 25 s × (actual/required volume), ECE R13 pressure after 8 applications ≥ the
  pressure for the secondary braking performance, and the review's ≤ 0.2 bar drop in
  5 min; each with its margin.

Closed form (isothermal, one reservoir V_r and chambers V_c exhausted to the atmosphere
after every application): mass conservation gives, with gauge pressures,

.. math:: p_{N,g} = p_{0,g}\left(\frac{V_r}{V_r + V_c}\right)^N

exactly — the law holds for *gauge* pressure because the chambers start at atmospheric
pressure (in absolute pressure it would need evacuated chambers).  For rigid adiabatic
tanks of ideal gas the internal energy pV/(κ−1) is conserved in each equalisation, so
the pressures follow the same law although the reservoir cools; if the reservoir then
warms back to ambient at constant mass before the next application (adiabatic
application, isothermal recovery) each step is
:math:`p_{k+1} = p_k^{(κ-1)/κ}\, p_{eq,k}^{1/κ}` — with evacuated chambers
:math:`p_N = p_0 (V_r/(V_r+V_c))^{N/κ}`.  The tests check the engine against all three.

>>> r = brake(circuits=[{"name": "service", "reservoir": "40 L", "chambers": "4 x 1 L"}],
...           cut_out="8 bar(g)", applications=2, compressor={"fad": "300 L/min ANR"})
>>> [round((p - 101325) / 1e5, 4) for p in r.applications["circuits"][0]["p_Pa"][:3]]
[8.0, 7.2727, 6.6116]
>>> round(8 * (40 / 44) ** 2, 4)
6.6116
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from airtank._display import Display
from airtank.constants import KAPPA_AIR, PSI, R_AIR
from airtank.errors import InputError

from . import _common as c

__all__ = ["BrakeResult", "brake", "brake_case"]

_DEFAULT_BRAKE_VALVE = "C=2 dm3/(s*bar), b=0.3"
_DEFAULT_FEED_VALVE = "C=3 dm3/(s*bar), b=0.3, check"
_CIRCUIT_KEYS = {"name", "reservoir", "chambers", "service", "vehicle", "p_secondary", "brake_valve",
                 "fed"}
_VEHICLES = ("truck", "tractor", "bus", "trailer")


@dataclass
class Circuit:
    name: str
    V: float  # reservoir volume [m³]
    Vc: float  # chambers at maximum travel [m³] (0 for a parking circuit)
    n_chambers: int
    service: bool
    vehicle: str
    p_secondary: float | None
    valve: Any
    fed: bool


@dataclass
class BrakeResult(Display):
    """Result of :func:`brake`; ``to_dict()`` is what ``airtank brake --json`` prints."""

    title: str
    volumes: dict[str, Any]
    applications: dict[str, Any]
    charging: dict[str, Any]
    leak: dict[str, Any] | None
    checks: list[dict[str, Any]]
    assumptions: list[str]
    inputs: dict[str, Any]
    reference: dict[str, Any] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return all(ch["pass"] for ch in self.checks if ch["pass"] is not None)

    def _columns(self) -> dict[str, list[Any]]:
        a = self.applications
        cols: dict[str, list[Any]] = {"application": list(range(a["n"] + 1))}
        tanks = ([("supply", a["supply"])] if "supply" in a else []) + [(cr["name"], cr) for cr in a["circuits"]]
        for name, tk in tanks:
            cols[f"p_Pa_{name}"] = list(tk["p_Pa"])
            cols[f"T_K_{name}"] = list(tk["T_K"])
            if tk["p_closed_form_Pa"] is not None:
                cols[f"p_closed_form_Pa_{name}"] = list(tk["p_closed_form_Pa"])
        return cols

    def to_csv(self, path: Any) -> None:
        """Pressure and temperature of every reservoir after each application."""
        c.write_csv(path, self._columns())

    def figure(self) -> Any:
        """Plotly figure: reservoir pressure [bar(g)] against the application number."""
        import plotly.graph_objects as go

        patm = self.inputs["p_atm_Pa"]
        cols = self._columns()
        fig = go.Figure()
        for k, v in cols.items():
            if k.startswith("p_Pa_"):
                fig.add_scatter(x=cols["application"], y=[(p - patm) / 1e5 for p in v], name=k[5:],
                                mode="lines+markers")
            elif k.startswith("p_closed_form_Pa_"):
                fig.add_scatter(x=cols["application"], y=[(p - patm) / 1e5 for p in v],
                                name=f"closed form {k[17:]}", mode="lines", line={"dash": "dot"})
        for cr in self.applications["circuits"]:
            if cr["p_secondary_Pa"] is not None:
                fig.add_hline(y=(cr["p_secondary_Pa"] - patm) / 1e5, line_dash="dash",
                              annotation_text=f"secondary performance ({cr['name']})")
        fig.update_layout(title=self.title or "brake applications", xaxis_title="full applications",
                          yaxis_title="reservoir pressure [bar(g)]", template="plotly_white")
        return fig

    def plot(self, path: Any) -> None:
        c.write_plot(self.figure(), path)

    def to_dict(self) -> dict[str, Any]:
        return {"title": self.title, "passed": self.passed, "checks": self.checks,
                "volumes": self.volumes, "applications": self.applications,
                "charging": self.charging, "leak": self.leak, "assumptions": self.assumptions,
                "inputs": self.inputs, "reference": self.reference}


# ---------------------------------------------------------------------- parsing -----
def _chambers(spec: Any, param: str) -> tuple[float, int]:
    """'4 x 1.2 L' | '1.2 L' | ['1 L', '1 L'] | 0 → (total volume [m³], count)."""
    if spec is None:
        return 0.0, 0
    if isinstance(spec, list | tuple):
        vols = [_chambers(s, f"{param}[{k}]") for k, s in enumerate(spec)]
        return sum(v for v, _ in vols), sum(n for _, n in vols)
    if isinstance(spec, int | float):
        v = c.volume(spec, param, allow_zero=True)
        return v, (1 if v > 0 else 0)
    text = str(spec).strip()
    for sep in (" x ", "x ", " × ", "×", "*"):
        if sep in text:
            n_txt, v_txt = text.split(sep, 1)
            try:
                n = int(n_txt.strip())
            except ValueError:
                raise InputError(f"cannot read the chamber count in {text!r}: write e.g. '4 x 1.2 L'",
                                 param=param) from None
            if n < 0:
                raise InputError(f"chamber count must not be negative in {text!r}", param=param)
            return n * c.volume(v_txt.strip(), param), n
    v = c.volume(text, param, allow_zero=True)
    return v, (1 if v > 0 else 0)


def _circuits(circuits: Any, p_atm: float, brake_valve: Any, p_secondary: float | None) -> list[Circuit]:
    if not circuits:
        raise InputError("give at least one circuit, e.g. circuits=[{name='primary', reservoir='30 L', "
                         "chambers='2 x 1.2 L'}] (TOML: [[brake.circuits]])", param="circuits")
    out: list[Circuit] = []
    names: set[str] = set()
    for i, cd in enumerate(circuits):
        where = f"circuits[{i}]"
        if not isinstance(cd, dict):
            raise InputError(f"{where} must be a table with name, reservoir and chambers", param="circuits")
        c.check_keys(cd, _CIRCUIT_KEYS, where, param=where)
        name = str(cd.get("name", f"circuit{i + 1}"))
        if name in names:
            raise InputError(f"circuit name {name!r} is used twice: give each circuit its own name",
                             param=f"{where}.name")
        names.add(name)
        V = c.volume(cd.get("reservoir"), f"{where}.reservoir")
        Vc, n = _chambers(cd.get("chambers"), f"{where}.chambers")
        service = bool(cd.get("service", Vc > 0))
        if service and Vc <= 0:
            raise InputError(f"service circuit {name!r} has no brake chambers: give chambers "
                             "(e.g. '2 x 1.2 L') or set service = false (parking)", param=f"{where}.chambers")
        if service and Vc >= V:
            raise InputError(
                f"circuit {name!r}: its chambers ({Vc * 1e3:.4g} L at maximum travel) are not smaller than "
                f"its reservoir ({V * 1e3:.4g} L), so one application would take more than half of the "
                f"reservoir's gauge pressure; FMVSS 121 asks for reservoirs of at least 12 times the "
                f"chamber volume ({12 * Vc * 1e3:.4g} L): enlarge the reservoir or check the chamber volumes",
                param=f"{where}.chambers")
        vehicle = str(cd.get("vehicle", "truck")).lower()
        if vehicle not in _VEHICLES:
            raise InputError(f"{where}.vehicle {vehicle!r}: use {', '.join(_VEHICLES)}", param=f"{where}.vehicle")
        ps = cd.get("p_secondary")
        psec = c.p_abs(ps, f"{where}.p_secondary", p_atm) if ps is not None else p_secondary
        if ps is not None and psec is not None and not psec > p_atm:
            raise InputError(f"{where}.p_secondary {psec / 1e5:.4g} bar(a) is not above the atmospheric pressure: "
                             "give it as gauge, e.g. '4.5 bar(g)'", param=f"{where}.p_secondary")
        valve = c.component(cd.get("brake_valve", brake_valve), f"{where}.brake_valve")
        out.append(Circuit(name, V, Vc, n, service, vehicle, psec, valve, bool(cd.get("fed", True))))
    if not any(ci.service for ci in out):
        raise InputError("no service circuit: at least one circuit needs brake chambers", param="circuits")
    return out


def _compressor(spec: Any, p_atm: float, T_amb: float) -> c.CompressorFlow | None:
    if spec is None:
        return None
    if not isinstance(spec, dict):
        raise InputError("compressor must be a table: {fad='300 L/min ANR'} or "
                         "{delivery=[['0 bar(g)', '320 L/min ANR'], ['10 bar(g)', '260 L/min ANR']]}",
                         param="compressor")
    c.check_keys(spec, {"fad", "delivery"}, "compressor", param="compressor")
    if ("fad" in spec) == ("delivery" in spec):
        raise InputError("compressor: give either fad (a constant delivery) or delivery (a curve of "
                         "[pressure, flow] pairs)", param="compressor")
    if "fad" in spec:
        q = c.flow(spec["fad"], "compressor.fad", p_atm, T_amb)
        if q <= 0:
            raise InputError("compressor.fad must be positive", param="compressor.fad")
        return c.CompressorFlow((p_atm,), (q,))
    pts = spec["delivery"]
    if not isinstance(pts, list) or len(pts) < 1:
        raise InputError("compressor.delivery must be a list of [pressure, flow] pairs", param="compressor.delivery")
    ps, qs = [], []
    for k, pt in enumerate(pts):
        if not (isinstance(pt, list | tuple) and len(pt) == 2):
            raise InputError(f"compressor.delivery[{k}] must be a [pressure, flow] pair, e.g. "
                             "['7 bar(g)', '280 L/min ANR']", param="compressor.delivery")
        ps.append(c.p_abs(pt[0], f"compressor.delivery[{k}]", p_atm))
        qs.append(c.flow(pt[1], f"compressor.delivery[{k}]", p_atm, T_amb))
    return c.CompressorFlow(tuple(ps), tuple(qs))


# --------------------------------------------------------------------- physics -----
def _iso_application(ps: float | None, Vs: float, circuits: list[Circuit], pr: list[float],
                     p_atm: float) -> tuple[float | None, list[float]]:
    """Isothermal equalisation of one full application (closed form, mass conservation).

    The supply reservoir (one-way check valves, no cracking pressure) shares its air with
    the service circuits whose own equalised pressure would fall below the common
    pressure; the others keep their own.
    """
    own = []
    for ci, p in zip(circuits, pr, strict=True):
        if ci.service:
            own.append((ci.V * p + ci.Vc * p_atm) / (ci.V + ci.Vc))
        else:
            own.append(p)
    if ps is None or Vs <= 0:
        return ps, own
    fed = [i for i, ci in enumerate(circuits) if ci.fed]
    while True:
        num = Vs * ps + sum(circuits[i].V * pr[i] + circuits[i].Vc * p_atm * circuits[i].service for i in fed)
        den = Vs + sum(circuits[i].V + circuits[i].Vc * circuits[i].service for i in fed)
        pg = num / den
        keep = [i for i in fed if own[i] < pg]
        if keep == fed:
            break
        fed = keep
        if not fed:
            pg = ps
            break
    res = list(own)
    for i in fed:
        res[i] = pg
    return pg, res


def _t90(raw: Any, model: Any, chambers: list[int], p_atm: float, st: list[c.TankState]) -> float:
    """Time [s] at which every chamber has 90 % of its final gauge pressure (dense output)."""
    import numpy as np

    ts = np.linspace(0.0, float(raw.t[-1]), 2001)
    Y = raw.sol(ts)
    frac = np.full(ts.size, np.inf)
    for j in chambers:
        pf = st[j].p - p_atm
        pj = np.array([model.tank_state(Y[:, k], j)[0] for k in range(ts.size)]) - p_atm
        frac = np.minimum(frac, pj / pf)
    k = int(np.argmax(frac >= 0.9))
    if k == 0:
        return float(ts[0])
    # linear interpolation between the bracketing samples
    f0, f1 = frac[k - 1], frac[k]
    return float(ts[k - 1] + (0.9 - f0) / (f1 - f0) * (ts[k] - ts[k - 1]))


def _applications(circuits: list[Circuit], Vs: float, p0: float, n: int, thermal: str, rewarm: bool,
                  T_amb: float, p_atm: float, feed_valve: Any, t_app: float | None = None) -> dict[str, Any]:
    """N full applications with the engine; per-application pressures and balances."""
    has_supply = Vs > 0
    tanks_V = ([Vs] if has_supply else []) + [ci.V for ci in circuits]
    names = (["supply"] if has_supply else []) + [ci.name for ci in circuits]
    state_p = [p0] * len(tanks_V)
    state_T = [T_amb] * len(tanks_V)
    hist_p = [[p0] for _ in tanks_V]
    hist_T = [[T_amb] for _ in tanks_V]
    cf_p = [[p0] for _ in tanks_V]
    off = 1 if has_supply else 0
    service = [k for k, ci in enumerate(circuits) if ci.service]
    max_mass_err = 0.0
    max_energy_err = 0.0
    t_apps: list[float] = []
    t90: list[float] = []
    g = c.ideal_air()
    rewarm_cf = rewarm and thermal == "adiabatic"
    for _ in range(n):
        tanks = [(V, p, T, nm) for V, p, T, nm in zip(tanks_V, state_p, state_T, names, strict=True)]
        links: list[tuple[int, int, Any, str]] = []
        for j, k in enumerate(service):
            tanks.append((circuits[k].Vc, p_atm, T_amb, f"chambers:{circuits[k].name}"))
            links.append((off + k, len(tanks_V) + j, circuits[k].valve, f"brake valve {circuits[k].name}"))
        if has_supply:
            for k, ci in enumerate(circuits):
                if ci.fed:
                    links.append((0, off + k, feed_valve, f"protection valve {ci.name}"))
        tau = max(g.rho(p0, T_amb) * ci.Vc / max(ci.valve.qm(p0, T_amb, 0.0, T_amb, g), 1e-30)
                  for ci in circuits if ci.service)
        tau_feed = 0.0
        if has_supply:
            tau_feed = g.rho(p0, T_amb) * max(ci.V for ci in circuits) / max(
                feed_valve.qm(p0, T_amb, 0.0, T_amb, g), 1e-30)
        raw, model, st, t_end = c.run_network(tanks, [], links, thermal, T_amb,
                                              t_max=t_app if t_app is not None else 2000.0 * max(tau, tau_feed) + 1.0,
                                              equilibrium=t_app is None)
        bal = c.balances(model, raw)
        mtot = sum(s.m for s in st)
        max_mass_err = max(max_mass_err, abs(sum(b["mass_error_kg"] for b in bal)) / mtot,
                           *(abs(b["mass_error_kg"]) / mtot for b in bal))
        etot = sum(s.m * g.props(s.m / V, s.T)[1] for s, (V, *_r) in zip(st, tanks, strict=True))
        max_energy_err = max(max_energy_err, *(abs(b["energy_error_J"]) / etot for b in bal))
        t_apps.append(t_end)
        t90.append(_t90(raw, model, list(range(len(tanks_V), len(tanks))), p_atm, st))
        for i in range(len(tanks_V)):
            p, T, m = st[i].p, st[i].T, st[i].m
            if rewarm and thermal != "isothermal":
                T = T_amb
                p = m * R_AIR * T_amb / tanks_V[i]
            state_p[i], state_T[i] = p, T
            hist_p[i].append(p)
            hist_T[i].append(T)
        # closed form (isothermal; equal for adiabatic without rewarm)
        ps_cf = cf_p[0][-1] if has_supply else None
        pr_cf = [cf_p[off + k][-1] for k in range(len(circuits))]
        ps_new, pr_new = _iso_application(ps_cf, Vs, circuits, pr_cf, p_atm)
        if rewarm_cf:
            # adiabatic application (isentrope of the reservoir gas), then back to ambient at
            # constant mass: p_{k+1} = p_k^((κ-1)/κ) p_eq^(1/κ)
            pr_new = [pk ** ((KAPPA_AIR - 1.0) / KAPPA_AIR) * pq ** (1.0 / KAPPA_AIR) if ci.service else pk
                      for ci, pk, pq in zip(circuits, pr_cf, pr_new, strict=True)]
        if has_supply:
            cf_p[0].append(float(ps_new))  # type: ignore[arg-type]
        for k in range(len(circuits)):
            cf_p[off + k].append(pr_new[k])
    # the closed form is exact without a supply reservoir, or when every fed service circuit has
    # the same chamber/reservoir ratio (then no check valve ever closes during an application);
    # with rewarming only without a supply reservoir; never for heat transfer
    ratios = {round(ci.Vc / ci.V, 12) for ci in circuits if ci.service and ci.fed}
    exact = (not has_supply or len(ratios) == 1) and thermal != "heat-transfer" and \
        not (has_supply and rewarm_cf)
    out_c = []
    for k, ci in enumerate(circuits):
        i = off + k
        out_c.append({"name": ci.name, "service": ci.service, "vehicle": ci.vehicle,
                      "V_m3": ci.V, "V_chambers_m3": ci.Vc, "chambers": ci.n_chambers,
                      "p_Pa": hist_p[i], "T_K": hist_T[i], "p_closed_form_Pa": cf_p[i] if exact else None,
                      "p_secondary_Pa": ci.p_secondary})
    res: dict[str, Any] = {"n": n, "p_start_Pa": p0, "thermal": thermal, "rewarm": rewarm,
                           "circuits": out_c, "time_to_equalise_s": t_apps, "t90_s": t90,
                           "mass_balance_rel_error": max_mass_err,
                           "energy_balance_rel_error": max_energy_err,
                           "closed_form": ("adiabatic applications with rewarming at constant mass"
                                           if rewarm_cf else
                                           "isothermal mass conservation (also the exact pressures of "
                                           "rigid adiabatic tanks without rewarm, by energy conservation)")}
    if has_supply:
        res["supply"] = {"V_m3": Vs, "p_Pa": hist_p[0], "T_K": hist_T[0],
                         "p_closed_form_Pa": cf_p[0] if exact else None}
    if not exact and thermal == "heat-transfer":
        res["closed_form"] = "none for the heat-transfer model"
    elif not exact and rewarm_cf:
        res["closed_form"] = "none: rewarming behind the check valves of a supply reservoir"
    elif not exact:
        res["closed_form"] = ("none: circuits of different chamber/reservoir ratios behind check valves make "
                              "the result depend on the filling dynamics (the engine resolves them)")
    return res


def _charge(comp: c.CompressorFlow, V: float, p1: float, p2: float, thermal: str, T_amb: float) -> dict[str, Any]:
    tau = c.ideal_air().rho(p2, T_amb) * V / float(comp.delivery(p2))
    raw, model, st, t_end = c.run_network([(V, p1, T_amb, "reservoirs")], [(p1, T_amb, "intake")],
                                          [(1, 0, comp, "compressor")], thermal, T_amb,
                                          stop=(0, p2), t_max=100.0 * tau + 10.0)
    if not raw.stopped:  # pragma: no cover - the compressor delivers a positive flow
        raise InputError(f"the compressor did not reach {p2 / 1e5:.4g} bar(a)", param="compressor")
    return {"p_from_Pa": p1, "p_to_Pa": p2, "V_m3": V, "time_s": t_end,
            "time_isothermal_closed_form_s": c.iso_fill_time(comp, V, p1, p2, R_AIR, T_amb),
            "T_end_K": st[0].T, "mass_balance_error_kg": c.balances(model, raw)[0]["mass_error_kg"]}


def _leak(leak: Any, leak_flow: Any, V: float, p0: float, t: float, thermal: str, T_amb: float,
          p_atm: float) -> dict[str, Any] | None:
    from airtank.constants import RHO_ANR, T_ANR
    from airtank.flow.components import ISO6358

    if leak is not None and leak_flow is not None:
        raise InputError("give either leak (a component SPEC, e.g. 'd=0.4 mm, cd=0.6') or leak_flow "
                         "(e.g. '3 L/min ANR' at cut-out), not both", param="leak")
    if leak is None and leak_flow is None:
        return None
    note = ""
    if leak is not None:
        comp = c.component(leak, "leak")
    else:
        q = c.flow(leak_flow, "leak_flow", p_atm, T_amb)
        if q <= 0:
            raise InputError("leak_flow must be positive", param="leak_flow")
        C = q / (RHO_ANR * p0 * math.sqrt(T_ANR / T_amb))
        comp = ISO6358(C, 0.528)
        note = (f"leak_flow {leak_flow} at cut-out taken as a choked orifice (b = 0.528), "
                f"C = {C / 1e-8:.4g} dm3/(s*bar)")
    _raw, _model, st, t_end = c.run_network([(V, p0, T_amb, "reservoirs")], [(p_atm, T_amb, "atmosphere")],
                                          [(0, 1, comp, "leak")], thermal, T_amb, t_max=t)
    drop = p0 - st[0].p
    return {"p_start_Pa": p0, "p_end_Pa": st[0].p, "dp_Pa": drop, "duration_s": t_end, "V_m3": V,
            "component": comp.to_dict(), "note": note,
            "qm_start_kg_s": comp.qm(p0, T_amb, p_atm, T_amb, c.ideal_air())}


def _check(name: str, standard: str, requirement: str, value: float | None, limit: float | None,
           unit: str, upper: bool, note: str = "") -> dict[str, Any]:
    """A pass/fail entry; ``margin`` > 0 means passed (value below an upper limit or above a lower one)."""
    if value is None or limit is None:
        return {"name": name, "standard": standard, "requirement": requirement, "value": None,
                "limit": None, "unit": unit, "margin": None, "margin_rel": None, "pass": None,
                "note": note}
    margin = (limit - value) if upper else (value - limit)
    return {"name": name, "standard": standard, "requirement": requirement, "value": value,
            "limit": limit, "unit": unit, "margin": margin,
            "margin_rel": margin / abs(limit) if limit else None, "pass": bool(margin >= 0), "note": note}


# -------------------------------------------------------------------- workflow -----
def brake(circuits: Any = None, cut_out: Any = None, *, supply: Any = None, compressor: Any = None,
          cut_in: Any = None, applications: int = 8, p_start: Any = None, p_secondary: Any = None,
          brake_valve: Any = _DEFAULT_BRAKE_VALVE, feed_valve: Any = _DEFAULT_FEED_VALVE,
          thermal: Any = "isothermal", rewarm: bool = False, application_time: Any = None,
          charge_from: Any = None,
          charge_to: Any = None, leak: Any = None, leak_flow: Any = None, leak_time: Any = "5 min",
          leak_limit: Any = "0.2 bar", ambient: Any = None, p_atm: Any = None, title: str = "",
          reference: Any = None) -> BrakeResult:
    """Air-brake reservoirs: applications, charging, leak-down and the regulatory checks.

    Parameters
    ----------
    circuits : list of dicts {name, reservoir [m³ or '30 L'], chambers ('4 x 1.2 L', a
        volume, or a list; volumes at maximum travel), service (default: has chambers),
        vehicle ('truck' | 'tractor' | 'bus' | 'trailer'), p_secondary, brake_valve, fed}
    cut_out : governor cut-out pressure [Pa abs] or '8.1 bar(g)' — start of the applications
        and of the leak-down test
    supply : supply (wet) reservoir volume [m³] feeding the circuits through check valves
    compressor : {fad: '300 L/min ANR'} or {delivery: [[pressure, flow], ...]}
    cut_in : governor cut-in pressure (reported; must lie below cut-out)
    applications : number of full applications (the ECE R13 check uses the 8th)
    p_start : start pressure of the applications (default cut-out)
    p_secondary : pressure needed for the secondary braking performance (ECE R13), per
        circuit or for all
    brake_valve, feed_valve : component SPECs of the brake valve and the protection valve
    thermal : 'isothermal' (default) | 'adiabatic' | 'heat-transfer' during an application
    rewarm : reservoirs return to ambient temperature at constant mass between applications
    application_time : duration of each application [s] (default: to equalisation; 5 s with
        heat transfer)
    charge_from, charge_to : charging interval (default 0 bar(g) → cut-out)
    leak / leak_flow : leak component SPEC, or leak flow at cut-out; leak_time (5 min) and
        leak_limit (0.2 bar) of the idle leak-down check
    ambient : ambient temperature (default 20 °C); p_atm : atmospheric pressure
    """
    assumptions: list[str] = []
    patm = c.p_atm_of(p_atm)
    T_amb = c.temp(ambient, "ambient")
    if ambient is None:
        assumptions.append("ambient not given: 20 °C")
    thermal_ = c.thermal_model(thermal)
    if cut_out is None:
        raise InputError("missing cut_out: the governor cut-out pressure, e.g. '8.1 bar(g)'", param="cut_out")
    p_co = c.p_abs(cut_out, "cut_out", patm, "cut-out pressure")
    p_ci = None
    if cut_in is not None:
        p_ci = c.p_abs(cut_in, "cut_in", patm, "cut-in pressure")
        if not p_ci < p_co:
            raise InputError(f"cut-in {p_ci / 1e5:.4g} bar(a) must lie below cut-out {p_co / 1e5:.4g} bar(a)",
                             param="cut_in")
    psec = None if p_secondary is None else c.p_abs(p_secondary, "p_secondary", patm)
    if psec is not None and not patm < psec < p_co:
        raise InputError(f"p_secondary {psec / 1e5:.4g} bar(a) must lie between the atmospheric pressure "
                         f"{patm / 1e5:.4g} bar(a) and the cut-out {p_co / 1e5:.4g} bar(a); give it as gauge, "
                         "e.g. '4.5 bar(g)'", param="p_secondary")
    bv = c.component(brake_valve, "brake_valve")
    fv = c.component(feed_valve, "feed_valve")
    circ = _circuits(circuits, patm, bv, psec)
    Vs = 0.0 if supply is None else c.volume(supply, "supply", allow_zero=True)
    if not isinstance(applications, int) or isinstance(applications, bool) or not 1 <= applications <= 100:
        raise InputError(f"applications must be a whole number 1–100, got {applications!r}", param="applications")
    p0 = p_co if p_start is None else c.p_abs(p_start, "p_start", patm)
    if not p0 > patm:
        raise InputError("the start pressure must be above atmospheric pressure", param="p_start")
    if p0 > p_co * (1 + 1e-9):
        raise InputError(f"the start pressure {p0 / 1e5:.4g} bar(a) is above the cut-out {p_co / 1e5:.4g} bar(a): "
                         "the governor stops charging at cut-out; lower p_start or raise cut_out", param="p_start")
    comp = _compressor(compressor, patm, T_amb)
    if thermal_ == "heat-transfer":
        assumptions.append("heat-transfer: each tank gets the engine's default steel vessel for its volume")
    if Vs > 0:
        assumptions.append("protection valve: check valves from the supply reservoir to every circuit "
                           "(no opening pressure); all reservoirs charge together")
    if rewarm and thermal_ == "isothermal":
        assumptions.append("rewarm has no effect with the isothermal model")

    n_apps = max(applications, 8)
    t_app = None if application_time is None else c.duration(application_time, "application_time")
    if t_app is None and thermal_ == "heat-transfer":
        t_app = 5.0
        assumptions.append("heat-transfer: each application lasts application_time = 5 s (the walls keep "
                           "exchanging heat, so there is no equalisation to wait for)")
    apps = _applications(circ, Vs, p0, n_apps, thermal_, bool(rewarm), T_amb, patm, fv, t_app)
    apps["application_time_s"] = t_app

    # volumes
    motor = [ci for ci in circ if ci.vehicle != "trailer"]
    trailer = [ci for ci in circ if ci.vehicle == "trailer"]
    V_motor = Vs + sum(ci.V for ci in motor if ci.service)
    Vc_motor = sum(ci.Vc for ci in motor if ci.service)
    V_all = Vs + sum(ci.V for ci in circ)
    volumes = {"V_supply_m3": Vs, "V_reservoirs_m3": sum(ci.V for ci in circ), "V_all_m3": V_all,
               "V_service_motor_vehicle_m3": V_motor, "V_chambers_motor_vehicle_m3": Vc_motor,
               "ratio_motor_vehicle": V_motor / Vc_motor if Vc_motor > 0 else None}

    checks: list[dict[str, Any]] = []
    if Vc_motor > 0:
        checks.append(_check("reservoir volume", "FMVSS 121 S5.1.2",
                             "supply + service reservoirs ≥ 12 × service chambers at maximum travel",
                             V_motor / Vc_motor, 12.0, "ratio", upper=False))
    for ci in trailer:
        if ci.service:
            checks.append(_check(f"trailer reservoir volume ({ci.name})", "FMVSS 121 S5.2.1",
                                 "each trailer service reservoir ≥ 8 × the chambers it serves",
                                 ci.V / ci.Vc, 8.0, "ratio", upper=False,
                                 note="the 8× trailer rule is not in REFERENCE.md §5: verify against the standard"))
    charging: dict[str, Any] = {}
    if comp is not None:
        p85, p100 = patm + 85 * PSI, patm + 100 * PSI
        if Vc_motor > 0 and V_motor > 0:
            fm = _charge(comp, V_motor, p85, p100, "isothermal", T_amb)
            allowed = 25.0 * V_motor / (12.0 * Vc_motor)
            fm["allowed_s"] = allowed
            charging["fmvss_85_100_psi"] = fm
            checks.append(_check("compressor build-up 85→100 psi", "FMVSS 121 S5.1.1",
                                 "≤ 25 s × (actual / required reservoir volume)", fm["time_s"], allowed, "s",
                                 upper=True, note="isothermal reservoirs, supply + service reservoirs of the "
                                 "motor vehicle"))
        pf = patm if charge_from is None else c.p_abs(charge_from, "charge_from", patm)
        pt = p_co if charge_to is None else c.p_abs(charge_to, "charge_to", patm)
        if pt > p_co * (1 + 1e-9):
            raise InputError(f"charge_to {pt / 1e5:.4g} bar(a) is above the cut-out {p_co / 1e5:.4g} bar(a): the "
                             "governor stops charging at cut-out; lower charge_to or raise cut_out", param="charge_to")
        if not pf < pt:
            raise InputError(f"charge_from {pf / 1e5:.4g} bar(a) must lie below charge_to {pt / 1e5:.4g} bar(a)",
                             param="charge_from")
        charging["charge"] = _charge(comp, V_all, pf, pt, thermal_ if thermal_ != "heat-transfer" else "isothermal",
                                     T_amb)
        if thermal_ == "heat-transfer":
            assumptions.append("charging time computed with isothermal reservoirs (minutes-long charge)")
    elif Vc_motor > 0:
        checks.append(_check("compressor build-up 85→100 psi", "FMVSS 121 S5.1.1",
                             "≤ 25 s × (actual / required reservoir volume)", None, None, "s", upper=True,
                             note="not evaluated: give compressor = {fad = ...} or a delivery curve"))
    k8 = 8
    for ci, cr in zip(circ, apps["circuits"], strict=True):
        if not ci.service:
            continue
        p8 = cr["p_Pa"][k8]
        if ci.p_secondary is None:
            checks.append(_check(f"8 applications ({ci.name})", "ECE R13 Annex 7",
                                 "pressure after 8 full-stroke applications ≥ pressure for the secondary "
                                 "braking performance", None, None, "Pa", upper=False,
                                 note=f"not evaluated: give p_secondary (pressure after 8: {(p8 - patm) / 1e5:.3f} bar(g))"))
        else:
            checks.append(_check(f"8 applications ({ci.name})", "ECE R13 Annex 7",
                                 "pressure after 8 full-stroke applications ≥ pressure for the secondary "
                                 "braking performance", p8, ci.p_secondary, "Pa", upper=False))
    t_leak = c.duration(leak_time, "leak_time")
    dp_lim = c.dp(leak_limit, "leak_limit")
    lk = _leak(leak, leak_flow, V_all, p_co, t_leak, "isothermal" if thermal_ == "heat-transfer" else thermal_,
               T_amb, patm)
    if lk is None:
        checks.append(_check("idle leak-down", "review §4 (WABCO)", "≤ 0.2 bar below cut-out in 5 min at idle",
                             None, None, "Pa", upper=True, note="not evaluated: give leak or leak_flow"))
    else:
        lk["limit_Pa"] = dp_lim
        checks.append(_check("idle leak-down", "review §4 (WABCO)",
                             f"≤ {dp_lim / 1e5:g} bar below cut-out in {t_leak / 60:g} min at idle",
                             lk["dp_Pa"], dp_lim, "Pa", upper=True,
                             note="compressor unloaded (governor) over the test"))
        if p_ci is not None and p_co - p_ci < dp_lim:
            assumptions.append("the governor band is narrower than the leak limit: the compressor would "
                               "reload during the leak-down test")
    inputs = {"cut_out_Pa": p_co, "cut_in_Pa": p_ci, "p_atm_Pa": patm, "ambient_K": T_amb,
              "brake_valve": bv.to_dict(), "feed_valve": fv.to_dict(),
              "compressor": comp.to_dict() if comp else None, "applications": applications}
    apps["kappa"] = KAPPA_AIR
    return BrakeResult(title=title or "", volumes=volumes, applications=apps, charging=charging, leak=lk,
                       checks=checks, assumptions=assumptions, inputs=inputs,
                       reference=dict(reference or {}))


_BRAKE_KEYS = {"circuits", "cut_out", "supply", "compressor", "cut_in", "applications", "p_start",
               "p_secondary", "brake_valve", "feed_valve", "thermal", "rewarm", "application_time", "charge_from",
               "charge_to",
               "leak", "leak_flow", "leak_time", "leak_limit", "ambient", "p_atm", "title", "reference"}


def brake_case(path: Any, **overrides: Any) -> BrakeResult:
    """Run :func:`brake` from the ``[brake]`` table of a TOML case file (``[[brake.circuits]]``)."""
    kw = c.load_case(path, "brake")
    c.check_keys(kw, _BRAKE_KEYS, f"[brake] of {path}")
    kw.update({k: v for k, v in overrides.items() if v is not None})
    return brake(**kw)
