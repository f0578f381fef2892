"""supertwist from Python: the quadrotor simulator, its multi-mode super-twisting sliding-mode
controller and Monte-Carlo campaigns, with gymnasium environments (``supertwist.gym``) and
Ray campaigns (``supertwist.ray``).

Every function takes a scenario as a path (``"scenarios/forest_fire.toml"``, a
``pathlib.Path``), a TOML text, a dict with the scenario file's schema (``{"sim":
{"duration_s": 10}}``; ``base = "forest_fire"`` layering included), a :class:`Scenario`, or
``None`` for the built-in forest-fire mission of the paper. A bad scenario raises
:class:`ScenarioError` whose text is the message ``supertwist`` prints for it.

Units are SI and radians, world frame ENU (x east, y north, z up), as in the Rust crates.

>>> import supertwist
>>> flight = supertwist.run({"sim": {"duration_s": 1.0}})
>>> flight.status
'completed'
>>> flight.log["z"].shape
(1001,)
"""

from __future__ import annotations

import json
import os
from typing import Any, Iterable, Optional, Union

import numpy as np

from . import _core
from ._core import (
    ESTIMATE_FIELDS,
    FOREST_FIRE_TOML,
    LOG_COLUMNS,
    STATE_FIELDS,
    CampaignError,
    MissionError,
    Scenario,
    ScenarioError,
    __version__,
    load_scenario,
)

__all__ = [
    "run",
    "Flight",
    "Simulation",
    "campaign",
    "merge",
    "Campaign",
    "Scenario",
    "load_scenario",
    "ScenarioError",
    "MissionError",
    "CampaignError",
    "LOG_COLUMNS",
    "ESTIMATE_FIELDS",
    "STATE_FIELDS",
    "MODES",
    "FOREST_FIRE_TOML",
    "__version__",
]

ScenarioLike = Union[str, "os.PathLike[str]", dict, Scenario, None]

#: The flight modes, by their stable numbers (the log's ``mode`` column holds the number).
MODES = ("manual", "altitude", "gps_fixed", "autonomous")

_FLAG_COLUMNS = frozenset({"saturated", "armed", "on_ground"})


def _log_arrays(raw: bytes, rows: int, columns: list[str]) -> dict[str, np.ndarray]:
    """The log's columns as numpy arrays: float64, the ``mode`` column as int8 (the mode's
    number, see MODES) and the 0/1 flags as bool. The float columns are read-only views of one
    buffer."""
    a = np.frombuffer(raw, dtype=np.float64).reshape(len(columns), rows)
    out: dict[str, np.ndarray] = {}
    for i, name in enumerate(columns):
        col = a[i]
        if name == "mode":
            col = col.astype(np.int8)
        elif name in _FLAG_COLUMNS:
            col = col.astype(bool)
        out[name] = col
    return out


class Flight:
    """A finished run: what ``supertwist run`` writes to ``summary.json``, with the log as
    arrays.

    Attributes:
        summary: ``summary.json`` as a dict (the CLI's keys; the CLI adds
            ``plant_vs_nominal`` and ``total_wall_s``).
        status: ``"completed"``, ``"crashed"``, ``"diverged"``, ``"flyaway"``,
            ``"io_error"`` or ``"invalid"``.
        failure: ``(t_s, cause)`` when the run did not complete, else ``None``.
        outcome: what the flight achieved: ``mission_complete``, ``landed``,
            ``items_reached``, ``items_total``, ``ended_airborne``.
        metrics: the run's metrics (``summary["metrics"]``; ``steps_per_s`` is wall-clock).
        log: dict of numpy arrays, one per column of ``log.csv``, every ``log_every``-th
            plant step and the last: ``LOG_COLUMNS``, then, where the controller's estimate
            can differ from the truth (``[estimator] kind = "ekf"`` or a sensor model on),
            the estimate (``est_x`` ...) and sensor (``gps_t`` ...) columns.
        switches, events: the run's mode switches and events, as in ``summary.json``.
    """

    def __init__(self, summary_json: str, raw_log: bytes, rows: int, columns: list[str]):
        self.summary: dict[str, Any] = json.loads(summary_json)
        self.log: dict[str, np.ndarray] = _log_arrays(raw_log, rows, columns)
        s = self.summary
        self.status: str = s["status"]
        f = s.get("failure")
        self.failure: Optional[tuple[float, str]] = (f["t_s"], f["cause"]) if f else None
        self.outcome: dict[str, Any] = s["outcome"]
        self.metrics: dict[str, Any] = s["metrics"]
        self.switches: list[dict[str, Any]] = s["switches"]
        self.events: list[dict[str, Any]] = s["events"]
        self.steps: int = s["steps"]
        self.end_time_s: float = s["end_time_s"]
        self.steps_per_s: float = s["steps_per_s"]

    @property
    def completed(self) -> bool:
        """True if the run reached its end without a failure."""
        return self.status == "completed"

    def to_pandas(self):
        """The log as a pandas DataFrame (needs pandas), the ``mode`` column as a categorical
        of the mode names."""
        import pandas as pd

        df = pd.DataFrame(self.log)
        df["mode"] = pd.Categorical.from_codes(self.log["mode"], categories=list(MODES))
        return df

    def __repr__(self) -> str:
        return (
            f"Flight(status={self.status!r}, steps={self.steps}, end_time_s={self.end_time_s}, "
            f"rows={len(self.log['t'])})"
        )


