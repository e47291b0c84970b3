"""Every message a lockstep run records validates against its channel's JSON schema, schema names are unique,
and every signal saturated to its DBC range decodes within that range (the schema's minimum and maximum)."""
from __future__ import annotations


import jsonschema
import pytest

from bench.canbus.codec import Codec
from bench.recording import Recording
from bench.recording.schemas import decoded_message_schema, decoded_payload
from bench.run.assembly import run_lockstep
from bench.run.spec import RunSpec

CODEC = Codec.from_dbc()


@pytest.fixture(scope="module")
def recording(tmp_path_factory) -> Recording:
    # the torsional scenario: every channel of the DBC carries messages (DriveTorsion included)
    path = tmp_path_factory.mktemp("schemas") / "run.mcap"
    run_lockstep(RunSpec(scenario="stick-slip-v1", controller="peak-seeking", seed=2, duration_s=0.4),
                 out_path=path)
    return Recording(path)


def test_every_recorded_message_validates_against_its_channels_schema(recording: Recording) -> None:
    topics = recording.topics()
    assert all(n > 0 for n in topics.values()), topics
    validators = {}
    for topic in topics:
        schema = recording.schema(topic)
        jsonschema.Draft202012Validator.check_schema(schema)
        validators[topic] = jsonschema.Draft202012Validator(schema)
    checked = 0
    for message in recording.messages():
        errors = list(validators[message.topic].iter_errors(message.values))
        assert not errors, f"{message.topic} at {message.log_time_ns} ns: {errors[0].message}"
        checked += 1
    assert checked == sum(topics.values())


def test_schema_names_are_unique(recording: Recording) -> None:
    titles = [recording.schema(topic)["title"] for topic in recording.topics()]
    assert len(titles) == len(set(titles))


@pytest.mark.parametrize("name", CODEC.names)
def test_saturated_signals_decode_within_the_schema(name: str) -> None:
    message = CODEC.database.get_message_by_name(name)
    validator = jsonschema.Draft202012Validator(decoded_message_schema(message))
    e2e = CODEC.e2e(name)
    app = [s for s in message.signals if s.name not in e2e.names]
    for bound in ("minimum", "maximum"):
        data = CODEC.encode(name, {s.name: getattr(s, bound) for s in app}, counter=0)
        payload = decoded_payload(message, CODEC.raw_signals(message.frame_id, data))
        errors = list(validator.iter_errors(payload))
        assert not errors, f"{name} at every {bound}: {errors[0].message}"
