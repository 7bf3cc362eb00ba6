r"""Small-scale compressed-air energy storage (review section 4, Fig. 13; refs. [38]–[40], [68]).

Three phases on the valve–tank–valve engine, each its own run:

1. **charge** — a compressor of constant delivery ``flow`` fills the tank from ``p_min``
   to ``p_max``; the air enters at ``T_supply`` (after the aftercooler).  The electrical
   energy is :math:`E_{in} = \int q\, w_c(p)\, dt / (η_c η_m)` with the ideal specific work
   of the compression from (p_a, T_a) to the tank pressure p:

   .. math:: w_{iso} = R T_a \ln\frac{p}{p_a}, \qquad
             w_z = \frac{z}{e} R T_a\left[\left(\frac{p}{p_a}\right)^{e/z} - 1\right],
             \quad e = \frac{κ-1}{κ}

   (``compressor = "isothermal"``, or ``"adiabatic"`` (z = 1) and ``"staged"`` with ``stages`` = z
   and intercooling to ambient between equal-ratio stages);
2. **hold** — ``hold`` time with an optional ``leak``; a charge-heated tank cools (heat
   transfer) and loses pressure;
3. **discharge** — through the air motor or turbine (its inlet ``expander`` as a flow
   component) to the atmosphere down to ``p_min``; shaft power
   :math:`P = η_e\, q\, w_e(p, T)` with the isentropic expansion work from the tank state,
   :math:`w_e = c_p T [1 - (p_a/p)^e]` (``expander_process = "adiabatic"``), or the flow
   exergy (``"isothermal"``, reversible with heat from the surroundings); electrical
   :math:`P_{el} = η_g P`.

The round-trip efficiency E_out/E_in is bounded by the ideal limits from
:mod:`airtank.thermo.energy` (isothermal tank between the pressures): 1 for isothermal
compression and expansion, and
``usable_energy(adiabatic) / charge_work(adiabatic)`` for a single-stage adiabatic
compressor and an adiabatic discharge through an isentropic expander.  Energy density:
E_out per tank volume and per mass of tank (thin-wall bound,
:func:`airtank.thermo.energy.tank_mass`) and air.

>>> r = caes(volume="50 L", p_max="10 bar(g)", p_min="2 bar(g)", compressor="isothermal",
...          expander_process="isothermal", thermal="isothermal")
>>> round(r.round_trip_efficiency, 6)
1.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from airtank._display import Display
from airtank.constants import KAPPA_AIR, R_AIR
from airtank.errors import InputError

from . import _common as c

__all__ = ["PLANTS", "CaesResult", "CavernResult", "caes", "caes_case", "cavern", "compressor_work", "run_table", "staged_charge_work", "turbine_work"]

_COMPRESSORS = ("isothermal", "adiabatic", "staged")
_EXPANDERS = ("adiabatic", "isothermal")


def staged_charge_work(V: float, p_start: float, p_end: float, p_atm: float, stages: int = 1,
                       kappa: float = KAPPA_AIR) -> float:
    r"""Ideal work [J] to charge a rigid isothermal tank with a z-stage intercooled compressor.

    .. math:: W = \frac{z V}{e}\left[\frac{p^{1+e/z}}{(1+e/z)\,p_a^{e/z}} - p\right]_{p_s}^{p_e}

    z = 1 is :func:`airtank.thermo.energy.charge_work` (adiabatic); z → ∞ tends to the
    isothermal value.

    >>> from airtank.thermo.energy import charge_work
    >>> round(staged_charge_work(1.0, 1e5, 8e5, 1e5, 1) / float(charge_work(1.0, 1e5, 8e5, 1e5, "adiabatic")), 12)
    1.0
    """
    if not (isinstance(stages, int) and stages >= 1):
        raise InputError(f"stages must be a whole number ≥ 1, got {stages!r}", param="stages")
    e = (kappa - 1.0) / kappa / stages

    def g(p: float) -> float:
        return p ** (1.0 + e) / ((1.0 + e) * p_atm**e) - p

    return V / e * (g(p_end) - g(p_start))


@dataclass
class CaesResult(Display):
    """Result of :func:`caes`; ``to_dict()`` is what ``airtank caes --json`` prints."""

    title: str
    charge: dict[str, Any]
    hold: dict[str, Any]
    discharge: dict[str, Any]
    round_trip_efficiency: float
    limits: dict[str, Any]
    density: dict[str, Any]
    economics: dict[str, Any] | None
    series: dict[str, list[float]]
    balances: dict[str, float]
    assumptions: list[str]
    inputs: dict[str, Any]
    reference: dict[str, Any] = field(default_factory=dict)

    def to_csv(self, path: Any) -> None:
        """The discharge as a time series: t, tank pressure and temperature, electrical power."""
        c.write_csv(path, dict(self.series))

    def figure(self) -> Any:
        """Plotly figure of the discharge: tank pressure and electrical power against time."""
        from plotly.subplots import make_subplots

        patm = self.inputs["p_atm_Pa"]
        s = self.series
        fig = make_subplots(rows=2, cols=1, shared_xaxes=True, subplot_titles=(
            "tank pressure [bar(g)]", "electrical power [W]"))
        fig.add_scatter(x=s["t_s"], y=[(p - patm) / 1e5 for p in s["p_Pa"]], name="p", row=1, col=1)
        fig.add_scatter(x=s["t_s"], y=s["P_W"], name="P", row=2, col=1)
        fig.update_xaxes(title_text="time of the discharge [s]", row=2, col=1)
        fig.update_layout(title=self.title or "CAES discharge", template="plotly_white", showlegend=False)
        return fig

    def plot(self, path: Any) -> None:
        c.write_plot(self.figure(), path)

    def to_dict(self, series: bool = True) -> dict[str, Any]:
        d = {"title": self.title, "round_trip_efficiency": self.round_trip_efficiency,
             "charge": self.charge, "hold": self.hold, "discharge": self.discharge,
             "limits": self.limits, "density": self.density, "economics": self.economics,
             "balances": self.balances, "assumptions": self.assumptions, "inputs": self.inputs,
             "reference": self.reference}
        if series:
            d["series"] = self.series
        return d


def _w_comp(p: float, pa: float, T: float, process: str, z: int) -> float:
    if process == "isothermal":
        return R_AIR * T * math.log(p / pa)
    e = (KAPPA_AIR - 1.0) / KAPPA_AIR / z
    return R_AIR * T / e * ((p / pa) ** e - 1.0)


def _w_exp(p: float, T: float, pa: float, Ta: float, process: str) -> float:
    cp = KAPPA_AIR * R_AIR / (KAPPA_AIR - 1.0)
    if p <= pa:
        return 0.0
    if process == "adiabatic":
        return cp * T * (1.0 - (pa / p) ** ((KAPPA_AIR - 1.0) / KAPPA_AIR))
    return cp * (T - Ta) - Ta * (cp * math.log(T / Ta) - R_AIR * math.log(p / pa))


def _economics(econ: Any, E_out: float, E_per_m3: float) -> dict[str, Any] | None:
    if econ is None:
        return None
    if not isinstance(econ, dict):
        raise InputError("economics must be a table {cost = '23780 USD', energy = '840 kWh', compare = [...]}",
                         param="economics")
    c.check_keys(econ, {"cost", "energy", "power", "compare", "note"}, "economics", param="economics")
    out: dict[str, Any] = {"note": econ.get("note", "")}
    E = c_quantity(econ.get("energy"), "economics.energy") if econ.get("energy") is not None else E_out
    out["E_design_J"] = E
    out["V_needed_m3"] = E / E_per_m3 if E_per_m3 > 0 else None
    if econ.get("power") is not None:
        out["P_design_W"] = c_quantity(econ["power"], "economics.power", "W")
    if econ.get("cost") is not None:
        cost, cur = c.money(econ["cost"], "economics.cost")
        out["cost"], out["currency"] = cost, cur
        out["cost_per_kWh"] = cost / (E / 3.6e6)
    rows = []
    for k, row in enumerate(econ.get("compare", []) or []):
        where = f"economics.compare[{k}]"
        if not isinstance(row, dict):
            raise InputError(f"{where} must be a table {{name, energy, cost}}", param=where)
        c.check_keys(row, {"name", "energy", "cost", "power", "note"}, where, param=where)
        Ek = c_quantity(row.get("energy"), f"{where}.energy")
        ck, cur = c.money(row.get("cost"), f"{where}.cost")
        rows.append({"name": str(row.get("name", f"option{k + 1}")), "E_J": Ek, "cost": ck, "currency": cur,
                     "cost_per_kWh": ck / (Ek / 3.6e6), "note": row.get("note", "")})
    out["compare"] = rows
    return out


def c_quantity(value: Any, param: str, unit: str = "J") -> float:
    from airtank.units import quantity

    if value is None:
        raise InputError(f"missing {param}", param=param)
    return quantity(value, unit, param, what=param, positive=True)


def caes(volume: Any = None, p_max: Any = None, p_min: Any = None, *, compressor: str = "adiabatic",
         stages: int = 1, compressor_efficiency: Any = 1.0, motor_efficiency: Any = 1.0,
         flow: Any = "200 L/min ANR", T_supply: Any = None, thermal: Any = "heat-transfer",
         thermal_discharge: Any = None, hold: Any = 0.0, leak: Any = None,
         expander: Any = "C=0.5 dm3/(s*bar), b=0.3", expander_process: str = "adiabatic",
         expander_efficiency: Any = 1.0, generator_efficiency: Any = 1.0, material: str = "steel",
         economics: Any = None, ambient: Any = None, p_atm: Any = None, points: int = 200,
         title: str = "", reference: Any = None) -> CaesResult:
    """Charge, hold and discharge a small CAES tank; round-trip efficiency and energy density.

    Parameters
    ----------
    volume : tank volume [m³] or '50 L'
    p_max, p_min : charge-to and discharge-to pressures [Pa abs] or '10 bar(g)'
    compressor : 'isothermal' | 'adiabatic' | 'staged' (with ``stages``)
    compressor_efficiency, motor_efficiency : of the compressor (vs its ideal process) and its motor
    flow : compressor delivery (constant), '200 L/min ANR'
    T_supply : air temperature entering the tank (after the aftercooler; default ambient)
    thermal : tank model while charging and holding: 'heat-transfer' (default) | 'isothermal' | 'adiabatic'
    thermal_discharge : tank model while discharging (default ``thermal``)
    hold, leak : storage time and a leak component SPEC
    expander : inlet of the air motor/turbine as a component SPEC
    expander_process : 'adiabatic' (isentropic) | 'isothermal'
    expander_efficiency, generator_efficiency : of the expander (vs ideal) and the generator
    material : tank material for the per-mass density ('steel', 'aluminium', 'stainless')
    economics : {cost, energy, power, compare = [{name, energy, cost}]} (optional)
    """
    from airtank.thermo.energy import charge_work, tank_mass, usable_energy

    assumptions: list[str] = []
    patm = c.p_atm_of(p_atm)
    Ta = c.temp(ambient, "ambient")
    if ambient is None:
        assumptions.append("ambient not given: 20 °C")
    Ts = c.temp(T_supply, "T_supply", Ta)
    if T_supply is None:
        assumptions.append("T_supply not given: the aftercooler delivers at ambient temperature")
    V = c.volume(volume, "volume")
    pmax = c.p_abs(p_max, "p_max", patm)
    pmin = c.p_abs(p_min, "p_min", patm) if p_min is not None else patm * (1 + 1e-3)
    if p_min is None:
        assumptions.append("p_min not given: the tank is used down to atmospheric pressure")
    if not pmin < pmax:
        raise InputError(f"p_min {pmin / 1e5:.4g} bar(a) must lie below p_max {pmax / 1e5:.4g} bar(a)",
                         param="p_min")
    if pmin < patm:
        raise InputError("p_min must not be below atmospheric pressure", param="p_min")
    from airtank.gas.select import choose_model, real_backend

    if choose_model("air", pmax, Ta - 30.0, Ta + 60.0) == "real":
        # Z from the real-gas EOS (the virial form of choose_model holds only below ~50 bar)
        g = real_backend("air", pmax, Ta, Ta)
        Z = float(g.Z(g.rho(pmax, Ta), Ta))
        if not (math.isfinite(Z) and Z > 0):  # pragma: no cover - the EOS is positive in its range
            raise InputError(f"the real-gas EOS gives Z = {Z:g} at p_max: check --p-max", param="p_max")
        assumptions.append(f"ideal gas throughout: at p_max Z ≈ {Z:.4f}, so the ideal-gas mass and energy "
                           f"are off by about {100 * abs(1 / Z - 1):.1f} %")
    if compressor not in _COMPRESSORS:
        raise InputError(f"compressor {compressor!r}: use {', '.join(_COMPRESSORS)}", param="compressor")
    if compressor == "staged":
        if not (isinstance(stages, int) and not isinstance(stages, bool) and 1 <= stages <= 10):
            raise InputError(f"stages must be a whole number 1–10, got {stages!r}", param="stages")
    elif stages != 1:
        raise InputError(f"stages is used only with compressor='staged' (got {compressor!r})", param="stages")
    z = stages if compressor == "staged" else 1
    if expander_process not in _EXPANDERS:
        raise InputError(f"expander_process {expander_process!r}: use {', '.join(_EXPANDERS)}",
                         param="expander_process")
    eta_c = c.fraction(compressor_efficiency, "compressor_efficiency")
    eta_m = c.fraction(motor_efficiency, "motor_efficiency")
    eta_e = c.fraction(expander_efficiency, "expander_efficiency")
    eta_g = c.fraction(generator_efficiency, "generator_efficiency")
    q = c.flow(flow, "flow", patm, Ta)
    if q <= 0:
        raise InputError("flow must be positive", param="flow")
    th_c = c.thermal_model(thermal)
    th_d = th_c if thermal_discharge is None else c.thermal_model(thermal_discharge, "thermal_discharge")
    from airtank.units import quantity

    t_hold = 0.0 if hold is None else quantity(hold, "s", "hold", what="hold time", nonnegative=True)
    exp = c.component(expander, "expander")
    if th_c == "heat-transfer" or th_d == "heat-transfer":
        assumptions.append("heat-transfer: the engine's default steel vessel for the volume; the wall starts "
                           "each phase at the gas temperature")
    assumptions.append("the expander's inlet component sets the flow; the expansion work is taken from the "
                       "tank state (no throttling loss in the inlet)")

    # 1. charge --------------------------------------------------------------------------
    comp = c.CompressorFlow((patm,), (q,))
    g = c.ideal_air()
    t_fill = g.rho(pmax, Ta) * V / q
    raw, model, st, t_c = c.run_network([(V, pmin, Ta, "tank")], [(patm, Ts, "compressor outlet")],
                                        [(1, 0, comp, "compressor")], th_c, Ta, stop=(0, pmax),
                                        t_max=100.0 * t_fill + 10.0)
    bal_c = c.balances(model, raw)[0]

    def p_of(mm: Any, y: np.ndarray) -> float:
        return float(mm.tank_state(y, 0)[0])

    W_ideal = c.integrate(raw, lambda t, y: q * _w_comp(p_of(model, y), patm, Ta, compressor, z))
    E_in = W_ideal / (eta_c * eta_m)
    charge = {"time_s": t_c, "p_start_Pa": pmin, "p_end_Pa": st[0].p, "T_end_K": st[0].T,
              "m_in_kg": bal_c["m_in_kg"], "W_ideal_J": W_ideal, "E_in_J": E_in, "Q_J": bal_c["Q_J"],
              "process": compressor, "stages": z}

    # 2. hold ----------------------------------------------------------------------------
    p_h, T_h = st[0].p, st[0].T
    hold_d: dict[str, Any] = {"duration_s": t_hold, "p_start_Pa": p_h, "T_start_K": T_h}
    bal_h = None
    if t_hold > 0:
        links = [] if leak is None else [(0, 1, c.component(leak, "leak"), "leak")]
        rawh, modelh, sth, _t = c.run_network([(V, p_h, T_h, "tank")], [(patm, Ta, "atmosphere")], links,
                                              th_c, Ta, t_max=t_hold)
        bal_h = c.balances(modelh, rawh)[0]
        if sth[0].p <= pmin:
            raise InputError(f"the tank falls below p_min during the hold ({sth[0].p / 1e5:.4g} bar(a)): "
                             "shorten the hold or reduce the leak", param="hold")
        p_h, T_h = sth[0].p, sth[0].T
        hold_d.update({"m_leaked_kg": bal_h["m_out_kg"], "Q_J": bal_h["Q_J"]})
    hold_d.update({"p_end_Pa": p_h, "T_end_K": T_h})

    # 3. discharge -----------------------------------------------------------------------
    tau = g.rho(p_h, T_h) * V / max(exp.qm(p_h, T_h, 0.0, Ta, g), 1e-30)
    rawd, modeld, std, t_d = c.run_network([(V, p_h, T_h, "tank")], [(patm, Ta, "atmosphere")],
                                           [(0, 1, exp, "expander")], th_d, Ta, stop=(0, pmin),
                                           t_max=1e4 * tau + 10.0)
    if not rawd.stopped:
        raise InputError(f"the discharge did not reach p_min {pmin / 1e5:.4g} bar(a) (the tank stopped at "
                         f"{std[0].p / 1e5:.4g} bar(a)): raise p_min", param="p_min")
    bal_d = c.balances(modeld, rawd)[0]

    def p_el(y: np.ndarray) -> float:
        p, T, _, _ = modeld.tank_state(y, 0)
        return eta_g * eta_e * exp.qm(p, T, patm, Ta, g) * _w_exp(p, T, patm, Ta, expander_process)

    E_out = c.integrate(rawd, lambda t, y: p_el(y))
    ts = np.linspace(0.0, t_d, max(int(points), 10))
    Y = rawd.sol(ts)
    P = [p_el(Y[:, k]) for k in range(ts.size)]
    ps = [float(modeld.tank_state(Y[:, k], 0)[0]) for k in range(ts.size)]
    Tser = [float(modeld.tank_state(Y[:, k], 0)[1]) for k in range(ts.size)]
    X_used = float(usable_energy(V, p_h, pmin, patm, "isothermal", Ta)) if p_h > pmin else 0.0
    discharge = {"time_s": t_d, "p_start_Pa": p_h, "p_end_Pa": std[0].p, "T_end_K": std[0].T,
                 "m_out_kg": bal_d["m_out_kg"], "E_out_J": E_out, "P_mean_W": E_out / t_d,
                 "P_max_W": float(max(P)), "process": expander_process,
                 "exergy_used_J": X_used, "efficiency_vs_exergy": E_out / X_used if X_used > 0 else None,
                 "Q_J": bal_d["Q_J"]}
    eta_rt = E_out / E_in

    # limits and density ---------------------------------------------------------------
    W_iso = float(charge_work(V, pmin, pmax, patm, "isothermal"))
    W_ad = float(charge_work(V, pmin, pmax, patm, "adiabatic"))
    U_iso = float(usable_energy(V, pmax, pmin, patm, "isothermal", Ta))
    U_ad = float(usable_energy(V, pmax, pmin, patm, "adiabatic", Ta))
    limits = {"isothermal": U_iso / W_iso, "adiabatic": U_ad / W_ad,
              "W_charge_isothermal_J": W_iso, "W_charge_adiabatic_J": W_ad,
              "W_charge_staged_J": staged_charge_work(V, pmin, pmax, patm, z),
              "E_usable_isothermal_J": U_iso, "E_usable_adiabatic_J": U_ad,
              "note": "two reference cases with ideal machines between the same pressures: 'isothermal' "
                      "(isothermal compression and expansion: the second-law bound of every configuration) "
                      "and 'adiabatic' (single-stage adiabatic compressor whose heat is lost, tank at ambient "
                      "after the charge, adiabatic discharge through an isentropic expander); a tank that "
                      "takes heat from its walls while discharging can exceed the latter"}
    M_tank = float(tank_mass(V, pmax, patm, material))
    m_air = g.rho(pmax, Ta) * V
    density = {"E_J_per_m3": E_out / V, "E_J_per_kg": E_out / (M_tank + m_air),
               "E_kWh_per_m3": E_out / V / 3.6e6, "E_Wh_per_kg": E_out / (M_tank + m_air) / 3.6e3,
               "tank_mass_kg": M_tank, "air_mass_kg": m_air, "material": material,
               "note": "tank mass: thin-wall membrane lower bound (thermo.energy.tank_mass)"}
    econ = _economics(economics, E_out, E_out / V)
    mtot = max(bal_c["m_in_kg"], 1e-30)
    balances = {"charge_mass_error_kg": bal_c["mass_error_kg"], "charge_energy_error_J": bal_c["energy_error_J"],
                "discharge_mass_error_kg": bal_d["mass_error_kg"],
                "discharge_energy_error_J": bal_d["energy_error_J"],
                "hold_mass_error_kg": bal_h["mass_error_kg"] if bal_h else 0.0,
                "hold_energy_error_J": bal_h["energy_error_J"] if bal_h else 0.0,
                "max_mass_rel_error": max(abs(bal_c["mass_error_kg"]), abs(bal_d["mass_error_kg"]),
                                          abs(bal_h["mass_error_kg"]) if bal_h else 0.0) / mtot,
                # relative to the enthalpy that entered the tank while charging
                "max_energy_rel_error": max(abs(bal_c["energy_error_J"]), abs(bal_d["energy_error_J"]),
                                            abs(bal_h["energy_error_J"]) if bal_h else 0.0)
                / max(bal_c["H_in_J"], 1e-30)}
    inputs = {"V_m3": V, "p_max_Pa": pmax, "p_min_Pa": pmin, "p_atm_Pa": patm, "ambient_K": Ta,
              "T_supply_K": Ts, "qm_kg_s": q, "compressor": compressor, "stages": z,
              "compressor_efficiency": eta_c, "motor_efficiency": eta_m, "expander": exp.to_dict(),
              "expander_process": expander_process, "expander_efficiency": eta_e,
              "generator_efficiency": eta_g, "thermal": th_c, "thermal_discharge": th_d, "hold_s": t_hold}
    return CaesResult(title=title or "", charge=charge, hold=hold_d, discharge=discharge,
                      round_trip_efficiency=eta_rt, limits=limits, density=density, economics=econ,
                      series={"t_s": ts.tolist(), "p_Pa": ps, "T_K": Tser, "P_W": P}, balances=balances,
                      assumptions=assumptions, inputs=inputs, reference=dict(reference or {}))


_CAES_KEYS = {"volume", "p_max", "p_min", "compressor", "stages", "compressor_efficiency", "motor_efficiency",
              "flow", "T_supply", "thermal", "thermal_discharge", "hold", "leak", "expander", "expander_process",
              "expander_efficiency", "generator_efficiency", "material", "economics", "ambient", "p_atm",
              "points", "title", "reference"}


def caes_case(path: Any, **overrides: Any) -> CaesResult | CavernResult:
    """Run :func:`caes` (or :func:`cavern` when the table says ``plant = "cavern"``) from the
    ``[caes]`` table of a TOML case file."""
    kw = c.load_case(path, "caes")
    kw.update({k: v for k, v in overrides.items() if v is not None})
    return run_table(kw, f"[caes] of {path}")


def run_table(kw: dict[str, Any], where: str = "[caes]") -> CaesResult | CavernResult:
    """Run the keywords of a ``[caes]`` table: ``plant = "tank"`` (default, :func:`caes`) or
    ``"cavern"`` (:func:`cavern`); the keys are checked against the plant's."""
    plant = kw.pop("plant", "tank")
    if plant == "cavern":
        c.check_keys(kw, _CAVERN_KEYS - {"plant"}, where)
        return cavern(**kw)
    if plant != "tank":
        raise InputError(f"plant {plant!r}: use 'tank' (small CAES, default) or 'cavern' (large CAES)", param="plant")
    c.check_keys(kw, _CAES_KEYS, where)
    return caes(**kw)


