"""The status vocabulary of an oracle solve, shared by the oracles, the store and the report.

``ok``: solved, the bounds are values; ``infeasible``: the oracle proved that no admissible
acceleration exists (a state outside the kernel it sees). Any other status is a failure,
described in words.
"""

#: Status of a successful solve; anything else is a failure description.
OK = "ok"
#: The oracle found no admissible acceleration.
INFEASIBLE = "infeasible"
