"""Active and semi-active secondary suspensions: the model as a state-space system, the
track as a stochastic input, skyhook control and LQG design (``docs/control.md``).

* :func:`statespace`: the vehicle as ``x' = A x + B w``, ``y = C x + D w`` with the axle
  inputs (and actuator forces), :meth:`StateSpace.to_control` for python-control and
  :meth:`StateSpace.save` for MATLAB (``.mat``), numpy (``.npz``) or JSON.
* :mod:`.track`: the track at a speed as white noise through a shaping filter fitted to
  its PSD (:func:`fit_shaping_filter`) and Padé approximants of the axle delays
  (:func:`track_model`), with the error they bring into the RMS (:func:`pade_error`).
* Skyhook and groundhook dampers are linear suspension elements of the vehicle
  (:class:`railride.model.Skyhook`; the vehicle file's ``[secondary]
  skyhook_ns_per_m``, ``groundhook_ns_per_m``).
* :func:`clipped_skyhook`: the semi-active clipped skyhook damper in the time domain, and
  :func:`dt_convergence`, its check in the time step.
* :func:`lqg_design`: an LQG (H2) controller of full-active secondary actuators, designed
  on the rational track model and evaluated with the exact model (:func:`evaluate` for a
  passive vehicle, :func:`closed_loop_simulation` in the time domain).
"""

from .lqg import (
    ActiveResponse,
    ClosedLoopSimulation,
    LqgDesign,
    closed_loop_simulation,
    evaluate,
    lqg_design,
    weighting_statespace,
    without_secondary_damper,
)
from .semiactive import DtConvergence, SemiActiveResult, clipped_skyhook, dt_convergence
from .statespace import OUTPUT_KINDS, RateFreeForm, StateSpace, statespace
from .track import (
    PadeError,
    ShapingFilter,
    TrackModel,
    fit_shaping_filter,
    pade,
    pade_error,
    track_model,
)

__all__ = [
    "OUTPUT_KINDS",
    "ActiveResponse",
    "ClosedLoopSimulation",
    "DtConvergence",
    "LqgDesign",
    "PadeError",
    "RateFreeForm",
    "SemiActiveResult",
    "ShapingFilter",
    "StateSpace",
    "TrackModel",
    "clipped_skyhook",
    "closed_loop_simulation",
    "dt_convergence",
    "evaluate",
    "fit_shaping_filter",
    "lqg_design",
    "pade",
    "pade_error",
    "statespace",
    "track_model",
    "weighting_statespace",
    "without_secondary_damper",
]
