"""Linear handling analysis with python-control: modes against speed and lateral acceleration,
yaw-rate/steer frequency responses and the stability boundary (critical speed).

    from scenarios.studies import linear_analysis as la
    p = vehicle.load("midsize_sedan")
    modes = la.modes_over_speed(p, "two_track", speeds)     # natural frequency, damping per speed
    v = la.critical_speed(p, "single_track", factors={"rear.cornering_stiffness": 0.6})

The models are linearised with :func:`vehicle.linearize` (CasADi's exact jacobian of m.rhs) at
straight running (:meth:`m.straight_running`) or at a steady turn (the steady states of
:mod:`vehicle.steady_state`); the two lateral modes (sideslip and yaw) are the eigenvalues whose
eigenvectors lie most in (v_y, L r) — the longitudinal and wheel-spin modes are left out.

Natural frequency and damping of the pair come from its characteristic polynomial
s^2 + 2 zeta omega s + omega^2 = (s - l1)(s - l2): omega = sqrt(l1 l2), zeta = -(l1 + l2)/(2 omega),
which covers the complex pair (zeta < 1) and two real roots (zeta >= 1) alike.

**Closed forms of the linear single-track** (Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012,
ch. 1, the two-degree-of-freedom vehicle model; Mitschke & Wallentowitz, Dynamik der
Kraftfahrzeuge, ch. on the linear single-track model). With axle cornering stiffnesses C_f, C_r
> 0 [N/rad], mass m, yaw inertia I, CG-to-axle distances a, b, L = a + b, forward speed u and the
states (v_y, r):

    A = [[-(C_f + C_r)/(m u),        -u - (a C_f - b C_r)/(m u)],
         [-(a C_f - b C_r)/(I u),    -(a^2 C_f + b^2 C_r)/(I u)]]
    det(sI - A) = s^2 + s [(C_f + C_r)/(m u) + (a^2 C_f + b^2 C_r)/(I u)]
                  + C_f C_r L^2/(m I u^2) - (a C_f - b C_r)/I

(the constant term is det A; (C_f + C_r)(a^2 C_f + b^2 C_r) - (a C_f - b C_r)^2 = C_f C_r L^2).
It vanishes at u^2 = C_f C_r L^2 / (m (a C_f - b C_r)) = -L/K with the understeer gradient
K = m (b C_r - a C_f)/(L C_f C_r) [rad per m/s^2]: an oversteering vehicle (a C_f > b C_r,
K < 0) is unstable above the critical speed

    v_crit = L sqrt(C_f C_r / (m (a C_f - b C_r))) = sqrt(-L/K).

(The form sqrt(-L^2 C_f C_r / (m (a C_f - b C_r))) seen in texts uses the SAE sign convention,
C < 0.)

**With the car's chassis** (issue 12: roll steer, roll camber, compliance steer, steering
wind-up; the scenario's default, ``--set chassis=rigid`` for the planar rigid body above) the
polynomial is no longer the two-line form, but the steady-state yaw gain is still
(u/L)/(1 + K u^2/L) with K the chassis' understeer gradient, so det A = 0 at u^2 = -L/K:
:func:`closed_form_critical_speed_of` takes K from the closed form of the linear single-track
with that chassis (vehicle.understeer_budget.linear_understeer_budget) and equals the critical
speed of the linearised linear single-track to 1e-6 (tests/scenarios/test_linear_analysis.py).
The sedan's chassis adds about 1.9 deg/g of understeer, so the oversteering variant scales the
rear cornering stiffness by 0.45 (0.6 oversteers only the rigid car).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tyre import TyreError

from scenarios.errors import ScenarioError
from scenarios.registry import CHASSIS, MODEL, Parameter, ScenarioResult, scenario
from scenarios.studies.factors import model_with_factors, with_factors

LATERAL_STATES = ("vy_m_s", "yaw_rate_rad_s")
OUTPUTS = ("yaw_rate_rad_s", "lateral_acceleration_m_s2")


def linear_system(m, x0, u0, outputs=OUTPUTS):
    """vehicle.linearize at (x0, u0): the dynamic states, the steer input, the given outputs
    (its CasADi jacobian Function is cached on the model, so scans over operating points build
    it once)."""
    import vehicle
    return vehicle.linearize(m, x0, u0, inputs=["steer_angle_rad"], outputs=list(outputs))


def lateral_pair(sys, wheelbase_m: float) -> np.ndarray:
    """The two eigenvalues of sys.A whose eigenvectors lie most in (v_y, L r)."""
    A = np.asarray(sys.A)
    values, vectors = np.linalg.eig(A)
    names = list(sys.state_labels)
    iy, ir = names.index("vy_m_s"), names.index("yaw_rate_rad_s")
    scale = np.ones(len(names))
    scale[ir] = wheelbase_m
    weighted = np.abs(vectors) * scale[:, None]
    weighted /= np.linalg.norm(weighted, axis=0, keepdims=True)
    participation = weighted[iy] ** 2 + weighted[ir] ** 2
    order = np.argsort(-participation)[:2]
    pair = values[order]
    return pair[np.argsort(pair.real)]


def frequency_and_damping(pair) -> tuple[float, float]:
    """(omega [rad/s], zeta [1]) of s^2 + 2 zeta omega s + omega^2 = (s - l1)(s - l2)."""
    product = float(np.real(pair[0] * pair[1]))
    total = float(np.real(pair[0] + pair[1]))
    omega = math.sqrt(abs(product))
    return omega, (-total / (2.0 * omega) if omega > 0 else math.nan)


@dataclass
class Modes:
    """Lateral modes over an operating parameter (speed or lateral acceleration)."""
    parameter: np.ndarray            # speeds [m/s] or lateral accelerations [m/s^2]
    eigenvalues: np.ndarray          # (N, 2) complex [1/s]
    natural_frequency_rad_s: np.ndarray
    damping_ratio: np.ndarray
    yaw_rate_gain_1_per_s: np.ndarray   # steady-state (DC) gain of yaw rate per steer angle
    systems: list


def modes_over_speed(p, model: str, speeds, factors=None, linear=False) -> Modes:
    """Linearise at straight running at each speed; the lateral modes and the DC yaw gain."""
    m = model_with_factors(p, model, factors, linear)
    pairs, omegas, zetas, gains, systems = [], [], [], [], []
    for speed in np.asarray(speeds, float):
        x0, u0 = m.straight_running(float(speed))
        sys = linear_system(m, x0, u0)
        pair = lateral_pair(sys, p.wheelbase_m)
        omega, zeta = frequency_and_damping(pair)
        pairs.append(pair)
        omegas.append(omega)
        zetas.append(zeta)
        with np.errstate(all="ignore"):
            gains.append(float(np.real(np.asarray(sys(0.0))[0, 0])) if np.all(pair.real < 0)
                         else math.nan)
        systems.append(sys)
    return Modes(np.asarray(speeds, float), np.array(pairs), np.array(omegas), np.array(zetas),
                 np.array(gains), systems)


def modes_over_lateral_acceleration(p, model: str, speed_m_s: float, accelerations,
                                    factors=None) -> Modes:
    """Linearise at steady turns (constant speed, each lateral acceleration: the steady states
    of vehicle.steady_state, each warm-started from the previous one); NaN where the steady
    state does not exist."""
    import vehicle
    from vehicle import steady_state
    m = model_with_factors(p, model, factors)
    pairs: list[Any]
    systems: list[Any]
    pairs, omegas, zetas, gains, systems = [], [], [], [], []
    state = None
    for level in np.asarray(accelerations, float):
        try:
            state = steady_state.solve(m, speed_m_s, "lateral_acceleration", float(level),
                                       guess=state)
        except vehicle.VehicleError:
            state = None
            pairs.append([math.nan, math.nan])
            omegas.append(math.nan)
            zetas.append(math.nan)
            gains.append(math.nan)
            systems.append(None)
            continue
        sys = linear_system(m, state.x, state.u)
        pair = lateral_pair(sys, p.wheelbase_m)
        omega, zeta = frequency_and_damping(pair)
        pairs.append(pair)
        omegas.append(omega)
        zetas.append(zeta)
        gains.append(float(np.real(np.asarray(sys(0.0))[0, 0])))
        systems.append(sys)
    return Modes(np.asarray(accelerations, float), np.array(pairs, dtype=complex),
                 np.array(omegas), np.array(zetas), np.array(gains), systems)


def largest_real_part(p, model, speed, factors=None, linear=False, _cache={}) -> float:
    """The larger real part of the lateral pair at straight running [1/s]."""
    key = (id(p), model, repr(factors), linear)
    if key not in _cache:       # the model holds its cached jacobian Function
        _cache.clear()
        _cache[key] = (model_with_factors(p, model, factors, linear), p)
    m, _ = _cache[key]
    x0, u0 = m.straight_running(float(speed))
    return float(lateral_pair(linear_system(m, x0, u0), p.wheelbase_m).real.max())


def critical_speed(p, model: str, factors=None, linear=False, low=5.0, high=80.0,
                   points=16) -> float:
    """The speed [m/s] at which the lateral pair crosses into the right half-plane (Brent's
    method on the largest real part, bracketed on a grid); NaN if stable up to ``high``."""
    from scipy.optimize import brentq
    speeds = np.linspace(low, high, points)
    values = [largest_real_part(p, model, v, factors, linear) for v in speeds]
    for i in range(len(speeds) - 1):
        if values[i] < 0.0 <= values[i + 1]:
            return float(brentq(lambda v: largest_real_part(p, model, v, factors, linear),
                                speeds[i], speeds[i + 1], xtol=1e-10, rtol=1e-12))
    return math.nan


def axle_cornering_stiffness(p, factors=None) -> tuple[float, float]:
    """(C_f, C_r) [N/rad] the linear single-track uses: the tyre pair of each axle at its static
    load (the linear model's own attributes)."""
    m = model_with_factors(p, "single_track", factors, linear=True)
    return m.cornering_stiffness_front_n_per_rad, m.cornering_stiffness_rear_n_per_rad


def closed_form_polynomial(p, cf, cr, speed):
    """(1, c1, c0) of det(sI - A) of the linear single-track (module docstring)."""
    m, iz = p.mass_kg, p.yaw_inertia_kg_m2
    a, b = p.cg_to_front_axle_m, p.cg_to_rear_axle_m
    L = a + b
    c1 = (cf + cr) / (m * speed) + (a * a * cf + b * b * cr) / (iz * speed)
    c0 = cf * cr * L * L / (m * iz * speed ** 2) - (a * cf - b * cr) / iz
    return np.array([1.0, c1, c0])


def closed_form_critical_speed(p, cf, cr) -> float:
    """v_crit = L sqrt(C_f C_r / (m (a C_f - b C_r))) [m/s]; NaN for an understeering vehicle."""
    a, b = p.cg_to_front_axle_m, p.cg_to_rear_axle_m
    excess = a * cf - b * cr
    if excess <= 0:
        return math.nan
    return (a + b) * math.sqrt(cf * cr / (p.mass_kg * excess))


def closed_form_understeer_gradient(p, factors=None) -> float:
    """K [rad per m/s^2] of the linear single-track of p (its chassis: kinematics, compliance,
    steering; the tyres with the factors, no aligning torque as in the linear model) from the
    closed form of vehicle.understeer_budget.linear_understeer_budget, on the steering-wheel
    basis (the model's steer input is the steering-wheel angle over the ratio). For a rigid
    chassis it is m (b C_r - a C_f)/(L C_f C_r)."""
    from vehicle import suspension as sus, understeer_budget as ub
    pv = with_factors(p, factors)
    budget = ub.linear_understeer_budget(pv, pv.chassis, *sus.axle_tyre_stiffnesses(pv),
                                         steering=pv.steering, aligning_torque=False)
    return float(budget.understeer_gradient_s2_per_m)


def closed_form_critical_speed_of(p, factors=None) -> float:
    """v_crit = sqrt(-L/K) [m/s] with K of :func:`closed_form_understeer_gradient` (the speed at
    which the steady-state yaw gain (u/L)/(1 + K u^2/L) of the linear model diverges: det A = 0);
    NaN for an understeering car. Equals :func:`closed_form_critical_speed` for a rigid chassis."""
    K = closed_form_understeer_gradient(p, factors)
    return math.sqrt(-p.wheelbase_m / K) if K < 0 else math.nan


def bode_data(sys, frequencies_hz):
    """(magnitude [1/s], phase [deg]) of yaw rate per steer angle at the frequencies."""
    w = 2 * np.pi * np.asarray(frequencies_hz, float)
    response = np.array([np.asarray(sys(1j * wk))[0, 0] for wk in w])
    return np.abs(response), np.degrees(np.unwrap(np.angle(response)))


# --------------------------------------------------------------------------------------------
# Gallery scenario

def _finite(value):
    return float(value) if math.isfinite(value) else None


def _long_table(tables) -> dict:
    """One CSV in long format: a row per (table, abscissa value, quantity) with columns
    ``table``, ``abscissa`` (its name with unit), ``abscissa_value``, ``quantity`` (its name
    with unit; damping ratios are dimensionless) and ``value`` -- no blank padding."""
    rows = [(table, x_name, float(x), q_name, float(v))
            for table, x_name, xs, quantities in tables
            for q_name, values in quantities.items()
            for x, v in zip(xs, values)]
    names = ("table", "abscissa", "abscissa_value", "quantity", "value")
    return {n: np.array([r[i] for r in rows], dtype=object if i in (0, 1, 3) else float)
            for i, n in enumerate(names)}


OVERSTEER_FACTOR_LOW_TEXT = "the rear tyre's lowest factor that keeps it a tyre"


def oversteer_factor_check(setup, parameters):
    """oversteer_rear_cornering_stiffness refused before the run where the rear tyre's variant
    is no tyre: the lower end of its range is the tyre's own check (Tyre.variant; bakker1987's
    side-force peak passes 90 deg below a factor of about 0.26), the message one line with the
    tyre's reason and valid range."""
    value = parameters.oversteer_rear_cornering_stiffness
    p = setup.parameters()
    try:
        with_factors(p, {"rear.cornering_stiffness": value})
    except TyreError as error:
        raise ScenarioError(f"parameter oversteer_rear_cornering_stiffness = {value:g} is "
                            f"invalid for the rear tyre {p.tyre_rear.name} (expected a value in "
                            f"[{OVERSTEER_FACTOR_LOW_TEXT}, 1]): {error}") from None


@scenario("linear_analysis",
          "linearised handling: lateral modes vs speed and lateral acceleration, yaw-rate Bode, "
          "critical speed of oversteering tyres vs closed form",
          parameters=(MODEL, CHASSIS,
                      Parameter("max_speed_m_s", 60.0, "m/s", "highest speed analysed",
                                low=10.0, high=90.0),
                      Parameter("speed_m_s", 80.0 / 3.6, "m/s",
                                "speed of the lateral-acceleration analysis", low=5.0, high=80.0),
                      Parameter("oversteer_rear_cornering_stiffness", 0.45, "-",
                                "rear cornering-stiffness factor of the oversteering tyres "
                                "(0.45: the sedan's compliant chassis adds about 1.9 deg/g of "
                                "understeer, so the tyres alone must oversteer strongly)",
                                high=1.0, low_text=OVERSTEER_FACTOR_LOW_TEXT)),
          check=oversteer_factor_check)
def linear_analysis_scenario(setup, parameters):
    p = setup.parameters()
    if parameters.chassis == "rigid":
        p = p.rigid()
    r = _analyse(p, parameters)
    fig = _figure(r, p, parameters)
    at = np.flatnonzero(np.isclose(r.speeds, 80 / 3.6))   # in the grid unless max_speed < it
    metrics = {
        "natural_frequency_at_80_km_h_hz": (float(r.nominal.natural_frequency_rad_s[at[0]]
                                                  / (2 * np.pi)) if at.size else None),
        "damping_ratio_at_80_km_h": float(r.nominal.damping_ratio[at[0]]) if at.size else None,
        "critical_speed_m_s": _finite(r.v_shipped),
        "oversteer_variant_rear_cornering_stiffness_factor":
            r.factors["rear.cornering_stiffness"],
        "oversteer_variant_critical_speed_m_s": _finite(r.v_numeric),
        "oversteer_variant_critical_speed_linear_single_track_m_s": _finite(r.v_linear),
        "oversteer_variant_critical_speed_closed_form_m_s": _finite(r.v_closed),
    }
    columns = _long_table([
        ("modes_over_speed", "speed_m_s", r.speeds,
         {"natural_frequency_hz": r.nominal.natural_frequency_rad_s / (2 * np.pi),
          "damping_ratio": r.nominal.damping_ratio,
          "yaw_rate_gain_1_per_s": r.nominal.yaw_rate_gain_1_per_s}),
        ("oversteer_variant_over_speed", "speed_m_s", r.oversteer_speeds,
         {"largest_real_part_1_per_s": r.oversteer.eigenvalues.real.max(axis=1)}),
        ("modes_over_lateral_acceleration", "lateral_acceleration_m_s2", r.accelerations,
         {"natural_frequency_hz": r.by_ay.natural_frequency_rad_s / (2 * np.pi),
          "damping_ratio": r.by_ay.damping_ratio})])
    return ScenarioResult(metrics=metrics, columns=columns, figure=fig,
                          inputs={"oversteer_factors": r.factors,
                                  "axle_cornering_stiffness_n_per_rad": [r.cf, r.cr]})


@dataclass
class _Analysis:
    """What the gallery scenario computes: the shipped car's modes over speed, an oversteering
    variant's, their critical speeds (nonlinear, linear, closed form) and the modes in turns."""
    speeds: np.ndarray
    nominal: Modes
    factors: dict
    oversteer_speeds: np.ndarray
    oversteer: Modes
    v_shipped: float
    v_numeric: float
    v_linear: float
    v_closed: float
    cf: float
    cr: float
    accelerations: np.ndarray
    by_ay: Modes


def _analyse(p, parameters) -> _Analysis:
    kind = parameters.model
    speeds = np.unique(np.concatenate([np.linspace(5.0, parameters.max_speed_m_s, 23),
                                       [10.0, 20.0, 30.0, 40.0, 80 / 3.6]]))
    speeds = speeds[speeds <= parameters.max_speed_m_s]
    nominal = modes_over_speed(p, kind, speeds)
    factors = {"rear.cornering_stiffness": parameters.oversteer_rear_cornering_stiffness}
    oversteer_speeds = np.linspace(5.0, 80.0, 31)
    oversteer = modes_over_speed(p, kind, oversteer_speeds, factors)
    # the shipped car's own critical speed (NaN -> null for an understeering car), then the
    # oversteering variant (rear cornering stiffness scaled) that shows the stability boundary
    v_shipped = critical_speed(p, kind)
    v_numeric = critical_speed(p, kind, factors)
    v_linear = critical_speed(p, "single_track", factors, linear=True)
    cf, cr = axle_cornering_stiffness(p, factors)
    v_closed = closed_form_critical_speed_of(p, factors)
    accelerations = np.linspace(0.5, 7.5, 15)
    by_ay = modes_over_lateral_acceleration(p, kind, parameters.speed_m_s, accelerations)
    return _Analysis(speeds, nominal, factors, oversteer_speeds, oversteer, v_shipped,
                     v_numeric, v_linear, v_closed, cf, cr, accelerations, by_ay)


def _figure(r: _Analysis, p, parameters):
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    kind = parameters.model
    fig, axes = plt.subplots(2, 3, figsize=(16, 9))
    ax = axes[0, 0]
    ax.plot(r.speeds, r.nominal.natural_frequency_rad_s / (2 * np.pi), "o-",
            label="shipped tyres")
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("natural frequency [Hz]")
    ax.set_title("lateral modes: natural frequency")
    ax2 = axes[0, 1]
    ax2.plot(r.speeds, r.nominal.damping_ratio, "o-", label="shipped tyres")
    ax2.set_xlabel("speed [m/s]")
    ax2.set_ylabel("damping ratio [-]")
    ax2.set_title("lateral modes: damping")
    ax3 = _stability_panel(axes[0, 2], r, kind)
    frequencies = np.logspace(-1, 1, 120)
    for speed in (10.0, 20.0, 30.0, 40.0):
        if speed > parameters.max_speed_m_s:
            continue
        sys = r.nominal.systems[int(np.argmin(np.abs(r.speeds - speed)))]
        magnitude, phase = bode_data(sys, frequencies)
        axes[1, 0].semilogx(frequencies, 20 * np.log10(magnitude), label=f"{speed:g} m/s")
        axes[1, 1].semilogx(frequencies, phase, label=f"{speed:g} m/s")
    axes[1, 0].set_xlabel("steer frequency [Hz]")
    axes[1, 0].set_ylabel("yaw rate / steer angle [dB re 1 1/s]")
    axes[1, 0].set_title("yaw-rate response to steer (Bode magnitude)")
    axes[1, 1].set_xlabel("steer frequency [Hz]")
    axes[1, 1].set_ylabel("phase [deg]")
    axes[1, 1].set_title("yaw-rate response to steer (Bode phase)")
    ax6 = axes[1, 2]
    ax6.plot(r.accelerations, r.by_ay.natural_frequency_rad_s / (2 * np.pi), "o-",
             label="natural frequency [Hz]")
    ax6.plot(r.accelerations, r.by_ay.damping_ratio, "s-", label="damping ratio [-]")
    ax6.set_xlabel("lateral acceleration [m/s²]")
    ax6.set_ylabel("natural frequency [Hz] / damping ratio [-]")
    ax6.set_title(f"lateral modes in steady turns at {parameters.speed_m_s:.1f} m/s")
    for a in axes.flat:
        a.grid(True, which="both", alpha=0.3)
        if a.get_legend_handles_labels()[0] and a is not ax3:
            a.legend(fontsize=8)
    fig.suptitle(f"Linear handling analysis: {p.name}, {kind} model")
    fig.tight_layout()
    return fig


def _stability_panel(ax3, r: _Analysis, kind: str):
    """The oversteering variant's largest real part over speed with its critical speeds."""
    real = r.oversteer.eigenvalues.real.max(axis=1)
    ax3.plot(r.oversteer_speeds, real, "o-", label=f"{kind}, rear cornering stiffness "
                                                   f"x{r.factors['rear.cornering_stiffness']:g}")
    ax3.axhline(0.0, color="k", lw=0.8)
    if math.isfinite(r.v_numeric):
        ax3.axvline(r.v_numeric, color="C1",
                    label=f"variant's critical speed, {kind}: {r.v_numeric:.2f} m/s")
    if math.isfinite(r.v_closed):
        ax3.axvline(r.v_closed, color="C2", ls="--",
                    label=f"closed form (linear single-track): {r.v_closed:.2f} m/s")
    ax3.set_xlabel("speed [m/s]")
    ax3.set_ylabel("largest real part of the lateral pair [1/s]")
    ax3.set_title("stability boundary of an oversteering variant\n(shipped car: "
                  + (f"critical speed {r.v_shipped:.2f} m/s)" if math.isfinite(r.v_shipped)
                     else "no critical speed)"), fontsize=10)
    ax3.legend(fontsize=8)
    return ax3
