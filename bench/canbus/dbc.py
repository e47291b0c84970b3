"""Loading and checking the bench's DBC (cantools), and the DBC facts every node needs.

The bench talks to any DBC that carries the messages and signals of :data:`REQUIRED` (names fixed in
``can_dbc/README.md``; IDs, DLCs, scaling and layout may differ), with the AUTOSAR E2E profile 2 header
(the CRC = byte 0, the alive counter = low nibble of byte 1) and a ``GenMsgCycleTime`` on every cyclic message.
:func:`load_dbc` refuses anything else with a one-line :class:`DbcError` naming the file, the message and
the signal.

The E2E signals of a message are found by :func:`e2e_signals`, the one place their names are known: the CRC is
the signal named ``<Message>_CRC`` (the package DBC's names, the Vector/AUTOSAR habit of unique signal names) or
plain ``CRC``, the counter ``<Message>_Counter`` or plain ``Counter``.
"""
from __future__ import annotations

import logging
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Protocol

import cantools
from cantools.database.can import Database, Message
from cantools.database.can.formats.arxml import AutosarEnd2EndProperties, AutosarMessageSpecifics

from bench.canbus.values import value_table_mismatch
from can_dbc import DEFAULT_DBC
from plant.errors import BenchError

#: message name -> application signal names every DBC of the bench must carry (the table of can_dbc/README.md);
#: every message also carries its E2E signals (:func:`e2e_signals`)
REQUIRED: dict[str, tuple[str, ...]] = {
    "RailCondition": ("FrictionCoefficient", "RoughnessFactor", "ConditionCode", "Grade"),
    "DriverDemand": ("TractionDemand",),
    "TractionCommand": ("TorqueRequest", "Mode"),
    "WheelSpeed": ("WheelAngularSpeed",),
    "MotorFeedback": ("MotorTorque",),
    "VehicleSpeed": ("GroundSpeed",),
    "AdhesionEstimate": ("MuEstimate", "CreepageEstimate", "SlopeEstimate", "CreepageSetpoint", "ControllerState"),
    "PlantTruth": ("TrueCreepage", "CreepForce", "TrueMu", "ContactTemperature"),
    "PlantTruthPeak": ("PeakMu", "PeakCreepage", "WheelBulkTemperature", "PlantState"),
}

#: message name -> application signal names of messages a DBC may carry (checked as :data:`REQUIRED` when
#: present): the torsional drive's rotor encoder and shaft torque, sent by the plant only for a torsional drive
OPTIONAL: dict[str, tuple[str, ...]] = {
    "DriveTorsion": ("MotorAngularSpeed", "ShaftTorque"),
}

#: the only event-driven message; every other required message must declare GenMsgCycleTime
EVENT_MESSAGES: frozenset[str] = frozenset({"RailCondition"})

#: E2E profile 2 header: role -> (start bit, length) in cantools' little-endian numbering
E2E_LAYOUT: dict[str, tuple[int, int]] = {"CRC": (0, 8), "Counter": (8, 4)}


@dataclass(frozen=True, slots=True)
class E2ESignals:
    """The names of a message's E2E profile 2 signals: ``crc`` (byte 0) and ``counter`` (low nibble of byte 1);
    ``names``: both (made once: every decoded payload asks)."""

    crc: str
    counter: str
    names: frozenset[str] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "names", frozenset((self.crc, self.counter)))

    def role(self, role: str) -> str:
        """The name of the signal of ``role`` (a key of :data:`E2E_LAYOUT`: ``"CRC"`` or ``"Counter"``)."""
        return self.crc if role == "CRC" else self.counter

#: name of the message attribute holding the AUTOSAR E2E data ID (0..255); cantools' DBC loader reads no E2E
#: property (it builds ``Message.autosar`` only from ARXML), so :func:`load_dbc` fills cantools' own
#: ``Message.autosar.e2e`` from this attribute (:func:`attach_autosar_e2e`)
E2E_DATA_ID_ATTRIBUTE = "E2EDataID"
#: ``AutosarEnd2EndProperties.category`` of the bench's protection, as cantools' ARXML loader names it
E2E_PROFILE = "Profile2"
#: a profile 2 DataIDList holds one data ID per counter value
E2E_DATA_ID_LIST_LENGTH = 16

