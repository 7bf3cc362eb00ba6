"""Physical constants and reference states (SI units).

Reference states (REFERENCE.md §1) -- never mix them silently:

* ANR (ISO 8778): 100 kPa, 293.15 K, 65 % RH, density 1.185 kg/m³, R = 288 J/(kg K).
  Used by ISO 6358 flow rates ("dm³/min (ANR)").
* normal (DIN 1343): 101.325 kPa, 273.15 K, dry air; used for Nm³ and kWh/Nm³.
* US standard (scf/scfm): 14.7 psia and 68 °F (dry air density computed with R_AIR); the
  other named states (ISO 1217, CAGI 14.5 psia / 68 °F, 14.696 psia / 60 °F) are below and
  in docs/units.md.

>>> round(P_ANR / (R_ANR * T_ANR), 4)   # ISO 8778 quotes 1.185 (65 % RH)
1.1845
>>> round(RHO_NORMAL, 4)
1.2923
"""

from __future__ import annotations

# --- universal -------------------------------------------------------------------------
G0 = 9.80665  #: standard gravity [m/s²]
R_UNIVERSAL = 8.314462618  #: molar gas constant [J/(mol K)]
T_ZERO_C = 273.15  #: 0 °C in K
P_STD_ATM = 101325.0  #: standard atmosphere [Pa]
SIGMA_SB = 5.670374419e-8  #: Stefan–Boltzmann constant [W/(m² K⁴)]

# --- unit factors (exact) --------------------------------------------------------------
PSI = 6894.757293168  #: 1 psi in Pa
BAR = 1.0e5  #: 1 bar in Pa
INCH = 0.0254  #: [m]
FOOT = 0.3048  #: [m]
CUBIC_FOOT = FOOT**3  #: [m³]
US_GALLON = 231.0 * INCH**3  #: US liquid gallon [m³] = 3.785411784e-3 (exact)
POUND = 0.45359237  #: [kg]
KWH = 3.6e6  #: [J]
HOUR = 3600.0  #: [s]
YEAR_HOURS = 8760.0  #: hours in a (non-leap) year

# --- dry air and nitrogen (ideal-gas values) -------------------------------------------
M_AIR = 0.0289647  #: molar mass of dry air [kg/mol]
R_AIR = 287.05  #: specific gas constant of dry air [J/(kg K)]
KAPPA_AIR = 1.4  #: ratio of specific heats of air (ideal, near ambient)
CP_AIR = KAPPA_AIR * R_AIR / (KAPPA_AIR - 1.0)  #: [J/(kg K)] = 1004.7
CV_AIR = R_AIR / (KAPPA_AIR - 1.0)  #: [J/(kg K)] = 717.6
M_N2 = 0.0280134  #: [kg/mol]
R_N2 = R_UNIVERSAL / M_N2  #: [J/(kg K)] = 296.80
KAPPA_N2 = 1.4

# --- ANR, ISO 8778 ---------------------------------------------------------------------
P_ANR = 100_000.0  #: [Pa]
T_ANR = 293.15  #: [K]
RHO_ANR = 1.185  #: ISO 8778 density of the reference atmosphere [kg/m³]
R_ANR = 288.0  #: gas constant used by ISO 6358 for ANR air [J/(kg K)]

# --- normal, DIN 1343 ------------------------------------------------------------------
P_NORMAL = 101_325.0  #: [Pa]
T_NORMAL = 273.15  #: [K]
RHO_NORMAL = P_NORMAL / (R_AIR * T_NORMAL)  #: dry air [kg/m³] ≈ 1.2922

# --- US standard (CAGI) ----------------------------------------------------------------
P_SCF = 14.7 * PSI  #: [Pa]
T_SCF = (68.0 - 32.0) / 1.8 + T_ZERO_C  #: 68 °F [K]
RHO_SCF = P_SCF / (R_AIR * T_SCF)  #: dry air [kg/m³] ≈ 1.2045

# --- further named reference states of free air (docs/units.md) -------------------------
P_ISO1217 = 100_000.0  #: ISO 1217 (Annex C/E) standard inlet: 1 bar(a) [Pa]
T_ISO1217 = 293.15  #: 20 °C [K] (dry air)
P_CAGI = 14.5 * PSI  #: CAGI data sheets (ISO 1217 in US units): 14.5 psia [Pa]
T_CAGI = T_SCF  #: 68 °F [K] (0 % RH)
P_US60 = P_STD_ATM  #: US standard at 60 °F: 14.696 psia = 1 atm [Pa]
T_US60 = (60.0 - 32.0) / 1.8 + T_ZERO_C  #: 60 °F [K] (dry air)

# --- defaults used when a user gives none (always reported as assumptions) -------------
P_ATM_DEFAULT = P_STD_ATM  #: atmospheric pressure for gauge conversions [Pa]
T_AMB_DEFAULT = 293.15  #: ambient temperature [K]

# ISO 6358 unit of sonic conductance: 1 dm³/(s·bar) = 1e-8 m³/(s·Pa)
DM3_S_BAR = 1.0e-8  #: [m³/(s Pa)]

# --- valve flow coefficients (water) ---------------------------------------------------
#: Cv per Kv (exact unit conversion): Kv is the water flow in m³/h at a 1 bar pressure drop
#: (VDI/VDE 2173, IEC 60534), Cv the water flow in US gal/min at 1 psi (ANSI/ISA 75.01,
#: water at 60 °F); the flow of a given valve scales as √Δp, both are for specific gravity 1,
#: so Cv/Kv = (1 m³/h in US gal/min)·√(1 psi / 1 bar) = 1.15609 (the review prints 1.16).
CV_PER_KV = (1.0 / (60.0 * US_GALLON)) * (PSI / BAR) ** 0.5