# ===================================================================== large CAES ===
# Issue 18 item 3: a salt cavern at 45-74 bar, MW scale; diabatic (fuel-fired
# expansion, optional recuperator) or adiabatic (a thermal store returns the heat of
# compression).  The cavern is an engine tank (mass and energy balance on the real-gas
# backend, thermal model from the registry); compressor and turbine are per-kg ideal-gas
# stage laws with efficiencies, evaluated at the cavern state along the run.

_MODES = ("diabatic", "adiabatic")
_CP = KAPPA_AIR * R_AIR / (KAPPA_AIR - 1.0)
_E = (KAPPA_AIR - 1.0) / KAPPA_AIR

#: published figures of the two diabatic plants (for the examples and tests)
PLANTS: dict[str, dict[str, Any]] = {
    "Huntorf": {
        "source": "Crotogino, Mohmeyer, Scharf 2001, 'Huntorf CAES: more than 20 years of successful "
                  "operation', SMRI spring meeting, Orlando; Budt et al. 2016, Applied Energy 170, 250-268",
        "commissioned": 1978, "P_out_W": 290e6, "P_out_after_2006_W": 321e6, "P_in_W": 60e6,
        "V_m3": 310e3, "p_window_bar": "46-72 (also quoted 43-70)",
        "qm_discharge_kg_s": 417.0, "qm_charge_kg_s": 108.0,
        "electricity_in_per_out": 0.8, "fuel_per_out": 1.6, "heat_rate_kJ_per_kWh": 5800.0,
        "efficiency": 0.42,
        "efficiency_basis": "electricity out / (electricity in + fuel heat, LHV)",
    },
    "McIntosh": {
        "source": "Crotogino et al. 2001 (as above); Budt et al. 2016 (as above)",
        "commissioned": 1991, "P_out_W": 110e6, "V_m3": 538e3, "p_window_bar": "45-74",
        "electricity_in_per_out": 0.69, "fuel_per_out": 1.17, "heat_rate_kJ_per_kWh": 4220.0,
        "efficiency": 0.54,
        "efficiency_basis": "electricity out / (electricity in + fuel heat, LHV); with a recuperator",
    },
}