#: largest distance [raw units] of a range bound from its scaling grid still taken as on it (decimal scales
#: such as 0.6 are not exact in binary floating point)
RAW_GRID_TOLERANCE = 1e-6

#: classic CAN: standard identifiers and at most 8 data bytes
MAX_STANDARD_ID = 0x7FF
MAX_CLASSIC_DLC = 8


#: the logger of cantools' CAN database (it warns "Overwriting message ..." on a duplicate frame ID)
CANTOOLS_DATABASE_LOGGER = "cantools.database.can.database"


def _no_overwrite_warning(record: logging.LogRecord) -> bool:
    return not record.getMessage().startswith("Overwriting message")


class DbcError(BenchError, ValueError):
    """A DBC file cannot be read, or lacks a message, a signal or a property the bench needs."""


def read_dbc(path: str | Path | None = None) -> Database:
    """Load any CAN DBC with cantools' strict checks only (no overlapping signals), not the bench's.

    What the log tools decode a foreign log with (``bench log info/convert --dbc``); :func:`load_dbc` adds the
    bench's checks. ``path`` ``None`` is the package DBC (:data:`can_dbc.DEFAULT_DBC`).

    Raises
    ------
    DbcError
        One line naming the file: unreadable or malformed file, or not a CAN database.
    """
    path = Path(DEFAULT_DBC if path is None else path)
    try:
        db = cantools.database.load_file(path, database_format="dbc", strict=True)
    except OSError as err:
        raise DbcError(f"{path}: cannot read the DBC ({err.strerror or err})") from err
    except Exception as err:  # cantools raises its own errors, and a few builtins, on malformed files
        message = " ".join(str(err).split())
        raise DbcError(f"{path}: malformed DBC: {message}") from err
    if not isinstance(db, Database):
        raise DbcError(f"{path}: expected a CAN database, got {type(db).__name__}")
    return db


class NameMap(Protocol):
    """What :func:`load_dbc` needs of a name map (:class:`bench.canbus.dbcmap.DbcMap`)."""

    @property
    def source(self) -> str: ...

    def apply(self, db: Database, *, source: str) -> None: ...


def load_dbc(path: str | Path | None = None, *, dbc_map: NameMap | None = None) -> Database:
    """Load a DBC with cantools and check it carries everything the bench needs.

    Parameters
    ----------
    path
        The DBC file; ``None`` for the package DBC (:data:`can_dbc.DEFAULT_DBC`).
    dbc_map
        Renames the DBC's messages and signals to the bench's before the checks
        (:func:`bench.canbus.dbcmap.load_dbc_map`); None: the DBC uses the bench's names.

    Returns
    -------
    cantools.database.can.Database
        The database, loaded with cantools' strict checks (no overlapping signals).

    Raises
    ------
    DbcError
        One line naming the file and what is wrong: unreadable or malformed file (:func:`read_dbc`), a missing
        message or signal, an extended ID or a DLC above 8, a CRC/Counter not where E2E profile 2 puts them, or a
        cyclic message without ``GenMsgCycleTime``.
    """
    path = Path(DEFAULT_DBC if path is None else path)
    # cantools logs a warning for each message it overwrites on a duplicate ID; check_database refuses those
    # in one line of its own
    overwrite = logging.getLogger(CANTOOLS_DATABASE_LOGGER)
    overwrite.addFilter(_no_overwrite_warning)
    try:
        db = read_dbc(path)
    finally:
        overwrite.removeFilter(_no_overwrite_warning)
    source = str(path)
    if dbc_map is not None:
        dbc_map.apply(db, source=source)
        source = f"{path} (names mapped by {dbc_map.source})"
    check_database(db, source=source)
    attach_autosar_e2e(db)
    return db


