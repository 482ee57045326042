"""Active and semi-active secondary suspensions: the model as a state-space system, the
track as a stochastic input, skyhook control and LQG design (``docs/control.md``).

* :func:`statespace`: the vehicle as ``x' = A x + B w``, ``y = C x + D w`` with the axle
  inputs (and actuator forces), :meth:`StateSpace.to_control` for python-control and
  :meth:`StateSpace.save` for MATLAB (``.mat``), numpy (``.npz``) or JSON.
"""

from .statespace import OUTPUT_KINDS, RateFreeForm, StateSpace, statespace

__all__ = ["OUTPUT_KINDS", "RateFreeForm", "StateSpace", "statespace"]
