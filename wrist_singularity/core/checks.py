"""
Checks of the arguments of the core's public API: a ``ValueError`` that names the argument.

The nodes validate their parameters and messages before they reach the core;
a library user of the core gets the same refusals here, instead of a NaN, a
division by zero or a motion in the wrong sense.
"""

import math
from typing import Sequence

from wrist_singularity.core.geometry import all_finite


def finite_values(name: str, values: Sequence[float]) -> None:
    """
    Refuse a vector with a NaN or an infinity in it.

    :param name: the argument's name, for the message
    :param values: the numbers
    :raises ValueError: naming the argument and its first non-finite value
    """
    if not all_finite(values):
        bad = next(value for value in values if not math.isfinite(value))
        raise ValueError(f'{name} must be finite, got {bad} in {list(values)[:8]}')


def positive_number(name: str, value: float) -> None:
    """
    Refuse a number that is not finite and above zero.

    :param name: the argument's name, for the message
    :param value: the number
    :raises ValueError: naming the argument and its value
    """
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
        raise ValueError(f'{name} must be a finite number above 0, got {value!r}')


def non_negative_number(name: str, value: float) -> None:
    """
    Refuse a number that is not finite and at least zero.

    :param name: the argument's name, for the message
    :param value: the number
    :raises ValueError: naming the argument and its value
    """
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0):
        raise ValueError(f'{name} must be a finite number of at least 0, got {value!r}')
