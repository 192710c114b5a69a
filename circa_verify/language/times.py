"""The one codec of times: text <-> exact :class:`fractions.Fraction` seconds.

SEMANTICS.md section 1: times are exact decimals, compared exactly; no
floating point enters any verdict. ``None`` stands for an infinite bound.
Units are those of INTERFACE.md section 1 (``s``/``sec``/``second(s)``,
``ms``/``millisecond(s)``, ``us``/``microsecond(s)``).

Every place that reads or writes a time goes through this module:

* reading: :func:`parse_decimal` (a bare decimal), :func:`unit_factor`,
  :func:`split_time_text` and :func:`parse_time_text` (``500ms``, ``12.5 s``);
  :func:`parse_exact_text` (the exact JSON form, ``"29999/1000"``);
* writing: :func:`format_time` (for people: ``500 ms``), :func:`format_us`
  (microseconds, as the seed's Fig. 3), :func:`time_text` (for plan files:
  ``500ms``, read back exactly), :func:`decimal_text` and
  :func:`exact_decimal` (bare decimals), :func:`exact_text` (the exact JSON
  form of traces, verdicts and certificates; ``None`` is infinity).
"""

from __future__ import annotations

import re
from fractions import Fraction

__all__ = [
    "Time",
    "UNITS",
    "parse_decimal",
    "unit_factor",
    "split_time_text",
    "parse_time_text",
    "parse_exact_text",
    "exact_decimal",
    "decimal_text",
    "format_time",
    "format_us",
    "time_text",
    "exact_text",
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
_NUMBER_TEXT = r"\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)\s*"
_TIME_TEXT = re.compile(_NUMBER_TEXT + r"([A-Za-z]*)\s*")
_BRACKETED_TIME_TEXT = re.compile(_NUMBER_TEXT + r"\[?\s*([A-Za-z]*)\s*\]?\s*")
_EXACT_TEXT = re.compile(r"-?\d+(/\d+)?")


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
#: The most digits of an exact time (``"29999/1000"``) in trace or certificate
#: JSON: a ratio of two times of :data:`MAX_DIGITS` digits each, and their ticks.
MAX_EXACT_DIGITS = 200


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


def split_time_text(text: str, *, brackets: bool = False) -> tuple[str, str] | None:
    """The number and the unit (``""`` if none) of a written time, or None
    when ``text`` is not a number with a unit. ``brackets``: the unit may be
    written in brackets, as the domain language does (``500 [ms]``).

    >>> split_time_text("12.5 s"), split_time_text("500 [ms]", brackets=True), split_time_text("fast")
    (('12.5', 's'), ('500', 'ms'), None)
    """
    match = (_BRACKETED_TIME_TEXT if brackets else _TIME_TEXT).fullmatch(text)
    return None if match is None else (match.group(1), match.group(2))


def parse_time_text(text: str) -> Fraction:
    """Read ``500ms``, ``12.5s``, ``250us`` or a bare number of seconds.

    >>> parse_time_text("500ms")
    Fraction(1, 2)
    """
    parts = split_time_text(text)
    if parts is None:
        raise ValueError(f"not a time: {text!r}")
    number, unit = parts
    try:
        factor = unit_factor(unit) if unit else Fraction(1)
    except KeyError:
        raise ValueError(f"unknown time unit {unit!r} (units: s, ms, us)") from None
    check_decimal_size(number)
    return Fraction(number) * factor


#: The units times are written in, largest first.
_WRITTEN_UNITS = (("s", Fraction(1)), ("ms", Fraction(1, 1000)), ("us", Fraction(1, 10**6)))


def _in_largest_unit(value: Fraction) -> tuple[Fraction, str]:
    """``value`` in the largest unit of :data:`_WRITTEN_UNITS` in which it is
    at least 1 in magnitude (microseconds below that)."""
    for unit, factor in _WRITTEN_UNITS[:-1]:
        if abs(value / factor) >= 1:
            return value / factor, unit
    unit, factor = _WRITTEN_UNITS[-1]
    return value / factor, unit


def format_time(value: Time) -> str:
    """A readable exact time: ``30 s``, ``500 ms``, ``29.999 s``, ``inf``.

    >>> format_time(Fraction(1, 2))
    '500 ms'
    """
    if value is None:
        return "inf"
    if value == 0:
        return "0 s"
    scaled, unit = _in_largest_unit(value)
    return f"{_decimal_text(scaled)} {unit}"


def time_text(value: Fraction) -> str:
    """An exact time the plan loader reads back: ``500ms``, ``12.5s``, ``10us``.

    >>> time_text(Fraction(1, 2)), time_text(Fraction(25, 2)), time_text(Fraction(1, 10**5))
    ('500ms', '12.5s', '10us')
    """
    if value < 0:
        raise ValueError(f"a negative time {value}")
    if value == 0:
        return "0s"
    scaled, unit = _in_largest_unit(value)
    text = exact_decimal(scaled)
    if text is None:
        raise ValueError(f"the time {value} s has no exact decimal form")
    return f"{text}{unit}"


def exact_text(value: Time) -> str | None:
    """The exact JSON form of a time: ``"30"``, ``"29999/1000"``; ``None``
    (JSON ``null``) is infinity. :func:`parse_exact_text` reads it back.

    >>> exact_text(Fraction(29999, 1000)), exact_text(Fraction(30)), exact_text(None)
    ('29999/1000', '30', None)
    """
    return None if value is None else str(value)


def parse_exact_text(text: str) -> Fraction:
    """Read the exact JSON form of a time (``"30"``, ``"29999/1000"``), as
    :func:`exact_text` writes it; raises ``ValueError`` for anything else.

    >>> parse_exact_text("29999/1000")
    Fraction(29999, 1000)
    """
    if not isinstance(text, str) or not _EXACT_TEXT.fullmatch(text):
        raise ValueError(f"{text!r} is not an exact time (a string such as \"30\" or \"29999/1000\")")
    digits = sum(ch.isdigit() for ch in text)
    if digits > MAX_EXACT_DIGITS:
        raise ValueError(f"an exact time of {digits} digits is out of range (at most {MAX_EXACT_DIGITS})")
    try:
        return Fraction(text)
    except ZeroDivisionError:
        raise ValueError(f"{text!r} divides by zero") from None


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


def decimal_text(value: Fraction) -> str:
    """The exact decimal text of ``value``; ``ValueError`` when it has none
    (the domain language writes no fractions).

    >>> decimal_text(Fraction(151, 20)), decimal_text(Fraction(30))
    ('7.55', '30')
    """
    text = exact_decimal(value)
    if text is None:
        raise ValueError(f"{value} s has no exact decimal form; give times in decimals")
    return text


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