def _stage_ratio(p: float, pa: float, z: int) -> float:
    return (p / pa) ** (1.0 / z)


def compressor_work(p: float, p_atm: float, T_in: float, stages: int, efficiency: float) -> tuple[float, float]:
    r"""Work [J/kg] of a z-stage compressor with intercooling to ``T_in`` between equal-ratio
    stages of isentropic efficiency η, from p_atm to p, and the stage outlet temperature [K].

    .. math:: w = \frac{z\,c_p T_{in}}{η}\left[\left(\frac{p}{p_a}\right)^{e/z} - 1\right],\qquad
              T_{out} = T_{in}\left(1 + \frac{(p/p_a)^{e/z} - 1}{η}\right)

    (ideal gas, κ = 1.4).  With η = 1 the work per kg integrated over an isothermal tank's
    charge is :func:`staged_charge_work` divided by the charged mass.

    >>> round(compressor_work(8e5, 1e5, 293.15, 1, 1.0)[0] / (_CP * 293.15 * (8 ** _E - 1)), 12)
    1.0
    """
    r = _stage_ratio(p, p_atm, stages) ** _E - 1.0
    return stages * _CP * T_in * r / efficiency, T_in * (1.0 + r / efficiency)


def turbine_work(p_in: float, T_in: float, p_out: float, efficiency: float) -> tuple[float, float]:
    r"""Work [J/kg] of an expansion from (p_in, T_in) to p_out with isentropic efficiency η,
    and the outlet temperature [K]: w = η c_p T_in [1 − (p_out/p_in)^e] (ideal gas, κ = 1.4)."""
    if p_in <= p_out:
        return 0.0, T_in
    w = efficiency * _CP * T_in * (1.0 - (p_out / p_in) ** _E)
    return w, T_in - w / _CP