def attach_autosar_e2e(db: Database) -> None:
    """Give every message of ``db`` without AUTOSAR properties cantools' E2E description of the bench's
    protection: ``message.autosar.e2e`` with category ``Profile2``, a DataIDList of 16 times
    :func:`e2e_data_id` and the message's length as payload length, so that cantools' own
    :func:`cantools.autosar.compute_profile2_crc` / ``apply_profile2_crc`` work on the bench's messages."""
    for message in db.messages:
        if message.autosar is not None:
            continue
        e2e = AutosarEnd2EndProperties()
        e2e.category = E2E_PROFILE
        e2e.data_ids = [e2e_data_id(message)] * E2E_DATA_ID_LIST_LENGTH
        e2e.payload_length = message.length
        specifics = AutosarMessageSpecifics()
        specifics.e2e = e2e
        message.autosar = specifics


def check_database(db: Database, *, source: str = "<database>") -> None:
    """Raise :class:`DbcError` (prefixed with ``source``) unless ``db`` carries everything of :data:`REQUIRED`
    and, of the messages of :data:`OPTIONAL` it carries, their signals, gives every message its own ID and every
    signal room for its [minimum, maximum]."""
    seen: dict[tuple[int, bool], str] = {}
    for message in db.messages:
        key = (message.frame_id, bool(message.is_extended_frame))
        if key in seen:
            raise DbcError(f"{source}: messages {seen[key]!r} and {message.name!r} share the ID "
                           f"0x{message.frame_id:X}; expected one message per ID")
        seen[key] = message.name
        for signal in message.signals:
            _check_signal_range(signal, f"{source}: message {message.name!r}")
    names = {m.name for m in db.messages}
    for name, signals in {**REQUIRED, **{k: v for k, v in OPTIONAL.items() if k in names}}.items():
        if name not in names:
            raise DbcError(f"{source}: message {name!r} is missing (required: {', '.join(REQUIRED)}; a DBC with "
                           "other names needs a --dbc-map)")
        message = db.get_message_by_name(name)
        present = {s.name for s in message.signals}
        for signal in signals:
            if signal not in present:
                raise DbcError(f"{source}: message {name!r} lacks the required signal {signal!r} (a DBC with other "
                               "names needs a --dbc-map)")
        _check_message(message, source)
    mismatch = value_table_mismatch(db)
    if mismatch is not None:
        raise DbcError(f"{source}: {mismatch}")


def _check_message(message: Message, source: str) -> None:
    where = f"{source}: message {message.name!r}"
    if message.is_extended_frame or message.frame_id > MAX_STANDARD_ID:
        raise DbcError(f"{where}: expected a standard 11-bit ID, got 0x{message.frame_id:X}")
    if message.is_fd or message.length > MAX_CLASSIC_DLC:
        raise DbcError(f"{where}: expected a classic CAN DLC <= {MAX_CLASSIC_DLC}, got {message.length}")
    names = e2e_signals(message, source=source)
    for role, (start, length) in E2E_LAYOUT.items():
        signal_name = names.role(role)
        signal = message.get_signal_by_name(signal_name)
        if (signal.start, signal.length, signal.byte_order, signal.is_signed) != (start, length,
                                                                                  "little_endian", False):
            raise DbcError(f"{where}: signal {signal_name!r} must be unsigned {start}|{length}@1+ "
                           f"(AUTOSAR E2E profile 2), got {signal.start}|{signal.length}")
    if message.name not in EVENT_MESSAGES and not message.cycle_time:
        raise DbcError(f"{where}: cyclic message without a GenMsgCycleTime attribute")
    data_id = e2e_data_id(message)
    if not 0 <= data_id <= 0xFF:
        raise DbcError(f"{where}: {E2E_DATA_ID_ATTRIBUTE} expected in [0, 255], got {data_id}")


