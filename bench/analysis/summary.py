"""What a run did, read back from its MCAP recording: traces, a printable summary.

Everything here comes from the recorded frames (the decoded ``/can/<Message>`` channels), so a summary says
what actually went over the bus: distance is the integral of the radar ground speed, utilisation is
``TrueMu / PeakMu`` from the plant's truth frames (adhesion in use over the peak of the creep curve).
"""
from __future__ import annotations

import json
import operator
import os
from dataclasses import asdict, dataclass

import numpy as np

from bench.recording import Recording, RecordingError, decoded_topic

#: Trace = message name -> {"t": times [s], signal name: values}, arrays of shape (n,)
Trace = dict[str, dict[str, np.ndarray]]


def load_trace(path: str | os.PathLike[str], messages: tuple[str, ...] | None = None) -> Trace:
    """Decoded signals per message of the recording ``path`` as arrays (``"t"``: seconds since the
    recording's start, :attr:`bench.recording.Recording.start_ns`); the numeric
    values of each message's JSON payload, in the order its keys first appear.

    The payloads of one channel are parsed by one ``json.loads`` of their JSON array (one C call instead of one
    per message). Raises :class:`bench.recording.RecordingError` when a payload is not one JSON object.
    """
    rec = Recording(path)
    start = rec.start_ns
    topics = [t for t in rec.topics() if t.startswith("/can/") and t != "/can/raw"]
    if messages is not None:
        topics = [t for t in topics if t in {decoded_topic(m) for m in messages}]
    trace: Trace = {}
    for topic, (times, datas) in rec.channel_payloads(topics).items():
        name = topic[len("/can/"):]
        try:
            values = json.loads(b"[" + b",".join(datas) + b"]")
        except ValueError as err:
            raise RecordingError(f"{path}: a payload of /can/{name} is not JSON ({err})") from err
        if len(values) != len(datas) or not all(isinstance(v, dict) for v in values):
            raise RecordingError(f"{path}: a payload of /can/{name} is not one JSON object")
        trace[name] = {"t": (times - start) / 1e9, **_numeric_columns(values)}
    return trace


def _numeric_columns(rows: list[dict]) -> dict[str, np.ndarray]:
    """The numeric values of ``rows`` (JSON objects) per key, in the order the keys first appear. Rows of one
    template (the same keys, numbers under the same keys: every channel the bench writes) are read by one
    ``itemgetter`` per row into one array; others key by key."""
    first = rows[0]
    keys = [k for k, v in first.items() if isinstance(v, (int, float))]
    if keys and all(row.keys() == first.keys() for row in rows):
        table = np.array(list(map(operator.itemgetter(*keys), rows)))
        if table.dtype.kind in "biuf":  # else a string or null where the first row has a number: key by key
            table = table.astype(float).reshape(len(rows), len(keys))
            return {k: table[:, j].copy() for j, k in enumerate(keys)}
    cols: dict[str, list[float]] = {}
    for row in rows:
        for key, value in row.items():
            if isinstance(value, (int, float)):
                cols.setdefault(key, []).append(value)
    return {k: np.asarray(v, dtype=float) for k, v in cols.items()}


@dataclass(frozen=True)
class RunSummary:
    """Key figures of one run (SI units; creepage as a fraction)."""

    scenario: str
    seed: int
    law: str
    duration_s: float
    distance_m: float
    final_speed_m_s: float
    mean_utilisation: float | None
    creepage_mean: float
    creepage_std: float
    creepage_p95: float
    creepage_max: float
    frames: dict[str, int]
    bus_load: float
    bad_frames: int
    wall_s: float | None = None

    @property
    def real_time_factor(self) -> float | None:
        return self.duration_s / self.wall_s if self.wall_s else None

    def to_dict(self) -> dict[str, object]:
        return asdict(self)

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=2, sort_keys=True)

    def __str__(self) -> str:
        util = "n/a" if self.mean_utilisation is None else f"{100 * self.mean_utilisation:.1f} %"
        lines = [
            f"scenario {self.scenario}  seed {self.seed}  law {self.law}  {self.duration_s:g} s simulated"
            + (f" in {self.wall_s:.1f} s ({self.real_time_factor:.1f}x real time)" if self.wall_s else ""),
            f"distance            {self.distance_m:10.1f} m",
            f"final speed         {self.final_speed_m_s:10.2f} m/s ({3.6 * self.final_speed_m_s:.1f} km/h)",
            f"mean utilisation    {util:>10}   (adhesion in use / creep-curve peak)",
            f"creepage            mean {100 * self.creepage_mean:.3f} %  std {100 * self.creepage_std:.3f} %  "
            f"p95 {100 * self.creepage_p95:.3f} %  max {100 * self.creepage_max:.3f} %",
            f"bus load            {100 * self.bus_load:10.1f} %   bad frames discarded: {self.bad_frames}",
            "frames per message  " + ", ".join(f"{k} {v}" for k, v in self.frames.items()),
        ]
        return "\n".join(lines)


def summarize(trace: Trace, *, scenario: str, seed: int, law: str, duration_s: float, frames: dict[str, int],
              bus_load: float, bad_frames: int = 0, wall_s: float | None = None) -> RunSummary:
    """Summary figures from a :func:`load_trace` trace and the bus statistics of the run."""
    vs = trace.get("VehicleSpeed", {"t": np.zeros(0), "GroundSpeed": np.zeros(0)})
    t, v = vs["t"], vs["GroundSpeed"]
    distance = float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(t))) if t.size > 1 else 0.0
    truth = trace.get("PlantTruth", {})
    xi = truth.get("TrueCreepage", np.zeros(1))
    if xi.size == 0:
        xi = np.zeros(1)
    mu = truth.get("TrueMu", np.zeros(0))
    peak = trace.get("PlantTruthPeak", {}).get("PeakMu", np.zeros(0))
    n = min(mu.size, peak.size)
    valid = peak[:n] > 1e-3
    util = float(np.mean(mu[:n][valid] / peak[:n][valid])) if np.any(valid) else None
    return RunSummary(scenario=scenario, seed=seed, law=law, duration_s=duration_s, distance_m=distance,
                      final_speed_m_s=float(v[-1]) if v.size else 0.0, mean_utilisation=util,
                      creepage_mean=float(np.mean(xi)), creepage_std=float(np.std(xi)),
                      creepage_p95=float(np.percentile(xi, 95)), creepage_max=float(np.max(xi)),
                      frames=dict(frames), bus_load=bus_load, bad_frames=bad_frames, wall_s=wall_s)
