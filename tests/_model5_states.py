"""Static states of the left wheel for the Model 5 tests, placed on the LMA/CHN60 tables.

Each state is (y m, roll rad, depth below first touch m): the wheelset laterally at y with that
roll, lowered by ``depth`` from where the wheel first touches its rail
(kernels.wheelset_statics.touch_height).
"""

import numpy as np

from kernels import wheelset_statics
from kernels.contact_tables import S, zero_states


def placed_states(tables, states: dict) -> np.ndarray:
    """The state rows (kernels.contact_tables.STATE_FIELDS) of ``states`` on ``tables``."""
    rows = []
    for y, roll, depth in states.values():
        st = zero_states(1)[0]
        st[S["y"]], st[S["roll"]] = y, roll
        st[S["z"]] = wheelset_statics.touch_height(tables, y, roll)[0] - depth
        rows.append(st)
    return np.array(rows)