@dataclass
class CavernResult:
    """Result of :func:`cavern`; ``to_dict()`` is what ``airtank caes --json`` prints for a cavern."""

    title: str
    mode: str
    charge: dict[str, Any]
    discharge: dict[str, Any]
    efficiency: dict[str, Any]
    limits: dict[str, Any]
    density: dict[str, Any]
    series: dict[str, list[float]]
    balances: dict[str, float]
    assumptions: list[str]
    inputs: dict[str, Any]
    reference: dict[str, Any] = field(default_factory=dict)

    @property
    def round_trip_efficiency(self) -> float:
        return float(self.efficiency["round_trip"])

    def to_csv(self, path: Any) -> None:
        c.write_csv(path, dict(self.series))

    def figure(self) -> Any:
        from plotly.subplots import make_subplots

        s = self.series
        fig = make_subplots(rows=2, cols=1, shared_xaxes=True,
                            subplot_titles=("cavern pressure [bar(a)]", "electrical power out [MW]"))
        fig.add_scatter(x=[t / 3600 for t in s["t_s"]], y=[p / 1e5 for p in s["p_Pa"]], name="p", row=1, col=1)
        fig.add_scatter(x=[t / 3600 for t in s["t_s"]], y=[P / 1e6 for P in s["P_W"]], name="P", row=2, col=1)
        fig.update_xaxes(title_text="time of the discharge [h]", row=2, col=1)
        fig.update_layout(title=self.title or "CAES cavern discharge", template="plotly_white", showlegend=False)
        return fig

    def plot(self, path: Any) -> None:
        c.write_plot(self.figure(), path)

    def to_dict(self, series: bool = True) -> dict[str, Any]:
        d = {"title": self.title, "plant": "cavern", "mode": self.mode,
             "round_trip_efficiency": self.round_trip_efficiency, "efficiency": self.efficiency,
             "charge": self.charge, "discharge": self.discharge, "limits": self.limits,
             "density": self.density, "balances": self.balances, "assumptions": self.assumptions,
             "inputs": self.inputs, "reference": self.reference}
        if series:
            d["series"] = self.series
        return d