def run(scenario: ScenarioLike = None, *, out: Optional[Union[str, os.PathLike]] = None,
        log_every: int = 1) -> Flight:
    """Flies ``scenario`` end to end, as ``supertwist run`` does (its ``[sensors]``, seeded
    from ``[sim] seed``), with the GIL released, and returns the :class:`Flight`.

    Args:
        scenario: a path, TOML text, dict, :class:`Scenario` or None (the forest-fire mission).
        out: a directory to write ``log.csv``, ``summary.json`` and ``scenario.toml`` into
            (the CLI's bytes for ``log.csv`` and ``scenario.toml``; figures, the report and
            the ULog need ``supertwist run``). Created if missing; existing files are replaced.
        log_every: keep one log row every this many plant steps (the last row is always kept),
            as ``supertwist run --log-every``. The metrics do not depend on it.

    Raises:
        ScenarioError: the scenario cannot be read or is not valid (the CLI's message).
    """
    text, raw, rows, columns = _core.run(scenario, out=None if out is None else os.fspath(out),
                                         log_every=log_every)
    return Flight(text, raw, rows, columns)


def _named(values: np.ndarray, groups) -> dict[str, Any]:
    d: dict[str, Any] = {}
    for key, sl in groups:
        d[key] = values[sl].copy()
    return d


_STATE_GROUPS = (("position", slice(0, 3)), ("velocity", slice(3, 6)), ("euler", slice(6, 9)),
                 ("euler_rate", slice(9, 12)), ("rotor_speed", slice(12, 16)))
_ESTIMATE_GROUPS = (("position", slice(0, 3)), ("velocity", slice(3, 6)),
                    ("euler", slice(6, 9)), ("euler_rate", slice(9, 12)))


class Simulation(_core.Simulation):
    """One run advanced step by step: flown by the built-in controller (:meth:`step`), by a
    Python controller through rotor commands (:meth:`step_with_rotor_commands`, :meth:`fly`),
    or by Python setpoints executed by the controller's shared stack
    (:meth:`set_attitude_setpoint`, :meth:`set_position_setpoint`).

    ``Simulation(scenario=None, *, seed=None, initial_position=None, initial_yaw_deg=None,
    duration_s=None, initial_mode=None, log_every=None)``: the options override the
    scenario's ``[sim]``; with ``log_every`` the rows are kept for :meth:`finish`.

    Fast loops read :attr:`estimate_array` and :attr:`state_array`, live read-only float64
    views updated in place (layouts ``ESTIMATE_FIELDS``, ``STATE_FIELDS``); :attr:`state`
    and :attr:`estimate` are dicts of copies.
    """

    @property
    def state(self) -> dict[str, Any]:
        """The plant's true state now: position (m), velocity (m/s), euler (rad), euler_rate
        (rad/s), rotor_speed (rad/s), world ENU, on_ground, and t (s)."""
        a = self.state_array
        d = _named(a, _STATE_GROUPS)
        d["on_ground"] = bool(a[16])
        d["t"] = self.t
        return d

    @property
    def estimate(self) -> dict[str, Any]:
        """The estimate the controller sees (its sensor models): position, velocity, euler,
        euler_rate, position_valid, altitude_valid."""
        a = self.estimate_array
        d = _named(a, _ESTIMATE_GROUPS)
        d["position_valid"] = bool(a[12])
        d["altitude_valid"] = bool(a[13])
        return d

    def finish(self) -> Flight:  # type: ignore[override]
        """Ends the run where it stands and returns its :class:`Flight` (the log holds the rows
        kept with ``log_every``; empty without it)."""
        text, raw, rows, columns = super().finish()
        return Flight(text, raw, rows, columns)


