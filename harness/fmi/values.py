"""FMI values and their text: the one place that turns a start value, an SSP parameter or a scenario's
value into a Python value of its FMI type, and back into the text an FMU, SSP or container reads.

    literal(value)          -> "true"/"false", repr of a float (round-trips exactly), str otherwise
    as_type(kind, value)    -> the value as FMI type kind ("Real", "Integer", "Enumeration", "Boolean", "String")
    typed(variable)         -> a model variable's start value (modelDescription.xml text) typed, or None
    parse_bool(text)        -> xs:boolean text ("true", "false", "1", "0", any case and spacing) as bool
"""

from __future__ import annotations

TRUE, FALSE = ("true", "1"), ("false", "0")


def literal(value) -> str:
    """``value`` as FMI/SSP text; floats by repr, so the text reads back as the same float."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def parse_bool(text, strict: bool = False) -> bool:
    """xs:boolean text as bool. Anything else is False, or, with ``strict``, a ValueError."""
    word = str(text).strip().lower()
    if strict and word not in TRUE + FALSE:
        raise ValueError(f"{text!r}: allowed true, false, 1, 0")
    return word in TRUE


def as_type(kind: str, value, strict: bool = False):
    """``value`` (a scenario's or modelDescription.xml's text, or a Python value) as FMI type ``kind``;
    ValueError for text that is no number of its kind (and, with ``strict``, for boolean text other than
    true, false, 1, 0)."""
    if kind == "Real":
        return float(value)
    if kind in ("Integer", "Enumeration"):
        return int(value)
    if kind == "Boolean":
        return value if isinstance(value, bool) else parse_bool(value, strict)
    return str(value)


def typed(variable):
    """A start value from modelDescription.xml (text) as a Python value of its FMI type; None if unset."""
    return None if variable.start is None else as_type(variable.type, variable.start)
