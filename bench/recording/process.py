"""The MCAP recorder in its own process: the bench's process hands frames over a pipe, another core writes them.

:class:`RecorderProcess` has the part of :class:`~bench.recording.writer.McapRecorder`'s interface a bench
uses (:meth:`~RecorderProcess.record`, :meth:`~RecorderProcess.record_event`, :meth:`~RecorderProcess.add_metadata`,
:meth:`~RecorderProcess.finish`, :attr:`~RecorderProcess.path`, :attr:`~RecorderProcess.finished`). It starts
a fresh interpreter (:data:`CHILD_BOOT`, ``python -m bench.recording.process`` without MF4 support: a spawn that
never re-imports the caller's main module) that builds the very same ``McapRecorder`` -- same DBC file, metadata,
flush policy and compression -- and feeds it the frames in the order they were recorded, so the file is
byte-identical to the one an in-process recorder writes (the decoded channels come from the child's own codec:
cantools' decode is a pure function of the bytes).

In the bench's process a frame costs one tuple appended to a batch; a full batch is pickled and handed to a
sender thread, which writes it to the child's stdin (the write releases the GIL; the thread also keeps the bench from
blocking while the child is still importing cantools and mcap). :meth:`finish` sends the rest, waits for the
child to finish the file and raises :class:`~bench.recording.errors.RecordingError` with the child's error if
it had one.
"""
from __future__ import annotations

import os
import pickle
import queue
import signal
import struct
import subprocess
import sys
import threading
from collections.abc import Iterable, Mapping
from typing import IO, Any

import can
import cantools

from bench.canbus.codec import Codec
from bench.child_env import child_environment
from bench.recording.atomic import OutputClaim, claim_output
from bench.recording.errors import RecordingError
from bench.recording.fields import frame_fields, message_from_fields
from bench.recording.flush import FlushPolicy
from bench.recording.schemas import TRUTH_MESSAGES
from bench.recording.timebase import TimeBase
from bench.recording.writer import McapRecorder, compression_type

#: frames per pickled batch (about 60 bytes each on the pipe)
BATCH_FRAMES = 512

#: wait this long for the child to exit once it has reported [s]
JOIN_TIMEOUT_S = 30.0

_START, _FRAMES, _METADATA, _FINISH = "start", "frames", "metadata", "finish"
#: first field of an event in a batch of frames (a frame's first field is its float timestamp)
_EVENT = "event"
_LENGTH = struct.Struct(">I")


def _read_exact(stream: IO[bytes], n: int) -> bytes:
    data = stream.read(n)
    if len(data) != n:
        raise EOFError(f"pipe closed after {len(data)} of {n} bytes")
    return data


def _serve(inbox: IO[bytes], outbox: IO[bytes]) -> None:
    """The child: the first item names the output, DBC and metadata; then frames and metadata records until
    finish (or the end of ``inbox``: the file is finished with what arrived), after which the error (or None)
    goes back on ``outbox``."""
    error: str | None = None
    recorder = None
    try:
        _, output, dbc_source, codec_decode, options = _receive(inbox)
        recorder = _child_recorder(output, dbc_source, codec_decode, options)
    except Exception as err:  # reported at finish; keep reading so that the parent never blocks
        error = f"{type(err).__name__}: {err}"
    while True:
        try:
            item = _receive(inbox)
        except EOFError:  # the bench's process is gone: finish the file with what arrived
            break
        kind = item[0]
        if kind == _FINISH:
            break
        if error is not None:
            continue
        try:
            if kind == _FRAMES:
                record = recorder.record_fields
                for fields in item[1]:
                    if fields[0] == _EVENT:
                        recorder.record_event(*fields[1:])
                    else:
                        record(fields)
            else:
                recorder.add_metadata(item[1], item[2])
        except Exception as err:
            error = f"{type(err).__name__}: {err}"
    if recorder is not None:
        try:
            recorder.finish()
        except Exception as err:
            error = error or f"{type(err).__name__}: {err}"
    outbox.write(_frame(error))
    outbox.flush()