def _check_signal_range(signal, where: str) -> None:
    """Refuse a signal whose [minimum, maximum] is not representable: a bound off its scaling grid (``offset +
    k * scale`` for an integer raw value ``k``: a saturated value would decode beyond the bound) or beyond what
    its bits hold (cantools would fail at the first encode)."""
    low, high = (0, 2 ** signal.length - 1) if not signal.is_signed else (-2 ** (signal.length - 1),
                                                                          2 ** (signal.length - 1) - 1)
    for bound in (signal.minimum, signal.maximum):
        if bound is None:
            continue
        conversion = signal.conversion
        if conversion.scale == 0:
            raise DbcError(f"{where}: signal {signal.name!r} has scale 0; expected a non-zero scale")
        exact = (bound - conversion.offset) / conversion.scale  # numeric_scaled_to_raw rounds to an integer
        raw = round(exact)
        if not low <= raw <= high:
            kind = "signed" if signal.is_signed else "unsigned"
            raise DbcError(f"{where}: signal {signal.name!r} of {signal.length} {kind} bits (raw {low}..{high}) "
                           f"cannot hold its range bound {bound:g} (raw {raw}); widen the signal or its scale")
        if not conversion.is_float and abs(exact - raw) > RAW_GRID_TOLERANCE:
            nearest = conversion.raw_to_scaled(raw, False)
            raise DbcError(f"{where}: signal {signal.name!r}: range bound {bound:g} is off its scaling grid "
                           f"(scale {conversion.scale:g}, offset {conversion.offset:g}; raw "
                           f"{exact:.4g}); expected a bound such as {nearest:g}")


def e2e_signals(message: Message, *, source: str = "<database>") -> E2ESignals:
    """The names of the E2E profile 2 signals of ``message``: the one signal named ``<Message>_CRC`` or ``CRC``
    and the one named ``<Message>_Counter`` or ``Counter``.

    Raises
    ------
    DbcError
        (prefixed with ``source``) when ``message`` has none, or both spellings, of either.
    """
    found = []
    for role in E2E_LAYOUT:
        candidates = _e2e_candidates(message, role)
        if len(candidates) != 1:
            what = f"lacks an E2E {role} signal" if not candidates else f"has two E2E {role} signals"
            raise DbcError(f"{source}: message {message.name!r} {what} (expected one named "
                           f"{message.name}_{role} or {role})")
        found.append(candidates[0])
    return E2ESignals(*found)


def protection_signals(message: Message) -> frozenset[str]:
    """The signals of ``message`` that :func:`e2e_signals`' naming rule makes E2E signals (CRC, counter), for
    code that reads any DBC (a recorder of a foreign bus): empty when it has none, never raises."""
    return frozenset(name for role in E2E_LAYOUT for name in _e2e_candidates(message, role))


def _e2e_candidates(message: Message, role: str) -> list[str]:
    """Signals of ``message`` named as its E2E signal of ``role`` (``<Message>_<role>`` or ``<role>``)."""
    present = {s.name for s in message.signals}
    return [n for n in (f"{message.name}_{role}", role) if n in present]


def cycle_time_s(message: Message) -> float | None:
    """The message's ``GenMsgCycleTime`` in seconds, or ``None`` for an event-driven message."""
    return message.cycle_time / 1000.0 if message.cycle_time else None


def command_cycle_s(path: str | Path | None = None) -> float:
    """The ``TractionCommand`` cycle time [s] of the DBC at ``path`` (None: the package DBC): the controller's step.

    Raises :class:`DbcError` as :func:`load_dbc` does (a loaded DBC has a cycle time on every cyclic message).
    """
    resolved = Path(DEFAULT_DBC if path is None else path)
    try:
        stamp = resolved.stat().st_mtime_ns
    except OSError:
        stamp = None  # load_dbc names the file in its error
    return _command_cycle_s(str(resolved), stamp)


@lru_cache(maxsize=16)
def _command_cycle_s(path: str, stamp: int | None) -> float:
    return cycle_time_s(load_dbc(path).get_message_by_name("TractionCommand"))


def e2e_data_id(message: Message) -> int:
    """The AUTOSAR E2E profile 2 data ID of ``message`` (0..255).

    Read from the message attribute ``E2EDataID``; a DBC without it falls back to the low byte of the frame ID.
    The same data ID is used for every counter value (a profile 2 DataIDList of 16 equal entries).
    """
    attributes = message.dbc.attributes if message.dbc is not None else {}
    attribute = attributes.get(E2E_DATA_ID_ATTRIBUTE)
    if attribute is None:
        return message.frame_id & 0xFF
    return int(attribute.value)
