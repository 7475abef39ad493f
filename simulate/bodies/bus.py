"""The fixed-point bus between a controller and its drives, as the authors' robot had it.

Two conversions meet on that bus, and they do not use the same scale:

* the drive (simulator side) turns an angle into ``round(angle / 2π · counts_per_turn)``
  counts and a received count back into ``count · 2π / counts_per_turn``;
* the host (controller side) maps counts linearly between ``client_range`` and ``host_range``
  both ways, clipping to ``client_range`` and rounding when it sends.

With Hector's ranges (counts −8192..8191 onto −π..π) the host reads every angle about half a
count high, and a command is in effect rounded down to a whole count (a zero command becomes
one count negative). docs/body.md ("Bus encoding") says why this matters for curve walking.
"""

from __future__ import annotations

import numpy as np

from simulate.bodies.description import BusEncoding

__all__ = ["Bus"]


def _round_half_away(x: np.ndarray) -> np.ndarray:
    """C's ``round``: halves go away from zero (numpy rounds them to even)."""
    return np.sign(x) * np.floor(np.abs(x) + 0.5)


class Bus:
    """Encode what the controller reads and sends as the robot's fixed-point bus does (:class:`BusEncoding` data).

    Angles are rounded to the drives' counts per turn and mapped from the client's integer range
    to the host's; commands the other way.

    Parameters
    ----------
    spec : BusEncoding

    Examples
    --------
    >>> import numpy as np
    >>> from simulate.bodies.description import load_body_description
    >>> bus = Bus(load_body_description().bus_encoding)
    >>> bus.read(np.array([0.1234567])).round(6)
    array([0.123685])
    """

    def __init__(self, spec: BusEncoding) -> None:
        self._drive_scale = spec.counts_per_turn / (2.0 * np.pi)
        self._client = tuple(float(c) for c in spec.client_range)
        self._host = tuple(float(h) for h in spec.host_range)
        (c_low, c_high), (h_low, h_high) = self._client, self._host
        self._host_per_count = (h_high - h_low) / (c_high - c_low)

    def read(self, angles: np.ndarray) -> np.ndarray:
        """Angles (rad) as the host receives them: drive counts, mapped onto the host range."""
        counts = _round_half_away(np.asarray(angles, dtype=float) * self._drive_scale)
        return self._host[0] + (counts - self._client[0]) * self._host_per_count

    def send(self, commands: np.ndarray) -> np.ndarray:
        """Commands (rad/s) as the drive receives them: host counts, clipped, back in drive units."""
        counts = self._client[0] + (np.asarray(commands, dtype=float) - self._host[0]) / self._host_per_count
        counts = _round_half_away(np.clip(counts, *self._client))
        return counts / self._drive_scale
