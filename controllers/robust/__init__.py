"""The robust bounds model: problem (12) against bounded acceleration and state errors
(:class:`core.ErrorBounds`), and the error of a held torque on a robot model.

* :mod:`controllers.robust.providers`: the raw bounds of its methods, the robust bounds and
  Algorithm 3 tightened by the error, and the errors a joint's robust kernel admits;
* :mod:`controllers.robust.torque_drift`: the drift of the joint acceleration while a torque
  is held over a step, the error ``E`` of the torque-controlled scenario (Fig. 5);
* :mod:`controllers.robust.drift_search`: the adversarial search that estimates the drift's
  second-order remainder.
"""
