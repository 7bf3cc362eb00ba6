"""Result of an engine run: named time series, phases, events, energy, assumptions."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from airtank._display import Display


@dataclass
class TankResult(Display):
    """Time response of one or more tanks (python-control's ``TimeResponseData`` style).

    Attributes
    ----------
    scenario : "discharge" | "charge" | "charge-discharge" | "transfer"
    t : times [s]; p, T, Tw, m : per-tank arrays [Pa abs], [K], [K], [kg] of shape (ntanks, nt)
    qm_in, qm_out : mass flow into / out of each tank [kg/s]
    time_s : time to reach the target (or the end of the run) [s]
    phases : list of dicts {port, regime, t_start_s, t_end_s}
    events : list of dicts {t_s, port, from, to}
    energy : heat and enthalpy exchanged per tank [J], masses in/out [kg]
    """

    scenario: str
    t: np.ndarray
    p: np.ndarray
    T: np.ndarray
    Tw: np.ndarray
    m: np.ndarray
    qm_in: np.ndarray
    qm_out: np.ndarray
    time_s: float
    reached: bool
    phases: list[dict[str, Any]]
    events: list[dict[str, Any]]
    energy: list[dict[str, float]]
    gas: dict[str, str]
    thermal: str
    assumptions: list[str]
    inputs: dict[str, Any]
    tank_names: list[str]
    extra: dict[str, Any] = field(default_factory=dict)
    #: outer-surface wall temperature per tank [K] (= Tw for the lumped wall; Tw is the
    #: inner surface, the one the gas sees)
    Tw_outer: np.ndarray | None = None
    #: the wall model of the run: {"model": "lumped" | "1d", "nodes", "conduction_drop_lumped_K"}
    wall: dict[str, Any] | None = None
    #: the temperature a sensor in the gas reads, per tank [K] (None: no sensor model)
    T_sensed: np.ndarray | None = None
    #: the sensor model: {"tau_s"} or {"bead_d_m", "tau_s_min", "tau_s_max"} (None: none)
    sensor: dict[str, Any] | None = None

    # convenience for the common single-tank case
    @property
    def final(self) -> dict[str, float]:
        d = {"p_Pa": float(self.p[0, -1]), "T_K": float(self.T[0, -1]), "m_kg": float(self.m[0, -1]),
             "Tw_K": float(self.Tw[0, -1])}
        if self.wall is not None:
            d["Tw_inner_K"] = float(self.Tw[0, -1])
            d["Tw_outer_K"] = float((self.Tw if self.Tw_outer is None else self.Tw_outer)[0, -1])
        if self.T_sensed is not None:
            d["T_sensed_K"] = float(self.T_sensed[0, -1])
        return d

    def _check_finite(self) -> None:
        for name in ("t", "p", "T", "Tw", "m", "qm_in", "qm_out"):
            a = getattr(self, name)
            if not np.all(np.isfinite(a)):
                from ..errors import ConvergenceError

                raise ConvergenceError(f"the run produced non-finite values in {name}")

    def to_dict(self, series: bool = True) -> dict[str, Any]:
        """What ``--json`` prints (SI, units in the keys)."""
        self._check_finite()
        d: dict[str, Any] = {
            "scenario": self.scenario,
            "time_s": float(self.time_s),
            "reached": bool(self.reached),
            "final": self.final,
            "T_min_K": float(np.min(self.T[0])),
            "T_max_K": float(np.max(self.T[0])),
            "phases": self.phases,
            "events": self.events,
            "energy": self.energy[0] if len(self.energy) == 1 else self.energy,
            "gas": self.gas,
            "thermal": self.thermal,
            "assumptions": self.assumptions,
            "inputs": self.inputs,
        }
        if self.wall is not None:
            d["wall"] = self.wall
        if self.sensor is not None:
            d["sensor"] = self.sensor
        d.update(self.extra)
        if len(self.tank_names) > 1:
            d["tanks"] = [
                {"name": nm, "final": {"p_Pa": float(self.p[i, -1]), "T_K": float(self.T[i, -1]),
                                       "m_kg": float(self.m[i, -1])},
                 "T_min_K": float(np.min(self.T[i])), "T_max_K": float(np.max(self.T[i]))}
                for i, nm in enumerate(self.tank_names)
            ]
        if series:
            s: dict[str, Any] = {
                "t_s": self.t.tolist(),
                "p_Pa": self.p[0].tolist(),
                "T_K": self.T[0].tolist(),
                "m_kg": self.m[0].tolist(),
                "Tw_K": self.Tw[0].tolist(),
                **({"Tw_outer_K": self.Tw_outer[0].tolist()} if self.Tw_outer is not None and self.wall else {}),
                **({"T_sensed_K": self.T_sensed[0].tolist()} if self.T_sensed is not None else {}),
                "qm_in_kg_s": self.qm_in[0].tolist(),
                "qm_out_kg_s": self.qm_out[0].tolist(),
            }
            for port, reg in self.regime_series().items():
                s["regime" if len(self.ports) == 1 else f"regime_{port}"] = reg
            if len(self.tank_names) > 1:
                for i, nm in enumerate(self.tank_names[1:], start=1):
                    s[f"p_Pa_{nm}"] = self.p[i].tolist()
                    s[f"T_K_{nm}"] = self.T[i].tolist()
                    s[f"m_kg_{nm}"] = self.m[i].tolist()
            d["series"] = s
        return d

    @property
    def ports(self) -> list[str]:
        seen: list[str] = []
        for ph in self.phases:
            if ph["port"] not in seen:
                seen.append(ph["port"])
        return seen

    def regime_series(self) -> dict[str, list[str]]:
        """Flow regime of each port at every time of the series ("choked", "subsonic",
        "no-flow"); a sample exactly at a switch takes the regime that starts there."""
        out: dict[str, list[str]] = {}
        for port in self.ports:
            phs = [ph for ph in self.phases if ph["port"] == port]
            starts = np.array([ph["t_start_s"] for ph in phs])
            idx = np.clip(np.searchsorted(starts, self.t, side="right") - 1, 0, len(phs) - 1)
            out[port] = [phs[k]["regime"] for k in idx]
        return out

    def to_csv(self, path: Any) -> None:
        """Write the time series as CSV with units in the header."""
        self._check_finite()
        cols = ["t_s"]
        data = [self.t]
        for i, nm in enumerate(self.tank_names):
            suf = "" if i == 0 else f"_{nm}"
            cols += [f"p_Pa{suf}", f"T_K{suf}", f"Tw_K{suf}", f"m_kg{suf}", f"qm_in_kg_s{suf}", f"qm_out_kg_s{suf}"]
            data += [self.p[i], self.T[i], self.Tw[i], self.m[i], self.qm_in[i], self.qm_out[i]]
        regs = self.regime_series()
        for port, reg in regs.items():
            cols.append("regime" if len(regs) == 1 else f"regime_{port}")
            data.append(np.array(reg, dtype=object))
        try:
            fh = open(path, "w", newline="")
        except OSError as exc:
            from ..errors import InputError

            raise InputError(f"cannot write {str(path)!r}: {exc.strerror or exc}", param="csv") from None
        with fh:
            w = csv.writer(fh)
            w.writerow(cols)
            for row in zip(*data, strict=True):
                w.writerow([v if isinstance(v, str) else f"{v:.10g}" for v in row])

    def pressure_at(self, t: Any, tank: int = 0) -> Any:
        """Pressure [Pa abs] at time(s) t, from the dense series."""
        return np.interp(t, self.t, self.p[tank])

    def figure(self) -> Any:
        """A plotly figure: pressure and temperature against time."""
        from plotly.subplots import make_subplots

        fig = make_subplots(rows=2, cols=1, shared_xaxes=True, vertical_spacing=0.08,
                            subplot_titles=("pressure", "temperature"))
        for i, nm in enumerate(self.tank_names):
            fig.add_scatter(x=self.t, y=self.p[i] / 1e5, name=f"p {nm} [bar(a)]", row=1, col=1)
            fig.add_scatter(x=self.t, y=self.T[i], name=f"T {nm} [K]", row=2, col=1)
            if _has_wall(self.thermal):
                fig.add_scatter(x=self.t, y=self.Tw[i], name=f"wall {nm} [K]", row=2, col=1,
                                line={"dash": "dot"})
        for ph in self.phases:
            if ph["regime"] == "choked" and math.isfinite(ph["t_end_s"]):
                fig.add_vrect(x0=ph["t_start_s"], x1=ph["t_end_s"], fillcolor="orange", opacity=0.12,
                              line_width=0, row=1, col=1)
        fig.update_xaxes(title_text="time [s]", row=2, col=1)
        fig.update_yaxes(title_text="bar(a)", row=1, col=1)
        fig.update_yaxes(title_text="K", row=2, col=1)
        fig.update_layout(title=f"airtank {self.scenario} ({self.thermal}, {self.gas['model']} gas)",
                          height=600, template="plotly_white")
        return fig

    def plot(self, path: Any) -> None:
        """Write the plot: ``.html`` (interactive, plotly) or ``.png``/``.svg`` (matplotlib-free
        static export needs kaleido; we fall back to HTML-only and say so)."""
        from pathlib import Path

        from ..errors import InputError

        path = Path(path)
        fig = self.figure()
        if path.suffix.lower() in (".html", ".htm"):
            try:
                fig.write_html(str(path), include_plotlyjs=True)
            except OSError as exc:
                raise InputError(f"cannot write {str(path)!r}: {exc.strerror or exc}", param="plot") from None
            return
        if path.suffix.lower() in (".png", ".svg", ".pdf"):
            try:
                fig.write_image(str(path))
            except Exception as exc:  # kaleido missing or failing
                raise InputError(f"cannot write {path.suffix} plot ({exc.__class__.__name__}): "
                                 "use an .html file name", param="plot") from None
            return
        raise InputError(f"plot file {str(path)!r} must end in .html or .png", param="plot")


def _has_wall(thermal: str) -> bool:
    """Whether the run's thermal model has a wall state (the registry's ``has_wall``)."""
    from .thermal import get

    try:
        return bool(get(thermal).has_wall)
    except Exception:  # a model unregistered since the run: no wall curve
        return False
