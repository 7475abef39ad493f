"""Fill colours of units, after Fig. 2 of the neuroWalknet paper.

Swing/sensory green, stance blue, output red, rules brown, rule 5 ochre, motivation grey,
central units white, rule P light yellow, SRP pink. A unit's own ``colour`` wins; otherwise
the colour is inferred from its ``group`` name. Diagrams and the explorer page both use these.
"""

from __future__ import annotations

import re

__all__ = ["PALETTE", "group_colour", "node_colour"]

PALETTE = {
    "green": "#7ccf7c",
    "blue": "#7fb2e5",
    "red": "#e57373",
    "brown": "#b5835a",
    "ochre": "#d8a531",
    "grey": "#b0b0b0",
    "gray": "#b0b0b0",
    "white": "#ffffff",
    "lightyellow": "#fff5b0",
    "yellow": "#fff5b0",
    "pink": "#f4b6c8",
    "black": "#404040",
}
_HEX = re.compile(r"^#[0-9a-fA-F]{6}$")


def node_colour(attrs: dict) -> str:
    """The fill colour of a unit: its ``colour`` attribute, else one from its group name.

    Parameters
    ----------
    attrs : dict
        The node's attributes.

    Returns
    -------
    str
        ``"#rrggbb"``.

    Examples
    --------
    >>> node_colour({"colour": "green", "group": "alpha_mn"}), node_colour({"group": "alpha_mn"})
    ('#7ccf7c', '#e57373')
    """
    colour = _resolve_colour(attrs.get("colour") or "")
    return colour or group_colour(attrs.get("group") or "")


def group_colour(group: str) -> str:
    """The Fig 2 colour for a functional group name; white (a central unit) when nothing matches.

    Parameters
    ----------
    group : str

    Returns
    -------
    str
        ``"#rrggbb"``.
    """
    low = group.lower()
    tokens = [t for t in re.split(r"[^a-z0-9]+", low) if t]
    joined = "".join(tokens)
    if "rule5" in joined:
        return PALETTE["ochre"]
    if "rulep" in joined:
        return PALETTE["lightyellow"]
    if any(t.startswith("srp") for t in tokens):
        return PALETTE["pink"]
    if any(t.startswith("rule") for t in tokens):
        return PALETTE["brown"]
    if "swing" in joined or any(t.startswith("sens") for t in tokens):
        return PALETTE["green"]
    if "stance" in joined:
        return PALETTE["blue"]
    if any(t in ("mn", "mns", "output", "outputs", "motoneuron", "motoneurons") for t in tokens):
        return PALETTE["red"]
    if any(t.startswith("motiv") for t in tokens):
        return PALETTE["grey"]
    return PALETTE["white"]


def _resolve_colour(colour: str) -> str:
    """A "#rrggbb" for a colour name or hex string, "" when it is not a colour (then we guess)."""
    key = colour.strip().lower().replace(" ", "").replace("_", "")
    if not key:
        return ""
    if key in PALETTE:
        return PALETTE[key]
    if _HEX.match(key):
        return key
    from matplotlib import colors

    return colors.to_hex(key) if colors.is_color_like(key) else ""
