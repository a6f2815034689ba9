"""How two marches of the same run are compared in the tests of the compiled marches."""

import numpy as np


def difference_over_response(first, second, reference) -> float:
    """max |first - second| over max |second - q_0| per coordinate, the largest over the coordinates that move."""
    response = np.max(np.abs(second - reference), axis=0)
    moving = response > 1e-9 * np.max(response)
    return float(np.max(np.max(np.abs(first - second), axis=0)[moving] / response[moving]))