def cavern(volume: Any = None, p_max: Any = None, p_min: Any = None, *, mode: str = "diabatic",
           charge_flow: Any = None, discharge_flow: Any = None, stages: int = 2,
           compressor_efficiency: Any = 0.85, motor_efficiency: Any = 0.97, T_store: Any = None,
           T_supply: Any = None, thermal: Any = "isothermal", gas: str = "auto",
           p_turbine: Any = None, p_lp: Any = None, T_hp: Any = None, T_lp: Any = None,
           turbine_efficiency: Any = 0.85, generator_efficiency: Any = 0.98,
           combustor_efficiency: Any = 0.98, recuperator: Any = 0.0, store_efficiency: Any = 0.9,
           reference_plant_efficiency: Any = None, ambient: Any = None, p_atm: Any = None,
           points: int = 200, title: str = "", reference: Any = None) -> CavernResult:
    """Large CAES in a cavern: charge from p_min to p_max, discharge back; round-trip efficiency.

    Parameters
    ----------
    volume : cavern volume, '310000 m3'
    p_max, p_min : pressure window, '72 bar(a)', '46 bar(a)'
    mode : 'diabatic' (fuel heats the air before the turbines) | 'adiabatic' (a thermal store
        returns the heat of compression; no fuel)
    charge_flow, discharge_flow : constant mass flows, '108 kg/s', '417 kg/s'
    stages : compressor stages (intercooled to ambient in diabatic mode; in adiabatic mode
        each stage's heat goes to the store, the air is cooled to ``T_supply`` after it)
    compressor_efficiency, motor_efficiency : isentropic per stage; motor
    T_store : cavern (rock) temperature, default ambient; T_supply : air entering the cavern
        (after the aftercooler), default ``T_store``
    thermal : cavern model from the registry, 'isothermal' (default: the rock holds the
        temperature) or 'adiabatic'
    gas : 'auto' (real gas at these pressures), 'real' or 'ideal'
    p_turbine : throttled turbine inlet pressure (default: sliding, the cavern pressure)
    p_lp : inlet pressure of a second (low-pressure) turbine with reheat (diabatic)
    T_hp, T_lp : combustor outlet temperatures before the HP and LP turbines (diabatic)
    turbine_efficiency, generator_efficiency, combustor_efficiency
    recuperator : effectiveness of the exhaust-to-air recuperator (diabatic, 0 = none)
    store_efficiency : share of the compression temperature rise the store returns (adiabatic)
    reference_plant_efficiency : electricity per fuel heat of a reference plant: adds the
        efficiency with the fuel counted as the electricity it could have made
    """
    from airtank.gas import get_gas
    from airtank.units import quantity

    assumptions: list[str] = []
    if mode not in _MODES:
        raise InputError(f"mode {mode!r}: use {', '.join(_MODES)}", param="mode")
    patm = c.p_atm_of(p_atm)
    Ta = c.temp(ambient, "ambient")
    Tc = c.temp(T_store, "T_store", Ta)
    Ts = c.temp(T_supply, "T_supply", Tc)
    V = c.volume(volume, "volume")
    if p_max is None or p_min is None:
        raise InputError("a cavern needs its pressure window: p_max and p_min, e.g. '72 bar(a)', '46 bar(a)'",
                         param="p_max" if p_max is None else "p_min")
    pmax, pmin = c.p_abs(p_max, "p_max", patm), c.p_abs(p_min, "p_min", patm)
    if not patm < pmin < pmax:
        raise InputError(f"p_min {pmin / 1e5:.4g} bar(a) must lie between the atmosphere and p_max "
                         f"{pmax / 1e5:.4g} bar(a)", param="p_min")
    if not (isinstance(stages, int) and not isinstance(stages, bool) and 1 <= stages <= 10):
        raise InputError(f"stages must be a whole number 1-10, got {stages!r}", param="stages")
    for nm, v in (("charge_flow", charge_flow), ("discharge_flow", discharge_flow)):
        if v is None:
            raise InputError(f"missing {nm}: a mass flow, e.g. '100 kg/s'", param=nm)
    qc, qd = c.flow(charge_flow, "charge_flow", patm, Ta), c.flow(discharge_flow, "discharge_flow", patm, Ta)
    if qc <= 0 or qd <= 0:
        raise InputError("charge_flow and discharge_flow must be positive", param="charge_flow" if qc <= 0 else "discharge_flow")
    eta_c = c.fraction(compressor_efficiency, "compressor_efficiency")
    eta_m = c.fraction(motor_efficiency, "motor_efficiency")
    eta_t = c.fraction(turbine_efficiency, "turbine_efficiency")
    eta_g = c.fraction(generator_efficiency, "generator_efficiency")
    eta_b = c.fraction(combustor_efficiency, "combustor_efficiency")
    eps = c.fraction(recuperator, "recuperator", lo=0.0, hi=0.99, lo_open=False)
    eta_s = c.fraction(store_efficiency, "store_efficiency", lo=0.0, lo_open=False)
    eta_ref = None if reference_plant_efficiency is None else c.fraction(reference_plant_efficiency,
                                                                          "reference_plant_efficiency")
    th = c.thermal_model(thermal)
    if th not in ("isothermal", "adiabatic"):
        raise InputError(f"thermal {th!r}: a cavern is 'isothermal' (rock temperature) or 'adiabatic'; the "
                         "heat-transfer models need a steel vessel", param="thermal")
    pt = None if p_turbine is None else c.p_abs(p_turbine, "p_turbine", patm)
    if pt is not None and pt > pmin:
        raise InputError(f"p_turbine {pt / 1e5:.4g} bar(a) is above p_min {pmin / 1e5:.4g} bar(a): the cavern "
                         "could not feed the throttled turbine to the end; raise p_min or lower p_turbine",
                         param="p_turbine")
    plp = None if p_lp is None else c.p_abs(p_lp, "p_lp", patm)
    if plp is not None and not patm < plp < (pt if pt is not None else pmin):
        raise InputError("p_lp must lie between the atmosphere and the HP turbine inlet", param="p_lp")

    def temp_opt(v: Any, nm: str) -> float | None:
        return None if v is None else quantity(v, "K", nm, what=nm, positive=True)

    Thp, Tlp = temp_opt(T_hp, "T_hp"), temp_opt(T_lp, "T_lp")
    if mode == "diabatic":
        if Thp is None:
            raise InputError("a diabatic plant needs T_hp, the combustor outlet temperature before the "
                             "(HP) turbine, e.g. '550 degC'", param="T_hp")
        if plp is not None and Tlp is None:
            raise InputError("p_lp (a reheat LP turbine) needs T_lp, e.g. '825 degC'", param="T_lp")
        if Tlp is not None and plp is None:
            raise InputError("T_lp needs p_lp, the LP turbine inlet pressure", param="p_lp")
    else:
        for nm, v in (("T_hp", T_hp), ("T_lp", T_lp), ("p_lp", p_lp), ("recuperator", recuperator or None)):
            if v is not None:
                raise InputError(f"{nm} belongs to a diabatic plant (fuel); an adiabatic plant reheats "
                                 "from its thermal store (store_efficiency)", param=nm)
    T_env = (min(Ta, Tc, Ts) - 80.0, max(Ta, Tc, Ts) + 80.0)
    g = get_gas("air", gas, p_max=pmax, T_min=T_env[0], T_max=T_env[1], fast=True)
    gas_used = "ideal" if g is c.ideal_air() else "real"
    assumptions.append(f"cavern gas: {gas_used} ({'real-gas EOS' if gas_used == 'real' else 'ideal gas'}); "
                       "compressor and turbine stage laws: ideal gas, κ = 1.4, c_p = 1005 J/(kg K) "
                       "(hot combustion gas: c_p ≈ 1.1-1.2 kJ/(kg K), fuel mass neglected)")
    if thermal is None:
        assumptions.append("thermal not given: isothermal cavern (the rock holds the temperature)")

    # the compressor's heat: intercooled (diabatic) or stored (adiabatic)
    def w_in(p: float) -> float:
        return compressor_work(p, patm, Ta, stages, eta_c)[0]

    def T_stage_out(p: float) -> float:
        return compressor_work(p, patm, Ta, stages, eta_c)[1]

    # 1. charge ------------------------------------------------------------------------
    comp = c.CompressorFlow((patm,), (qc,))
    t_fill = (g.rho(pmax, Tc) - g.rho(pmin, Tc)) * V / qc
    raw, model, st, t_c = c.run_network([(V, pmin, Tc, "cavern")], [(patm, Ts, "aftercooler")],
                                        [(1, 0, comp, "compressor")], th, Tc, stop=(0, pmax),
                                        t_max=10.0 * t_fill + 10.0, gas=g)
    if not raw.stopped:  # pragma: no cover - constant inflow always reaches p_max
        raise InputError("the charge did not reach p_max", param="p_max")
    bal_c = c.balances(model, raw)[0]

    def p_of(mm: Any, y: np.ndarray) -> float:
        return float(mm.tank_state(y, 0)[0])

    W_shaft = c.integrate(raw, lambda t, y: qc * w_in(p_of(model, y)))
    E_in = W_shaft / eta_m
    Q_store = 0.0
    if mode == "adiabatic":
        # each stage's air leaves at T_out; the store takes it back to T_in (ambient)
        Q_store = c.integrate(raw, lambda t, y: qc * stages * _CP * (T_stage_out(p_of(model, y)) - Ta))
    charge = {"time_s": t_c, "p_start_Pa": pmin, "p_end_Pa": st[0].p, "T_end_K": st[0].T,
              "m_in_kg": bal_c["m_in_kg"], "qm_kg_s": qc, "W_shaft_J": W_shaft, "E_in_J": E_in,
              "P_in_mean_W": E_in / t_c, "Q_store_J": Q_store, "stages": stages}

    # 2. discharge ---------------------------------------------------------------------
    T_out_mean = T_stage_out(math.sqrt(pmin * pmax))  # store temperature (mid-window compression)

    def per_kg(p: float, T: float) -> tuple[float, float, float]:
        """Turbine work, fuel heat and heat from the store [J/kg] of air leaving the cavern at (p, T)."""
        p1 = p if pt is None else pt  # throttling: isenthalpic, ideal gas keeps T
        if mode == "adiabatic":
            T1 = T + eta_s * (T_out_mean - T)
            w, qs, Tx, pin = 0.0, 0.0, T, p1
            for _k in range(stages):  # reheated from the store before each of z equal-ratio stages
                qs += _CP * max(T1 - Tx, 0.0)
                pout = max(pin / (p1 / patm) ** (1.0 / stages), patm)
                dw, Tx = turbine_work(pin, T1, pout, eta_t)
                w += dw
                pin = pout
            return w, 0.0, qs
        assert Thp is not None
        w1, Tx = turbine_work(p1, Thp, plp if plp is not None else patm, eta_t)
        w2, Tex = (0.0, Tx)
        q = 0.0
        if plp is not None and Tlp is not None:
            w2, Tex = turbine_work(plp, Tlp, patm, eta_t)
            q += _CP * max(Tlp - Tx, 0.0)
        T_rec = T + eps * max(Tex - T, 0.0)
        q += _CP * max(Thp - T_rec, 0.0)
        return w1 + w2, q / eta_b, 0.0

    out_link = c.CompressorFlow((patm,), (qd,))
    t_emp = (g.rho(pmax, Tc) - g.rho(pmin, Tc)) * V / qd
    rawd, modeld, std, t_d = c.run_network([(V, st[0].p, st[0].T, "cavern")], [(patm, Ta, "turbine")],
                                           [(0, 1, out_link, "turbine")], th, Tc, stop=(0, pmin),
                                           t_max=10.0 * t_emp + 10.0, gas=g)
    if not rawd.stopped:  # pragma: no cover
        raise InputError("the discharge did not reach p_min", param="p_min")
    bal_d = c.balances(modeld, rawd)[0]

    def state(y: np.ndarray) -> tuple[float, float]:
        p, T, _, _ = modeld.tank_state(y, 0)
        return float(p), float(T)

    W_t = c.integrate(rawd, lambda t, y: qd * per_kg(*state(y))[0])
    Q_fuel = c.integrate(rawd, lambda t, y: qd * per_kg(*state(y))[1])
    Q_back = c.integrate(rawd, lambda t, y: qd * per_kg(*state(y))[2]) if mode == "adiabatic" else 0.0
    if Q_back > Q_store * (1 + 1e-9):
        raise InputError(f"the thermal store would return {Q_back / 3.6e9:.4g} MWh but stored only "
                         f"{Q_store / 3.6e9:.4g} MWh: lower store_efficiency (the store returns its heat at "
                         "the mid-window compression temperature)", param="store_efficiency")
    E_out = eta_g * W_t
    ts = np.linspace(0.0, t_d, max(int(points), 10))
    Y = rawd.sol(ts)
    sts = [state(Y[:, k]) for k in range(ts.size)]
    P = [eta_g * qd * per_kg(p, T)[0] for p, T in sts]
    discharge = {"time_s": t_d, "p_start_Pa": st[0].p, "p_end_Pa": std[0].p, "T_end_K": std[0].T,
                 "m_out_kg": bal_d["m_out_kg"], "qm_kg_s": qd, "W_turbine_J": W_t, "E_out_J": E_out,
                 "P_out_mean_W": E_out / t_d, "P_out_max_W": float(max(P)), "Q_fuel_J": Q_fuel,
                 "p_turbine_Pa": pt, "T_store_K": T_out_mean if mode == "adiabatic" else None,
                 "Q_store_returned_J": Q_back}
    eff: dict[str, Any] = {
        "round_trip": E_out / (E_in + Q_fuel),
        "basis": "electricity out / (electricity in + fuel heat): the basis of the published 42 % "
                 "(Huntorf) and 54 % (McIntosh)",
        "electricity_in_per_out": E_in / E_out,
        "fuel_per_out": Q_fuel / E_out,
        "heat_rate_kJ_per_kWh": Q_fuel / E_out * 3600.0,
        "electric_ratio_out_in": E_out / E_in,
    }
    if eta_ref is not None:
        eff["round_trip_fuel_as_electricity"] = E_out / (E_in + eta_ref * Q_fuel)
        eff["reference_plant_efficiency"] = eta_ref
    # ideal references over the same pressure window (isothermal cavern, ideal machines)
    from airtank.thermo.energy import charge_work, usable_energy

    limits = {"W_charge_isothermal_J": float(charge_work(V, pmin, pmax, patm, "isothermal")),
              "W_charge_staged_ideal_J": staged_charge_work(V, pmin, pmax, patm, stages),
              "E_usable_isothermal_J": float(usable_energy(V, pmax, pmin, patm, "isothermal", Tc)),
              "note": "ideal-gas isothermal cavern at the window's pressures: the exergy stored "
                      "(E_usable_isothermal_J) bounds an adiabatic plant's output"}
    density = {"E_J_per_m3": E_out / V, "E_kWh_per_m3": E_out / V / 3.6e6,
               "m_cycled_kg": bal_d["m_out_kg"], "E_MWh": E_out / 3.6e9}
    mtot = max(bal_c["m_in_kg"], 1e-30)
    balances = {"charge_mass_error_kg": bal_c["mass_error_kg"], "discharge_mass_error_kg": bal_d["mass_error_kg"],
                "max_mass_rel_error": max(abs(bal_c["mass_error_kg"]), abs(bal_d["mass_error_kg"])) / mtot,
                "charge_energy_error_J": bal_c["energy_error_J"], "discharge_energy_error_J": bal_d["energy_error_J"]}
    inputs = {"V_m3": V, "p_max_Pa": pmax, "p_min_Pa": pmin, "p_atm_Pa": patm, "ambient_K": Ta,
              "T_store_K": Tc, "T_supply_K": Ts, "mode": mode, "qm_charge_kg_s": qc, "qm_discharge_kg_s": qd,
              "stages": stages, "compressor_efficiency": eta_c, "motor_efficiency": eta_m,
              "turbine_efficiency": eta_t, "generator_efficiency": eta_g, "combustor_efficiency": eta_b,
              "recuperator": eps, "store_efficiency": eta_s, "p_turbine_Pa": pt, "p_lp_Pa": plp,
              "T_hp_K": Thp, "T_lp_K": Tlp, "thermal": th, "gas": gas_used}
    return CavernResult(title=title or "", mode=mode, charge=charge, discharge=discharge, efficiency=eff,
                        limits=limits, density=density,
                        series={"t_s": ts.tolist(), "p_Pa": [s[0] for s in sts], "T_K": [s[1] for s in sts],
                                "P_W": P},
                        balances=balances, assumptions=assumptions, inputs=inputs,
                        reference=dict(reference or {}))


_CAVERN_KEYS = {"plant", "volume", "p_max", "p_min", "mode", "charge_flow", "discharge_flow", "stages",
                "compressor_efficiency", "motor_efficiency", "T_store", "T_supply", "thermal", "gas",
                "p_turbine", "p_lp", "T_hp", "T_lp", "turbine_efficiency", "generator_efficiency",
                "combustor_efficiency", "recuperator", "store_efficiency", "reference_plant_efficiency",
                "ambient", "p_atm", "points", "title", "reference"}
