"""Small checks shared by every constructor and public function.

Each check names the field, the value and what is allowed, so that the message alone tells
the user what to change.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable

import numpy as np

from .errors import ParameterError


def _fmt(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return repr(value)


def close_matches(name: str, candidates: Iterable[str]) -> str:
    """A ' (did you mean ...?)' hint, or an empty string when nothing is close."""
    hits = difflib.get_close_matches(str(name), [str(c) for c in candidates], n=3, cutoff=0.6)
    return f" (did you mean {', '.join(repr(h) for h in hits)}?)" if hits else ""


def check_real(field: str, value, *, lower=None, upper=None, lower_open=True,
               upper_open=True, error=ParameterError) -> float:
    """Return ``value`` as a finite float inside the given interval or raise ``error``.

    The interval is open at an end when ``*_open`` is true. The message reads
    ``"<field> = <value>: allowed range (lower, upper)"``.
    """
    allowed = (f"{'(' if lower_open or lower is None else '['}"
               f"{'-inf' if lower is None else _fmt(lower)}, "
               f"{'inf' if upper is None else _fmt(upper)}"
               f"{')' if upper_open or upper is None else ']'}")
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise error(f"{field} = {_fmt(value)}: expected a number in {allowed}")
    x = float(value)
    if not math.isfinite(x):
        raise error(f"{field} = {_fmt(value)}: expected a finite number in {allowed}")
    bad_low = lower is not None and (x <= lower if lower_open else x < lower)
    bad_high = upper is not None and (x >= upper if upper_open else x > upper)
    if bad_low or bad_high:
        raise error(f"{field} = {_fmt(x)}: allowed range {allowed}")
    return x


def check_positive(field: str, value, error=ParameterError) -> float:
    """A strictly positive finite number."""
    return check_real(field, value, lower=0.0, error=error)


def check_choice(field: str, value, allowed: Iterable, error=ParameterError):
    """One of a closed vocabulary; the message lists the allowed values and a close match."""
    allowed = tuple(allowed)
    if value not in allowed:
        hint = close_matches(value, allowed) if isinstance(value, str) else ""
        raise error(f"{field} = {_fmt(value)}: allowed {', '.join(_fmt(a) for a in allowed)}{hint}")
    return value


def positive_array(field: str, value, allow_inf: bool = False) -> np.ndarray:
    """A float array with every entry > 0 and finite (``allow_inf``: +inf allowed too)."""
    arr = np.asarray(value, dtype=float)
    if arr.size == 0:
        return arr
    ok = (arr > 0) & (np.isfinite(arr) | (allow_inf & (arr == np.inf)))
    if not np.all(ok):
        bad = arr[~ok].ravel()[0]
        allowed = "> 0 (inf for a flat wall)" if allow_inf else "finite and > 0"
        raise ParameterError(f"{field} = {_fmt(float(bad))}: every entry must be {allowed}")
    return arr
