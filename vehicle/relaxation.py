"""The transient tyre: first-order relaxation of the slips, backend-generic functions.

A tyre's forces do not follow its slip at once: the contact patch must roll about one relaxation
length sigma before a step in slip has built up (1 - 1/e of) its force. The standard
single-contact-point model (Pacejka, Tire and Vehicle Dynamics, 3rd ed. 2012, ch. 7, the
"stretched string"/contact point on carcass springs of stiffness C_c = C_F/sigma; MF-Tyre's
"linear transient" model, also Adams Tire's transient option for its Pacejka '89/'94 models)
gives each wheel two
states, the lagged slips kappa' and alpha' at which the steady-state tyre is then evaluated:

    sigma_kappa d(kappa')/dt = V_den (kappa - kappa')                               (1)
    sigma_alpha d(alpha')/dt = V_den (alpha - alpha')

kappa, alpha are the kinematic slips of the wheel (vehicle.model.wheel_slips: kappa = -V_sx/V_den,
tan(alpha) = -V_y/V_den), V_den its low-speed divisor, sigma the tyre's relaxation lengths at the
wheel load (``tyre.Tyre.relaxation_lengths(fz)``). Above the low-speed width v0 (V_den = |V_x|),
(1) is exactly MF-Tyre's deflection form for the longitudinal deflection u = sigma_kappa kappa',

    sigma_kappa du/dt + |V_x| u = -sigma_kappa V_sx,

and the same for the lateral one with tan(alpha') (for the angle itself, as here, they agree to
first order; the angle keeps the state within +-90 deg). At a speed V a sinusoidal slip of
frequency f is followed with the lag 1/(1 + j 2 pi f sigma/V): phase atan(2 pi f sigma/V).

**Standstill.** The rate V_den/sigma of (1) is where the transient model is singular: with |V_x|
it vanishes at standstill (the deflection of MF-Tyre then integrates the slip velocity, an
undamped spring). Here the divisor is the project's low-speed one, V_den = (V_x^2 + v0^2)/(2 v0)
below v0 (vehicle.model.slip_speed, never below v0/2): only the leakage term is changed, the
slip velocity still drives (1) exactly, and every rate stays bounded (|d kappa'/dt| <= |kappa -
kappa'| V_den / sigma). A relaxation length is floored at ``RELAXATION_LENGTH_FLOOR_M`` (a lifted
wheel has sigma -> 0 and no force; the floor keeps its state from becoming stiff).

**Low-speed damping.** Below MF-Tyre's VXLOW the transient model needs damping, or the carcass
spring oscillates against the vehicle (Pacejka 2012, ch. 8, the transient model at low speed:
an extra force -k_Vlow V_s with k_Vlow = k_Vlow0 (1 + cos(pi V_x/VXLOW))/2 for |V_x| <= VXLOW and 0
above; MFeval uses the same weight for its low-speed reductions). Here the weight
W = (1 + cos(pi V_x/V_low))/2 (|V_x| < V_low, else 0; C1 at V_low, smooth at 0) blends the slip
at which the tyre is evaluated from the lagged towards the kinematic one,

    kappa_tyre = kappa' + W (kappa - kappa'),   alpha_tyre = alpha' + W (alpha - alpha').     (2)

By (1), kappa - kappa' = sigma_kappa (d kappa'/dt)/V_den: the added force W C_kappa (kappa -
kappa') is a damper on the carcass deflection rate du/dt with coefficient W C_kappa / V_den --
MF-Tyre's k_Vlow term with k_Vlow0 = C_kappa/V_den, acting on the deflection rate rather than on
the slip velocity, so that it leaves every steady state unchanged (kappa' = kappa there). At
standstill (W = 1) the tyre answers the kinematic slip, the project's steady-state low-speed
behaviour (a stiff damper C_kappa V_sx/V_den, which stops a vehicle without creep or chatter);
above V_low (W = 0) it is the pure first-order lag (1). V_low defaults to 1 m/s, the VXLOW of
the MF 6.1/6.2 sample files (tyre/data).

What a vehicle model adds per wheel i (fl, fr, rl, rr): states ``kappa_lag_i``,
``alpha_lag_i_rad`` (:data:`LAG_STATES`; at an equilibrium the kinematic slips); in its rhs, with
the wheel's kappa, alpha, V_den (vehicle.model.wheel_slips), V_x and load Fz:

    sigma_kappa, sigma_alpha = tyre.relaxation_lengths(fz, bk)
    d_kappa_lag, d_alpha_lag = relaxation.slip_rates(kappa, alpha, kappa_lag, alpha_lag, v_den,
                                                     sigma_kappa, sigma_alpha, bk)
    kappa_t, alpha_t = relaxation.tyre_slips(kappa, alpha, kappa_lag, alpha_lag, vx_wheel, bk=bk)
    fx, fy, mz = tyre.forces_unchecked(kappa_t, alpha_t, fz, gamma, bk)

(:func:`lag_rates` does the first two lines.) Every function takes floats (math), numpy arrays
(broadcasting) and CasADi expressions.

**In the vehicle models** (``vehicle.two_track(p, relaxation="on")``, ``vehicle.single_track(p,
relaxation="on")``; default "off"): :class:`WheelLags` does the above for the four wheels of one
evaluation, W taken at each wheel's forward speed in its commanded frame. The two-track lags its
wheels' kinematic slips (wheel spin states); the single-track, which has no wheel spin, lags the
slip ratio that gives the commanded force (so its longitudinal force follows the command by
sigma_kappa/V) and each tyre's slip angle. The compliance steer (vehicle.chassis.SteerLoop) sees
the tyre move with a wheel's steer by W only. Every path follows from the one rhs: solve_ivp,
the batch integrator (its jacobian estimate: -V_den/sigma on each lag's diagonal, the tyre's
slip channel split into W on the kinematic slip and 1 - W on the lag), CasADi, the compiled C,
the linearisation, and the steady state (vehicle.steady_state: the lags are dynamic states, at
equilibrium equal to the kinematic slips, so the steady state is the one without relaxation).
The outputs ``slip_ratio_*``/``slip_angle_*`` are then the tyre's slips (those the forces
follow), ``slip_ratio_kinematic_*``/``slip_angle_kinematic_*_rad`` the kinematic ones.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from tyre import backend as _backend
from tyre.typing import ArrayLike, Backend

from vehicle.errors import VehicleError

LOW_SPEED_M_S = 1.0                 # V_low: MF-Tyre's VXLOW of the MF 6.1/6.2 sample files
RELAXATION_LENGTH_FLOOR_M = 0.02    # sigma below this counts as this (lifted wheels only)

MODELS = ("off", "on")              # the vehicle models' option ``relaxation``
CORNERS = ("fl", "fr", "rl", "rr")
KAPPA_LAG_STATES = tuple(f"kappa_lag_{c}" for c in CORNERS)        # kappa' of each wheel [1]
ALPHA_LAG_STATES = tuple(f"alpha_lag_{c}_rad" for c in CORNERS)    # alpha' of each wheel [rad]
LAG_STATES = KAPPA_LAG_STATES + ALPHA_LAG_STATES


def slip_rates(kappa: ArrayLike, alpha: ArrayLike, kappa_lag: ArrayLike, alpha_lag: ArrayLike,
               v_den: ArrayLike, sigma_kappa_m: ArrayLike, sigma_alpha_m: ArrayLike,
               bk: Backend | None = None,
               floor_m: float = RELAXATION_LENGTH_FLOOR_M) -> tuple[ArrayLike, ArrayLike]:
    """(d kappa'/dt [1/s], d alpha'/dt [rad/s]) of eq. (1): (kappa - kappa') V_den / sigma_kappa
    and (alpha - alpha') V_den / sigma_alpha, each sigma [m] floored at ``floor_m``; ``v_den``
    [m/s] is the wheel's low-speed divisor (> 0, vehicle.model.wheel_slips)."""
    bk = bk or _backend.select(kappa, alpha, kappa_lag, alpha_lag, v_den, sigma_kappa_m,
                               sigma_alpha_m)
    rate_kappa, rate_alpha = lag_rate_constants(v_den, sigma_kappa_m, sigma_alpha_m, bk, floor_m)
    return lag_derivatives(kappa, alpha, kappa_lag, alpha_lag, rate_kappa, rate_alpha)


def lag_derivatives(kappa: ArrayLike, alpha: ArrayLike, kappa_lag: ArrayLike,
                    alpha_lag: ArrayLike, rate_kappa: ArrayLike, rate_alpha: ArrayLike
                    ) -> tuple[ArrayLike, ArrayLike]:
    """(d kappa'/dt, d alpha'/dt) of eq. (1) with its rate constants V_den / sigma [1/s]
    (:func:`lag_rate_constants`): (kappa - kappa') rate_kappa, (alpha - alpha') rate_alpha."""
    return (kappa - kappa_lag) * rate_kappa, (alpha - alpha_lag) * rate_alpha


def lag_rate_constants(v_den: ArrayLike, sigma_kappa_m: ArrayLike, sigma_alpha_m: ArrayLike,
                       bk: Backend, floor_m: float = RELAXATION_LENGTH_FLOOR_M
                       ) -> tuple[ArrayLike, ArrayLike]:
    """(V_den / sigma_kappa, V_den / sigma_alpha) [1/s]: the rate constants of eq. (1), each
    sigma [m] floored at ``floor_m``."""
    return v_den / bk.fmax(sigma_kappa_m, floor_m), v_den / bk.fmax(sigma_alpha_m, floor_m)


def lag_rates(tyre, fz: ArrayLike, kappa: ArrayLike, alpha: ArrayLike, kappa_lag: ArrayLike,
              alpha_lag: ArrayLike, v_den: ArrayLike,
              bk: Backend | None = None) -> tuple[ArrayLike, ArrayLike]:
    """:func:`slip_rates` with the relaxation lengths of ``tyre`` (a :class:`tyre.Tyre`) at the
    wheel load ``fz`` [N]."""
    bk = bk or _backend.select(fz, kappa, alpha, kappa_lag, alpha_lag, v_den)
    sigma_kappa, sigma_alpha = tyre.relaxation_lengths(fz, bk)
    return slip_rates(kappa, alpha, kappa_lag, alpha_lag, v_den, sigma_kappa, sigma_alpha, bk)


def low_speed_weight(vx: ArrayLike, low_speed_m_s: float = LOW_SPEED_M_S,
                     bk: Backend | None = None) -> ArrayLike:
    """W = (1 + cos(pi V_x / V_low))/2 for |V_x| < V_low, 0 above: 1 at standstill, C1 at V_low
    (the MF-Tyre low-speed weight; module docstring)."""
    bk = bk or _backend.select(vx, low_speed_m_s)
    blend = 0.5 * (1.0 + bk.cos((math.pi / low_speed_m_s) * vx))
    return bk.where(bk.abs(vx) < low_speed_m_s, blend, 0.0)


def tyre_slips(kappa: ArrayLike, alpha: ArrayLike, kappa_lag: ArrayLike, alpha_lag: ArrayLike,
               vx: ArrayLike, low_speed_m_s: float = LOW_SPEED_M_S,
               bk: Backend | None = None) -> tuple[ArrayLike, ArrayLike]:
    """(kappa_tyre, alpha_tyre) of eq. (2): the slips at which to evaluate the steady-state tyre,
    the lagged ones with the low-speed damping (``vx`` [m/s] the wheel's forward speed)."""
    bk = bk or _backend.select(kappa, alpha, kappa_lag, alpha_lag, vx)
    return weighted_slips(kappa, alpha, kappa_lag, alpha_lag,
                          low_speed_weight(vx, low_speed_m_s, bk))


def weighted_slips(kappa: ArrayLike, alpha: ArrayLike, kappa_lag: ArrayLike,
                   alpha_lag: ArrayLike, weight: ArrayLike) -> tuple[ArrayLike, ArrayLike]:
    """(kappa_tyre, alpha_tyre) of eq. (2) with the low-speed weight W given
    (:func:`low_speed_weight`): kappa' + W (kappa - kappa'), alpha' + W (alpha - alpha')."""
    return kappa_lag + weight * (kappa - kappa_lag), alpha_lag + weight * (alpha - alpha_lag)


def phase_lag_rad(frequency_hz: ArrayLike, speed_m_s: ArrayLike, sigma_m: ArrayLike,
                  bk: Backend | None = None) -> ArrayLike:
    """atan(2 pi f sigma / V) [rad]: the phase by which eq. (1) at speed V delays a slip of
    frequency f (the closed form of its transfer function 1/(1 + s sigma/V))."""
    bk = bk or _backend.select(frequency_hz, speed_m_s, sigma_m)
    return bk.atan(2.0 * math.pi * frequency_hz * sigma_m / speed_m_s)


# ------------------------------------------------------------------ in a vehicle model

def check_model(relaxation: object) -> str:
    """The ``relaxation`` option of a vehicle model: "off" (the tyres follow the kinematic slip
    at once) or "on" (the lag states of :class:`WheelLags`); VehicleError otherwise."""
    if not isinstance(relaxation, str) or relaxation not in MODELS:
        raise VehicleError(f"relaxation = {relaxation!r}; expected one of {MODELS}")
    return relaxation


def with_lag_states(dynamic_names: tuple[str, ...], path_names: tuple[str, ...],
                    relaxation: str) -> tuple[str, ...]:
    """A model's state names: its dynamic states, the lag states when relaxation is "on",
    then the path states."""
    lags = LAG_STATES if relaxation == "on" else ()
    return tuple(dynamic_names) + lags + tuple(path_names)


class WheelLags:
    """The transient tyre of one evaluation of a vehicle model's four wheels fl, fr, rl, rr.

    states: the model's state Layout; xs: the state list; forward_speeds: each wheel's forward
    speed [m/s] in its commanded frame (the low-speed weight's argument, eq. 2). The lagged
    slips ``kappa``, ``alpha`` (lists of 4) are read from the states; :meth:`tyre_slips` gives
    the slips at which to evaluate the tyres, :meth:`rates` the lag states' derivatives (eq. 1)
    and :meth:`jacobian_entries` their part of the batch integrator's estimate. The compliance
    loop (vehicle.chassis.SteerLoop) reads ``alpha`` and ``weights``: the tyre's slip angle moves
    with a wheel's steer only by the weight W (d alpha_tyre / d alpha = W)."""

    def __init__(self, states, xs: Sequence, forward_speeds: Sequence, bk: Backend,
                 low_speed_m_s: float = LOW_SPEED_M_S):
        self.states, self.bk = states, bk
        self.kappa = states.select(xs, *KAPPA_LAG_STATES)
        self.alpha = states.select(xs, *ALPHA_LAG_STATES)
        self.weights = [low_speed_weight(v, low_speed_m_s, bk) for v in forward_speeds]
        self.rate_kappa: list = []      # V_den / sigma of each wheel (set by rates())
        self.rate_alpha: list = []

    def tyre_slips(self, kappas: Sequence, alphas: Sequence) -> tuple[list, list]:
        """(kappa_tyre (4), alpha_tyre (4)) of eq. (2) for the wheels' kinematic slips."""
        slips = [weighted_slips(kappas[i], alphas[i], self.kappa[i], self.alpha[i],
                                self.weights[i]) for i in range(4)]
        return [s[0] for s in slips], [s[1] for s in slips]

    def rates(self, tyres: Sequence, loads: Sequence, kappas: Sequence, alphas: Sequence,
              v_dens: Sequence) -> dict:
        """{lag state: derivative} of eq. (1): tyres (4) the wheels' tyre.Tyre, loads [N] (a
        lifted wheel's at 0 N), kappas, alphas [rad] the kinematic slips, v_dens [m/s] the
        low-speed divisors (vehicle.model.wheel_slips)."""
        bk = self.bk
        out: dict = {}
        self.rate_kappa, self.rate_alpha = [], []
        for i in range(4):
            sigma_kappa, sigma_alpha = tyres[i].relaxation_lengths(bk.fmax(loads[i], 0.0), bk)
            rate_kappa, rate_alpha = lag_rate_constants(v_dens[i], sigma_kappa, sigma_alpha, bk)
            self.rate_kappa.append(rate_kappa)
            self.rate_alpha.append(rate_alpha)
            out[KAPPA_LAG_STATES[i]], out[ALPHA_LAG_STATES[i]] = lag_derivatives(
                kappas[i], alphas[i], self.kappa[i], self.alpha[i], rate_kappa, rate_alpha)
        return out

    def jacobian_entries(self, kappa_gradients: list | None = None) -> list:
        """The lag rows of the batch integrator's sparse jacobian estimate (after :meth:`rates`):
        -V_den/sigma on each lag's diagonal and, per wheel with ``kappa_gradients[i]`` (pairs
        (column, d kappa_i / d state)), the kinematic slip's pull V_den/sigma d kappa_i/dx."""
        s = self.states
        entries = []
        for i in range(4):
            row_kappa, row_alpha = s.index(KAPPA_LAG_STATES[i]), s.index(ALPHA_LAG_STATES[i])
            entries.append((row_kappa, row_kappa, -self.rate_kappa[i]))
            entries.append((row_alpha, row_alpha, -self.rate_alpha[i]))
            if kappa_gradients is not None:
                entries.extend((row_kappa, col, self.rate_kappa[i] * g)
                               for col, g in kappa_gradients[i])
        return entries

    def outputs(self, kappas: Sequence, alphas: Sequence) -> dict:
        """The kinematic slips as named outputs (the models' ``slip_ratio_*``/``slip_angle_*``
        are the tyre's slips, those its forces follow)."""
        out = {}
        for i, corner in enumerate(CORNERS):
            out[f"slip_ratio_kinematic_{corner}"] = kappas[i]
            out[f"slip_angle_kinematic_{corner}_rad"] = alphas[i]
        return out
