"""Exact times: decimals with units, kept as :class:`fractions.Fraction` seconds.

SEMANTICS.md section 1: times are exact decimals, compared exactly; no
floating point enters any verdict. ``None`` stands for an infinite bound.
"""

from __future__ import annotations

import re
from fractions import Fraction

__all__ = [
    "Time",
    "UNITS",
    "parse_decimal",
    "unit_factor",
    "parse_time_text",
    "exact_decimal",
    "format_time",
    "format_us",
    "time_min",
    "time_lt",
]

#: An exact duration in seconds; ``None`` is infinity.
Time = Fraction | None

UNITS: dict[str, Fraction] = {
    "seconds": Fraction(1),
    "second": Fraction(1),
    "sec": Fraction(1),
    "s": Fraction(1),
    "milliseconds": Fraction(1, 1000),
    "millisecond": Fraction(1, 1000),
    "ms": Fraction(1, 1000),
    "microseconds": Fraction(1, 1_000_000),
    "microsecond": Fraction(1, 1_000_000),
    "us": Fraction(1, 1_000_000),
}

_DECIMAL = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?")
_TIME_TEXT = re.compile(r"\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)\s*([A-Za-z]*)\s*")


def parse_decimal(text: str) -> Fraction:
    """Read a decimal exactly (``"2.0"`` is 2, ``"0.1"`` is 1/10).

    >>> parse_decimal("29.999")
    Fraction(29999, 1000)
    """
    if not _DECIMAL.fullmatch(text.strip()):
        raise ValueError(f"not a decimal number: {text!r}")
    check_decimal_size(text)
    return Fraction(text.strip())


#: The most digits and the largest exponent a written time may have: beyond
#: them a number is no time a controller has, and exact arithmetic on it
#: would hang or overflow Python's int-to-text limit (QA finding).
MAX_DIGITS = 40
MAX_EXPONENT = 40


def check_decimal_size(text: str) -> None:
    """Raise ``ValueError`` (saying why) if the decimal ``text`` has more than
    :data:`MAX_DIGITS` digits or an exponent beyond :data:`MAX_EXPONENT`."""
    mantissa, _, exponent = text.strip().lower().partition("e")
    digits = sum(ch.isdigit() for ch in mantissa)
    if digits > MAX_DIGITS:
        raise ValueError(f"{digits} digits is out of range (at most {MAX_DIGITS})")
    magnitude = exponent.lstrip("+-").lstrip("0")
    if len(magnitude) > 3 or (magnitude and int(magnitude) > MAX_EXPONENT):
        raise ValueError(f"the exponent {exponent} is out of range (at most {MAX_EXPONENT} either way)")


def unit_factor(unit: str) -> Fraction:
    """Seconds per unit; raises ``KeyError`` for an unknown unit."""
    return UNITS[unit.strip().lower()]


def parse_time_text(text: str) -> Fraction:
    """Read ``500ms``, ``12.5s``, ``250us`` or a bare number of seconds.

    >>> parse_time_text("500ms")
    Fraction(1, 2)
    """
    match = _TIME_TEXT.fullmatch(text)
    if not match:
        raise ValueError(f"not a time: {text!r}")
    number, unit = match.groups()
    try:
        factor = unit_factor(unit) if unit else Fraction(1)
    except KeyError:
        raise ValueError(f"unknown time unit {unit!r} (units: s, ms, us)") from None
    check_decimal_size(number)
    return Fraction(number) * factor


def format_time(value: Time) -> str:
    """A readable exact time: ``30 s``, ``500 ms``, ``29.999 s``, ``inf``.

    >>> format_time(Fraction(1, 2))
    '500 ms'
    """
    if value is None:
        return "inf"
    if value == 0:
        return "0 s"
    for unit, factor in (("s", Fraction(1)), ("ms", Fraction(1, 1000)), ("us", Fraction(1, 10**6))):
        scaled = value / factor
        if abs(scaled) >= 1 or unit == "us":
            return f"{_decimal_text(scaled)} {unit}"
    raise AssertionError("unreachable")


def format_us(value: Time) -> str:
    """A time in whole or decimal microseconds, as the seed's Fig. 3 prints."""
    if value is None:
        return "inf"
    return _decimal_text(value * 10**6)


def exact_decimal(value: Fraction) -> str | None:
    """The exact decimal text of ``value``, or None when it has none.

    >>> exact_decimal(Fraction(151, 20)), exact_decimal(Fraction(30)), exact_decimal(Fraction(1, 3))
    ('7.55', '30', None)
    """
    if value.denominator == 1:
        return str(value.numerator)
    rest, twos, fives = value.denominator, 0, 0
    while rest % 2 == 0:
        rest //= 2
        twos += 1
    while rest % 5 == 0:
        rest //= 5
        fives += 1
    if rest != 1:
        return None
    digits = max(twos, fives)
    whole = str(abs(value * 10**digits).numerator).rjust(digits + 1, "0")
    return ("-" if value < 0 else "") + whole[:-digits] + "." + whole[-digits:]


def _decimal_text(value: Fraction) -> str:
    """Exact decimal text when the value has one, else a fraction."""
    text = exact_decimal(value)
    return text if text is not None else f"{value.numerator}/{value.denominator}"


def time_min(*values: Time) -> Time:
    """The minimum of times where ``None`` is infinity."""
    finite = [v for v in values if v is not None]
    return min(finite) if finite else None


def time_lt(left: Time, right: Time) -> bool:
    """``left < right`` with ``None`` as infinity (inf < inf is false)."""
    if left is None:
        return False
    if right is None:
        return True
    return left < right
