"""Why a beam has no range, as REP 117 ("Informational Distance Measurements") tells them apart.

A scan's beam is a measurement (``RETURN``), or nothing within ``range_max`` (``NO_RETURN``,
published ``+inf``), or an object closer than ``range_min`` (``TOO_CLOSE``, ``-inf``), or an
erroneous, invalid or missing measurement (``INVALID``, NaN): a beam a laser filter removes
(the robot's own mast), one a fault drops or loses, one no beam of a recorded scan points at.
The run file stores every beam without a measurement as ``r_inf`` in ``ranges`` (what the
paper's pipeline and every feature read) and its reason in ``range_code``.
"""

from __future__ import annotations

import numpy as np

RETURN, NO_RETURN, TOO_CLOSE, INVALID = 0, 1, 2, 3
PUBLISHED = np.array([np.nan, np.inf, -np.inf, np.nan], np.float32)  # per code; RETURN: the range


def after_faults(before: np.ndarray, ranges: np.ndarray, r_inf: float) -> np.ndarray:
    """Codes (uint8) of a scan the faults have acted on: a beam a fault set to r_inf lost its
    measurement (INVALID); the others keep the sensor's code."""
    lost = (ranges >= r_inf) & (before == RETURN)
    return np.where(lost, INVALID, np.where(ranges >= r_inf, before, RETURN)).astype(np.uint8)


def published(ranges: np.ndarray, codes: np.ndarray) -> np.ndarray:
    """The ranges a LaserScan carries: measurements as they are, the rest as REP 117 says."""
    return np.where(codes == RETURN, ranges, PUBLISHED[codes]).astype(np.float32)


def read(values: np.ndarray, range_min: float, range_max: float) -> np.ndarray:
    """Codes of a LaserScan's ranges: +inf, -inf and NaN as REP 117 means them; a finite
    value below range_min too close, beyond range_max nothing in range."""
    v = np.asarray(values, np.float32)
    code = np.full(v.shape, RETURN, np.uint8)
    code[np.isnan(v)] = INVALID
    code[(v == np.inf) | (v > range_max)] = NO_RETURN
    code[(v == -np.inf) | (v < range_min)] = TOO_CLOSE
    return code