class Campaign:
    """A campaign's results (or one shard's), identical to ``supertwist campaign``'s.

    Attributes:
        csv: ``campaign.csv`` (text), byte for byte the CLI's.
        json: ``campaign.json`` (text); ``summary`` is it parsed.
        envelope_csv: ``envelope.csv`` (text).
        scenario_toml: ``scenario.toml``, the base scenario as run.
        seed, runs, shard: the campaign seed S, its runs, the slice (K, N) held.
    """

    def __init__(self, raw: "_core.Campaign"):
        self._raw = raw

    csv = property(lambda self: self._raw.csv)
    json = property(lambda self: self._raw.json)
    envelope_csv = property(lambda self: self._raw.envelope_csv)
    scenario_toml = property(lambda self: self._raw.scenario_toml)
    seed = property(lambda self: self._raw.seed)
    runs = property(lambda self: self._raw.runs)
    shard = property(lambda self: self._raw.shard)
    wall_s = property(lambda self: self._raw.wall_s)
    sampled_columns = property(lambda self: self._raw.sampled_columns)

    @property
    def summary(self) -> dict[str, Any]:
        """``campaign.json`` as a dict: success rate, status and outcome counts, percentiles,
        the worst runs with their replay commands."""
        return json.loads(self._raw.json)

    @property
    def success_rate(self) -> float:
        """Fraction of the runs held that succeeded (completed, mission complete, landed)."""
        return self.summary["success_rate"]

    @property
    def records(self) -> dict[str, np.ndarray]:
        """The rows of ``campaign.csv`` as numpy arrays, one per column (NaN where a metric is
        undefined; status and cause as object arrays of str)."""
        out: dict[str, np.ndarray] = {}
        for k, v in self._raw.columns().items():
            if k in ("index", "seed"):
                out[k] = np.asarray(v, dtype=np.uint64)
            elif k in ("status", "cause"):
                out[k] = np.asarray(v, dtype=object)
            else:
                out[k] = np.asarray([np.nan if x is None else x for x in v], dtype=np.float64)
        return out

    def to_pandas(self):
        """``campaign.csv`` as a pandas DataFrame (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.records)

    def write(self, directory: Union[str, os.PathLike]) -> None:
        """Writes ``campaign.csv``, ``campaign.json``, ``envelope.csv`` and ``scenario.toml``
        into ``directory`` (a shard written so is accepted by ``supertwist campaign merge``)."""
        self._raw.write(os.fspath(directory))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Campaign):
            return NotImplemented
        return (self.csv, self.json, self.envelope_csv) == (other.csv, other.json,
                                                            other.envelope_csv)

    def __repr__(self) -> str:
        return repr(self._raw)


def campaign(scenario: ScenarioLike = None, runs: Optional[int] = None, seed: Optional[int] = None,
             jobs: Optional[int] = None, *, shard: Optional[tuple[int, int]] = None) -> Campaign:
    """Runs the Monte-Carlo campaign of the scenario's ``[campaign]`` section as
    ``supertwist campaign`` does, on ``jobs`` threads (default: one per core), the GIL
    released. Results depend only on (scenario, seed, runs): not on ``jobs`` or ``shard``.

    Args:
        runs: number of runs (default the scenario's ``campaign.runs``).
        seed: campaign seed S (default the scenario's ``campaign.seed``, 0 unless set).
        shard: ``(K, N)`` runs only slice K of N (1-based), as ``--shard K/N``; merge the
            slices with :func:`merge`.

    Raises:
        ScenarioError: a bad scenario. CampaignError: bad runs, jobs or shard.
    """
    return Campaign(_core.campaign(scenario, runs, seed, jobs, shard))


def merge(parts: Iterable[Union[Campaign, str, os.PathLike]]) -> Campaign:
    """Merges shards into the whole campaign, identical to one unsharded run: each part a
    :class:`Campaign` or the output directory of ``supertwist campaign --shard K/N`` (or of
    :meth:`Campaign.write`). Raises CampaignError when they are not the slices of one campaign
    or do not hold every run once."""
    raw = [p._raw if isinstance(p, Campaign) else os.fspath(p) for p in parts]
    return Campaign(_core.merge(raw))
