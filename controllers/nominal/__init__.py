"""The nominal bounds model: the joint state ``(q, dq)`` known exactly, the commanded
acceleration applied exactly over the step.

* :mod:`controllers.nominal.providers`: the raw bounds of its methods, Algorithm 3 (with
  and without the settling layer) and the heuristics it replaces.
"""
