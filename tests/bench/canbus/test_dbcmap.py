"""The name map (--dbc-map): a renamed DBC loads under the bench's names; bad maps are refused in one line."""
from __future__ import annotations

from pathlib import Path

import pytest
from foreign_dbc import UNMAPPED_E2E, write_foreign_dbc

from bench.canbus.codec import Codec
from bench.canbus.dbc import DbcError, E2ESignals, load_dbc
from bench.canbus.dbcmap import load_dbc_map

REFERENCE = Codec.from_dbc()


@pytest.fixture
def foreign(tmp_path: Path) -> tuple[Path, Path]:
    return write_foreign_dbc(tmp_path)


def test_a_renamed_dbc_loads_under_the_benchs_names_with_its_ids_and_data_ids(foreign) -> None:
    dbc, names = foreign
    with pytest.raises(DbcError, match="message 'RailCondition' is missing"):
        load_dbc(dbc)
    codec = Codec.from_dbc(dbc, dbc_map=names)
    assert codec.names == REFERENCE.names and codec.dbc_map == names
    for name in codec.names:
        assert (codec.frame_id(name), codec.data_id(name)) == (REFERENCE.frame_id(name), REFERENCE.data_id(name))
        assert codec.e2e(name) == E2ESignals(f"{name}_CRC", f"{name}_Counter")
        assert [s.name for s in codec.database.get_message_by_name(name).signals] == \
            [s.name for s in REFERENCE.database.get_message_by_name(name).signals]
    assert f"{UNMAPPED_E2E}_CRC" not in load_dbc_map(names).signals[UNMAPPED_E2E]  # followed the message's name


def _edit(names: Path, old: str, new: str) -> Path:
    text = names.read_text()
    assert old in text
    names.write_text(text.replace(old, new, 1))
    return names


@pytest.mark.parametrize("old, new, expected", [
    ("[messages.TractionCommand]", "[messages.TractionCmd]", "messages.TractionCmd: unknown bench message"),
    ('TorqueRequest = "ECU_TorqueRequest"', 'TorqueReq = "ECU_TorqueRequest"',
     "messages.TractionCommand.signals.TorqueReq: unknown bench signal; expected one of TorqueRequest, Mode"),
    ('name = "ECU_TractionCommand"', 'name = "TCU_Cmd"',
     "messages.TractionCommand.name = 'TCU_Cmd': no such message in"),
    ('TorqueRequest = "ECU_TorqueRequest"', 'TorqueRequest = "ECU_Trq"',
     "messages.TractionCommand.signals.TorqueRequest = 'ECU_Trq': message 'ECU_TractionCommand' of .* has no such "
     "signal"),
    ('Mode = "ECU_Mode"', 'Mode = "ECU_TorqueRequest"',
     "messages.TractionCommand.signals: Mode and TorqueRequest both map to 'ECU_TorqueRequest'"),
    ('TractionCommand_Counter = "ECU_TractionCommand_Counter"\nMode = "ECU_Mode"',
     'TractionCommand_Counter = "ECU_Mode"\nMode = "ECU_TractionCommand_Counter"',
     r"\(names mapped by .*\): message 'TractionCommand': signal 'TractionCommand_Counter' must be unsigned 8\|4"),
    ('ConditionCode = "ECU_ConditionCode"\nFrictionCoefficient = "ECU_FrictionCoefficient"\n'
     'RoughnessFactor = "ECU_RoughnessFactor"\nGrade = "ECU_Grade"',
     'ConditionCode = "ECU_Grade"\nFrictionCoefficient = "ECU_FrictionCoefficient"\n'
     'RoughnessFactor = "ECU_RoughnessFactor"\nGrade = "ECU_ConditionCode"', "ConditionCode"),
    ("[messages.TractionCommand]", "nonsense = 1\n[messages.TractionCommand]", "unknown key 'nonsense'"),
    ("[messages.TractionCommand]", "[messages.TractionCommand", "malformed DBC map"),
])
def test_bad_maps_are_refused_in_one_line_naming_the_key(foreign, old: str, new: str, expected: str) -> None:
    dbc, names = foreign
    with pytest.raises(DbcError, match=expected) as info:
        Codec.from_dbc(dbc, dbc_map=_edit(names, old, new))
    assert "\n" not in str(info.value) and str(names) in str(info.value)