def _child_recorder(output: OutputClaim, dbc_source: str, codec_decode: bool, options: dict[str, Any]):
    """The McapRecorder of the child: the DBC loaded as the parent did, decoding as the parent would."""

    if codec_decode:  # the values of the parent's Codec.raw_signals; the CRC is not the recorder's to check

        codec = Codec.from_dbc(dbc_source)
        return McapRecorder(output, codec.database, **options,
                            decode=lambda message, data: codec.unchecked_signals(message.frame_id, data))

    return McapRecorder(output, cantools.database.load_file(dbc_source, database_format="dbc", strict=True),
                        **options)


def _frame(item: object) -> bytes:
    blob = pickle.dumps(item, protocol=pickle.HIGHEST_PROTOCOL)
    return _LENGTH.pack(len(blob)) + blob


def _receive(stream: IO[bytes]) -> Any:
    (n,) = _LENGTH.unpack(_read_exact(stream, _LENGTH.size))
    return pickle.loads(_read_exact(stream, n))


class RecorderProcess:
    """An :class:`~bench.recording.writer.McapRecorder` in a child process (module docstring).

    Parameters
    ----------
    output : str, os.PathLike or OutputClaim
        Path of the ``.mcap`` file, claimed here (exclusively, as :class:`McapRecorder` does: an existing
        file is refused at once, not when the child reports); the child writes the partial file and renames it.
    dbc_file : str or os.PathLike
        The DBC file the child loads its database from (cantools, strict), attached byte for byte unless
        ``attach`` names another file.
    attach : str or os.PathLike, optional
        The DBC file attached (``McapRecorder``'s ``dbc_file``; default ``dbc_file``).
    codec_decode : bool
        Load ``dbc_file`` with :meth:`bench.canbus.codec.Codec.from_dbc` and decode through the codec
        (:meth:`~bench.canbus.codec.Codec.raw_signals`, as :func:`bench.run.assembly.run_lockstep`'s in-process recorder)
        instead of cantools' ``decode`` (``McapRecorder``'s default).
    metadata, flush, compression, truth_messages, start_time, create_time_ns, chunk_size, time_base
        As :class:`~bench.recording.writer.McapRecorder` (``flush`` without a clock: it would not cross the
        process boundary).
    batch : int
        Frames per pickled batch.
    """

    def __init__(self, output: str | os.PathLike[str] | OutputClaim, dbc_file: str | os.PathLike[str], *,
                 attach: str | os.PathLike[str] | None = None, codec_decode: bool = False,
                 metadata: Mapping[str, Mapping[str, Any]] | None = None, flush: FlushPolicy = FlushPolicy(),
                 compression: str = "lz4", truth_messages: Iterable[str] = TRUTH_MESSAGES,
                 start_time: float = 0.0, create_time_ns: int = 0, chunk_size: int = 1024 * 1024,
                 time_base: TimeBase | None = None, batch: int = BATCH_FRAMES) -> None:
        if batch < 1:
            raise RecordingError(f"batch: expected >= 1 frames, got {batch!r}")
        if flush.clock is not None:
            raise RecordingError("flush: a policy with a clock cannot be used by the recorder process "
                                 "(record in-process with McapRecorder)")
        compression_type(compression)  # refused here, not at finish
        options = {"dbc_file": str(attach or dbc_file), "metadata": dict(metadata or {}), "flush": flush,
                   "compression": compression, "truth_messages": tuple(truth_messages),
                   "start_time": float(start_time), "create_time_ns": int(create_time_ns),
                   "chunk_size": int(chunk_size), "time_base": time_base}
        claim = output if isinstance(output, OutputClaim) else claim_output(output)
        self._name = str(claim.final)
        self._process = subprocess.Popen([sys.executable, "-c", CHILD_BOOT], stdin=subprocess.PIPE,
                                         stdout=subprocess.PIPE, env=child_environment())
        self._outbox: queue.SimpleQueue[bytes | None] = queue.SimpleQueue()
        self._outbox.put(_frame((_START, claim, str(dbc_file), bool(codec_decode), options)))
        self._batch: list[tuple[Any, ...]] = []
        self._batch_size = int(batch)
        self._send_error: BaseException | None = None
        self._sender = threading.Thread(target=self._send_loop, name="mcap-recorder-pipe", daemon=True)
        self._sender.start()
        self._finished = False

    @property
    def path(self) -> str:
        """The output path."""
        return self._name

    @property
    def finished(self) -> bool:
        """Whether :meth:`finish` has run."""
        return self._finished

    def record(self, msg: can.Message, *, sender: str | None = None) -> None:
        """Record one frame (as :meth:`McapRecorder.record`): appended to the batch, sent when it is full."""
        if self._finished:
            raise RecordingError(f"{self._name}: the recorder is finished, no more records can be written")
        self._batch.append(frame_fields(msg, sender))
        if len(self._batch) >= self._batch_size:
            self._push_batch()

    def record_event(self, log_time_ns: int, level: int, name: str, message: str) -> None:
        """Record one node event (as :meth:`McapRecorder.record_event`), in order with the frames."""
        if self._finished:
            raise RecordingError(f"{self._name}: the recorder is finished, no more records can be written")
        self._batch.append((_EVENT, int(log_time_ns), int(level), str(name), str(message)))
        if len(self._batch) >= self._batch_size:
            self._push_batch()

    def add_metadata(self, name: str, data: Mapping[str, Any]) -> None:
        """Write one more metadata record (after the frames recorded so far, as in-process)."""
        if self._finished:
            raise RecordingError(f"{self._name}: the recorder is finished, no more records can be written")
        self._push_batch()
        self._outbox.put(_frame((_METADATA, name, dict(data))))

    def finish(self) -> None:
        """Send what is left, wait for the child to write the summary and footer (idempotent).

        Raises
        ------
        RecordingError
            The child failed (its error), or died without finishing the file.
        """
        if self._finished:
            return
        self._finished = True
        self._push_batch()
        self._outbox.put(_frame((_FINISH,)))
        self._outbox.put(None)
        self._sender.join()
        error: str | None = None
        try:
            reply = _receive(self._process.stdout)
            error = reply if self._send_error is None else f"pipe: {self._send_error}"
        except (EOFError, OSError, pickle.UnpicklingError) as err:
            error = f"recorder process ended without finishing the file ({type(err).__name__})"
        self._process.stdout.close()
        try:
            self._process.wait(timeout=JOIN_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            self._process.kill()
            self._process.wait()
            error = error or "recorder process did not exit"
        if error is not None:
            raise RecordingError(f"{self._name}: {error}")

    def stop(self) -> None:
        """python-can Listener hook: same as :meth:`finish`."""
        self.finish()

    def _push_batch(self) -> None:
        if self._batch:
            batch, self._batch = self._batch, []
            self._outbox.put(_frame((_FRAMES, batch)))

    def _send_loop(self) -> None:
        pipe = self._process.stdin
        while True:
            blob = self._outbox.get()
            if blob is None:
                try:
                    pipe.close()
                except OSError:
                    pass
                return
            if self._send_error is None:
                try:
                    pipe.write(blob)
                    pipe.flush()
                except OSError as err:  # the child died: finish reports it
                    self._send_error = err


def child_main() -> None:
    """The child's entry point: serve stdin, reply on stdout (printing goes to stderr); Ctrl-C ignored."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the bench's to handle: it still calls finish
    replies = sys.stdout.buffer
    sys.stdout = sys.stderr  # a stray print must not corrupt the reply
    _serve(sys.stdin.buffer, replies)
    # the file is finished and the reply sent: skip the interpreter's teardown (~0.1 s of module finalisation),
    # which the bench's finish() would wait for at the end of every run
    sys.stderr.flush()
    os._exit(0)


#: the child's program (``python -c``): python-can's optional ``import asammdf`` (pandas, canmatrix: ~1.1 s of
#: CPU of the child's ~1.9 s of imports) made to fail first, as :func:`bench.cli.skip_mf4_support` does for the
#: real-time node commands -- the child never reads or writes MF4 -- then :func:`child_main`
CHILD_BOOT = ("import sys; sys.modules['asammdf'] = None; "
              "from bench.recording.process import child_main; child_main()")


if __name__ == "__main__":
    child_main()


__all__ = ["BATCH_FRAMES", "RecorderProcess", "frame_fields", "message_from_fields"]
