"""A message's signals packed and unpacked by shifts and masks: the fast path under the codec.

cantools encodes through ``bitstruct`` format strings and a generic per-signal loop; for the messages of the
bench's DBC (little-endian integer signals, no multiplexing) the same bytes come from placing each signal's
raw value at its start bit of the payload read as one little-endian integer. :class:`Layout` does that, with
cantools' own conversions (:meth:`numeric_scaled_to_raw`, :meth:`raw_to_scaled`) for the scaling, so the values
are cantools' to the last bit; decoding evaluates cantools' ``raw_to_scaled`` expressions inline for its
identity (``raw``) and linear (``raw * scale + offset``) conversions, the choice-less conversion a signal with a
value table decodes through when choices are off. Each field also says how its ``numeric_scaled_to_raw``
computes (:data:`ROUND`, :data:`LINEAR`, :data:`CALL`), for the codec's one-pass encode to write it inline.
:meth:`Layout.of` returns None for a message it cannot reproduce exactly (big-endian or float signals,
multiplexing): the codec then encodes and decodes through cantools.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from cantools.database.can import Message
from cantools.database.conversion import (BaseConversion, IdentityConversion, LinearConversion,
                                          LinearIntegerConversion, NamedSignalConversion)


@dataclass(frozen=True, slots=True)
class _Field:
    name: str
    shift: int        #: start bit in the payload read as a little-endian integer
    mask: int         #: 2**length - 1
    signed: bool
    low: int          #: smallest raw value the field holds
    high: int         #: largest raw value the field holds
    to_raw: Callable[[float], int | float]
    to_scaled: Callable[[int, bool], int | float]
    identity: bool    #: raw_to_scaled returns the raw value itself
    scale: int | float | None   #: raw_to_scaled is raw * scale + offset (None: neither, call to_scaled)
    offset: int | float
    #: how to_raw computes: ROUND (``round(value)``), LINEAR (``round((value - offset) / scale)``) or CALL
    to_raw_kind: int


@dataclass(frozen=True, slots=True)
class Layout:
    """Bit placement of every signal of one message (in the DBC's signal order) and its length [bytes]."""

    length: int
    fields: tuple[_Field, ...]

    @classmethod
    def of(cls, message: Message) -> Layout | None:
        """The layout of ``message``, or None when a signal is big-endian or float or the message multiplexed."""
        if message.is_multiplexed() or message.is_container:
            return None
        fields = []
        for s in message.signals:
            if s.byte_order != "little_endian" or s.conversion.is_float or s.is_multiplexer:
                return None
            mask = (1 << s.length) - 1
            low, high = (-(1 << (s.length - 1)), (1 << (s.length - 1)) - 1) if s.is_signed else (0, mask)
            fields.append(_Field(s.name, s.start, mask, s.is_signed, low, high, s.conversion.numeric_scaled_to_raw,
                                 s.conversion.raw_to_scaled, *_inline_scaling(s.conversion),
                                 _to_raw_kind(s.conversion)))
        return cls(message.length, tuple(fields))

    def pack(self, values: Mapping[str, int | float]) -> bytes | None:
        """The payload of ``values`` (physical, every signal, numbers only), or None when a raw value does not
        fit its field or a value is not an int or float (cantools then says why)."""
        packed = 0
        for f in self.fields:
            value = values[f.name]
            if not isinstance(value, (int, float)):
                return None
            raw = f.to_raw(value)
            if not f.low <= raw <= f.high:
                return None
            packed |= (raw & f.mask) << f.shift
        return packed.to_bytes(self.length, "little")

    def unpack(self, data: bytes) -> dict[str, int | float]:
        """Every signal of ``data`` (of the message's length) scaled as cantools' ``decode(decode_choices=False)``
        gives it, in the DBC's signal order."""
        packed = int.from_bytes(data, "little")
        out: dict[str, int | float] = {}
        for f in self.fields:
            raw = (packed >> f.shift) & f.mask
            if f.signed and raw > f.high:
                raw -= f.mask + 1
            if f.identity:
                out[f.name] = raw
            elif f.scale is not None:
                out[f.name] = raw * f.scale + f.offset
            else:
                out[f.name] = f.to_scaled(raw, False)
        return out


#: :attr:`_Field.to_raw_kind`: cantools' ``numeric_scaled_to_raw`` of a non-float conversion is ``round(value)``
#: (identity conversion) or ``round((value - offset) / scale)`` (linear conversion), the same operations on the
#: same numbers when written inline; else (``LinearIntegerConversion``'s divmod) it is to be called
ROUND, LINEAR, CALL = range(3)


def _delegate(conversion: BaseConversion) -> BaseConversion:
    """The choice-less conversion a value-table conversion delegates to (cantools builds it with its factory
    from the same scale, offset and is_float, as here); any other conversion itself."""
    if type(conversion) is NamedSignalConversion:
        return BaseConversion.factory(scale=conversion.scale, offset=conversion.offset, choices=None,
                                      is_float=conversion.is_float)
    return conversion


def _to_raw_kind(conversion: BaseConversion) -> int:
    """:attr:`_Field.to_raw_kind` of a non-float ``conversion`` (a layout holds no float signal)."""
    conversion = _delegate(conversion)
    if type(conversion) is IdentityConversion:
        return ROUND
    return LINEAR if type(conversion) is LinearConversion else CALL


def _inline_scaling(conversion: BaseConversion) -> tuple[bool, int | float | None, int | float]:
    """(identity, scale, offset) of ``conversion.raw_to_scaled(raw, False)`` when it is cantools' identity or
    linear conversion, or a value-table conversion delegating to one (cantools builds that delegate with its
    factory from the same scale, offset and is_float, as here); else (False, None, 0): call it."""
    conversion = _delegate(conversion)
    if type(conversion) is IdentityConversion:
        return True, None, 0
    if type(conversion) in (LinearConversion, LinearIntegerConversion):
        return False, conversion.scale, conversion.offset
    return False, None, 0
