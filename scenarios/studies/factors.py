"""Hypothetical tyres and vehicle models of a study: swept names -> tyre variants -> a model.

A study names a tyre quantity ``front.Q``, ``rear.Q`` or ``tyres.Q`` (both axles) with a factor
(1 = the tyre as loaded), Q one of the tyre's ``variant_quantities()``; :func:`axle_factors`
sorts them by axle and :func:`apply_factors` builds the variant through the tyre's own
``variant(**factors)`` (numpy arrays: a batch of tyres; CasADi symbols: exact sensitivities), so
the tyre library holds the one definition of every quantity. :func:`build_model` makes the
vehicle model of a kind. The sweep, the sensitivities and the linear analysis share these.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from scenarios.errors import ScenarioError

if TYPE_CHECKING:
    from tyre import Tyre

__all__ = ["TYRE_TARGETS", "MODELS", "apply_factors", "axle_factors", "with_factors",
           "build_model", "model_with_factors"]

TYRE_TARGETS = ("front", "rear", "tyres")
MODELS = ("single_track", "single_track_linear", "two_track")


def apply_factors(t: Tyre, factors: dict) -> Tyre:
    """Tyre t with each of its typifying quantities multiplied by its factor (a float, a numpy
    array (M,) for a batch of tyres or a CasADi symbol): ``t.variant(**factors)``. A quantity
    the tyre does not support raises tyre.TyreError naming it and listing those it does."""
    return t.variant(**factors) if factors else t


def axle_factors(inputs: dict) -> tuple[dict, dict]:
    """(front, rear) tyre factors from swept inputs (``tyres.Q`` applies to both axles); names
    of other targets (``vehicle.FIELD``) are left out."""
    front, rear = {}, {}
    for name, values in inputs.items():
        target, _, quantity = name.partition(".")
        if target in ("front", "tyres"):
            front[quantity] = values
        if target in ("rear", "tyres"):
            rear[quantity] = values
    return front, rear


def with_factors(p, factors: dict | None):
    """Vehicle parameters p with the tyre factors (swept names -> factor) applied."""
    if not factors:
        return p
    front, rear = axle_factors(factors)
    return p.with_tyres(front=apply_factors(p.tyre_front, front),
                        rear=apply_factors(p.tyre_rear, rear))


def build_model(p, model: str):
    """The vehicle model of kind ``model`` (one of MODELS) on parameters p."""
    import vehicle
    if model == "single_track":
        return vehicle.single_track(p)
    if model == "single_track_linear":
        return vehicle.single_track(p, linear=True)
    if model == "two_track":
        return vehicle.two_track(p)
    raise ScenarioError(f"model = {model!r}; expected one of {', '.join(MODELS)}")


def model_with_factors(p, model: str, factors: dict | None = None, linear: bool = False):
    """The model of p with tyre factors applied (swept names -> factor); ``linear`` chooses the
    linear single-track (the only linear variant)."""
    if model not in ("single_track", "two_track"):
        raise ScenarioError(f"model = {model!r}; expected single_track or two_track")
    if linear and model != "single_track":
        raise ScenarioError("a linear variant exists for the single_track model only")
    return build_model(with_factors(p, factors), "single_track_linear" if linear else model)
