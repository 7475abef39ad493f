"""The legs of a run and how they relate: read from the run's manifest, never assumed.

The runner records each leg's side and segment (from the body description) and the
motor-neuron channel names (from the circuit's recordings). Everything the metrics need, the
ipsilateral chains, contralateral pairs, the diagonal pairs of the two tetrapod versions and the
tripod triplets, is derived here from those facts, so a body with other leg names or another
number of segments is analysed without a table to edit.

Assumed but not checked: every side has a leg in every segment it shares with the others, and
``segments`` lists the segments from the front (anterior) to the back.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

__all__ = ["Topology", "TopologyError"]

LegGroup = tuple[str, ...]


class TopologyError(ValueError):
    """The manifest's topology is missing or inconsistent (a leg without a side, an unknown segment, ...).

    Examples
    --------
    >>> data = {"legs": ["FL"], "side": {"FL": "top"}, "segment": {"FL": "front"}, "sides": ["left", "right"],
    ...         "segments": ["front"]}
    >>> try:
    ...     Topology.from_json(data)
    ... except TopologyError as exc:
    ...     print(exc)
    leg 'FL': side 'top' / segment 'front' not among sides ('left', 'right') / segments ('front',)
    """


@dataclass(frozen=True)
class Topology:
    """Leg layout of a run.

    Attributes
    ----------
    legs : the legs in trace order (axis 1 of the per-leg arrays).
    side, segment : each leg's side and segment.
    sides : the side names in the order plots list them (top first).
    segments : segment names from front to back.
    mn_channels : names of the motor-neuron channels, axis 2 of ``mn``.
    joint_names : names of the joints, axis 2 of ``joint_pos`` and ``motor_pos``.
    plot_order_legs : the legs top to bottom in footfall plots, as the body description lists them
        (empty: side by side, front to back).
    """

    legs: tuple[str, ...]
    side: Mapping[str, str]
    segment: Mapping[str, str]
    sides: tuple[str, ...]
    segments: tuple[str, ...]
    mn_channels: tuple[str, ...] = ()
    plot_order_legs: tuple[str, ...] = ()
    joint_names: tuple[str, ...] = ()

    @classmethod
    def from_json(cls, data: Any) -> Topology:
        """Read the ``topology`` entry of a manifest (see :meth:`to_json`)."""
        if not isinstance(data, Mapping):
            raise TopologyError("the manifest has no 'topology' (leg sides, segments and channel names); "
                                "the run was written by an older nwn: run it again")
        try:
            legs = tuple(str(leg) for leg in data["legs"])
            side = {str(k): str(v) for k, v in data["side"].items()}
            segment = {str(k): str(v) for k, v in data["segment"].items()}
            topology = cls(legs, side, segment, tuple(map(str, data["sides"])), tuple(map(str, data["segments"])),
                           tuple(str(c) for c in data.get("mn_channels") or ()),
                           tuple(str(leg) for leg in data.get("plot_order") or ()),
                           tuple(str(j) for j in data.get("joint_names") or ()))
        except (KeyError, TypeError, AttributeError) as exc:
            raise TopologyError(f"malformed manifest topology ({type(exc).__name__}: {exc})") from None
        topology.check()
        return topology

    def check(self) -> None:
        """Every leg has a known side and segment."""
        for leg in self.legs:
            if self.side.get(leg) not in self.sides or self.segment.get(leg) not in self.segments:
                raise TopologyError(f"leg {leg!r}: side {self.side.get(leg)!r} / segment {self.segment.get(leg)!r} "
                                    f"not among sides {self.sides} / segments {self.segments}")

    def to_json(self) -> dict[str, Any]:
        """The facts plus the derived relations, for the manifest (readers need only the facts)."""
        return {
            "legs": list(self.legs), "side": dict(self.side), "segment": dict(self.segment),
            "sides": list(self.sides), "segments": list(self.segments), "mn_channels": list(self.mn_channels),
            "joint_names": list(self.joint_names), "plot_order": self.plot_order(),
            "relations": {
                "ipsilateral": [list(p) for p in self.ipsilateral_pairs()],
                "contralateral": [list(p) for p in self.contralateral_pairs()],
                "diagonal_pairs": {s: [list(p) for p in pairs] for s, pairs in self.diagonal_pairs().items()},
            },
        }

    def leg_at(self, side: str, segment: str) -> str | None:
        """The leg on ``side`` in ``segment``, if the run has one."""
        return next((leg for leg in self.legs if self.side[leg] == side and self.segment[leg] == segment), None)

    def chain(self, side: str) -> LegGroup:
        """The legs of one side from front to back."""
        return tuple(leg for seg in self.segments if (leg := self.leg_at(side, seg)) is not None)

    def ipsilateral_pairs(self) -> list[tuple[str, str]]:
        """(anterior, posterior) neighbours on each side."""
        return [(a, b) for s in self.sides for a, b in zip(self.chain(s), self.chain(s)[1:])]

    def contralateral_pairs(self) -> list[tuple[str, str]]:
        """(leg on the first side, leg on the second side) per segment, front to back."""
        if len(self.sides) < 2:
            return []
        first, second = self.sides[0], self.sides[1]
        return [(a, b) for seg in self.segments
                if (a := self.leg_at(first, seg)) is not None and (b := self.leg_at(second, seg)) is not None]

    def contralateral(self, leg: str) -> str | None:
        """The leg of the same segment on the other side."""
        for a, b in self.contralateral_pairs():
            if leg in (a, b):
                return b if leg == a else a
        return None

    def diagonal_pairs(self) -> dict[str, list[tuple[str, str]]]:
        """Per side: each leg with the contralateral partner of its anterior neighbour.

        These are the neighbouring diagonal pairs that swing together in a tetrapod; the pairs
        whose posterior leg is on side S form one mirror-image version of it (Schilling & Cruse
        2020, Fig 4B and Discussion).
        """
        out: dict[str, list[tuple[str, str]]] = {}
        for s in self.sides:
            chain = self.chain(s)
            out[s] = [(post, partner) for ant, post in zip(chain, chain[1:])
                      if (partner := self.contralateral(ant)) is not None]
        return out

    def tetrapod_versions(self) -> dict[str, tuple[tuple[LegGroup, ...], LegGroup]]:
        """Per mirror version (keyed by the side of its posterior legs): its diagonal pairs and the
        outer pair, the front and hind leg no pair of the version holds."""
        versions = {}
        for side, pairs in self.diagonal_pairs().items():
            used = {leg for pair in pairs for leg in pair}
            versions[side] = (tuple(pairs), tuple(leg for leg in self.legs if leg not in used))
        return versions

    def tripod_triplets(self) -> list[LegGroup]:
        """Alternating legs: for each side's front leg, the legs at alternating sides down the body."""
        if len(self.sides) != 2:
            return []
        triplets = []
        for start in self.sides:
            other = self.sides[1] if start == self.sides[0] else self.sides[0]
            group = [self.leg_at(start if i % 2 == 0 else other, seg) for i, seg in enumerate(self.segments)]
            if all(g is not None for g in group):
                triplets.append(tuple(group))
        return triplets

    def hind_front(self) -> dict[str, tuple[str, str]]:
        """(hind, front) leg per side, for the 3L1 lag."""
        return {s: (chain[-1], chain[0]) for s in self.sides if len(chain := self.chain(s)) >= 2}

    def plot_order(self) -> list[str]:
        """Legs top to bottom in footfall plots: the recorded order, else side by side, front to back."""
        recorded = [leg for leg in self.plot_order_legs if leg in self.legs]
        if recorded:
            return recorded + [leg for leg in self.legs if leg not in recorded]
        return [leg for s in self.sides for leg in self.chain(s)]
