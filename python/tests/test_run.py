"""`supertwist.run` reproduces `supertwist run`: the same metrics, status, outcome, switches and
events as its summary.json, and the same log.csv, from a path, a TOML string or a dict."""

import csv
import json

import numpy as np
import pytest

import supertwist

# Wall-clock figures, the only keys that differ between two runs of one scenario.
WALL = {"wall_s", "steps_per_s", "total_wall_s"}


def without_wall(d):
    return {k: v for k, v in d.items() if k not in WALL}


@pytest.mark.parametrize("scenario", [None, "scenarios/forest_fire_sensors.toml"])
def test_run_reproduces_the_cli_summary(cli, tmp_path, scenario):
    args = ["run"] + ([scenario] if scenario else []) + ["--out", tmp_path / "cli", "-q",
                                                          "--log-every", "1000"]
    cli(*args)
    expected = json.loads((tmp_path / "cli" / "summary.json").read_text())
    flight = supertwist.run(scenario)
    assert flight.status == expected["status"] == "completed"
    assert without_wall(flight.metrics) == without_wall(expected["metrics"])
    assert flight.outcome == expected["outcome"]
    assert flight.switches == expected["switches"]
    assert flight.events == expected["events"]
    for key in ("steps", "end_time_s", "motor_force_limit_n", "wind_intervals", "scenario",
                "origin", "duration_s", "records_dropped", "acceptance"):
        assert flight.summary[key] == expected[key], key
    # The CLI's own keys on top of ours, and nothing else (the report's estimate errors when
    # the estimate differs from the truth).
    own = {"plant_vs_nominal", "total_wall_s"} | ({"estimate_errors"} if scenario else set())
    assert set(expected) - set(flight.summary) == own


def _first_difference(a: bytes, b: bytes) -> str:
    la, lb = a.decode().splitlines(), b.decode().splitlines()
    for i, (x, y) in enumerate(zip(la, lb)):
        if x != y:
            return f"line {i + 1} differs:\n  python: {x[:300]}\n  cli:    {y[:300]}"
    return f"python has {len(la)} lines, the CLI {len(lb)}"


def test_the_log_is_the_cli_log_csv_as_arrays(cli, tmp_path):
    scenario = "scenarios/forest_fire_sensors.toml"
    cli("run", scenario, "--out", tmp_path / "cli", "-q", "--log-every", "100")
    flight = supertwist.run(scenario, out=tmp_path / "py", log_every=100)
    cli_csv = (tmp_path / "cli" / "log.csv").read_bytes()
    py_csv = (tmp_path / "py" / "log.csv").read_bytes()
    # Compared as a flag, with the first differing line as the message: pytest's own diff of
    # two 1 MB strings takes many minutes.
    same = py_csv == cli_csv
    assert same, _first_difference(py_csv, cli_csv)
    assert ((tmp_path / "py" / "scenario.toml").read_text()
            == (tmp_path / "cli" / "scenario.toml").read_text())
    rows = list(csv.DictReader(cli_csv.decode().splitlines()))
    assert list(flight.log) == list(rows[0])
    # The always-present columns, then the estimate and sensor groups of a filter flight.
    n = len(supertwist.LOG_COLUMNS)
    assert list(flight.log)[:n] == list(supertwist.LOG_COLUMNS)
    assert {"est_x", "est_yaw", "gps_x", "baro_z", "accel_z"} <= set(list(flight.log)[n:])
    assert len(flight.log["t"]) == len(rows) == 851  # t = 0, 0.1, ..., 85 s
    for name, col in flight.log.items():
        assert isinstance(col, np.ndarray) and col.shape == (len(rows),), name
        if name == "mode":
            assert [supertwist.MODES[m] for m in col] == [r["mode"] for r in rows]
        elif col.dtype == bool:
            assert col.tolist() == [r[name] == "1" for r in rows], name
        else:
            # Exact equality, NaN equal to NaN (a sensor column before its first sample).
            np.testing.assert_array_equal(col, np.array([float(r[name]) for r in rows]), name)
    summary = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert summary["log_rows"] == 851 and summary["log_every"] == 100


def test_a_path_a_toml_text_and_a_dict_fly_the_same_flight(tmp_path):
    text = '[sim]\nduration_s = 3.0\ninitial_position_m = [0.0, 0.0, 1.5]\ninitial_mode = "gps_fixed"\n'
    path = tmp_path / "hover.toml"
    path.write_text(text)
    d = {"sim": {"duration_s": 3.0, "initial_position_m": [0, 0, 1.5],
                 "initial_mode": "gps_fixed"}}
    flights = [supertwist.run(x) for x in (path, str(path), text, d,
                                           supertwist.Scenario(d))]
    for f in flights:
        assert f.status == "completed"
        assert without_wall(f.metrics) == without_wall(flights[0].metrics)
        np.testing.assert_array_equal(f.log["z"], flights[0].log["z"])
    assert flights[0].summary["scenario"] == "hover"
    assert flights[2].summary["origin"] == "<string>"
    assert flights[3].summary["origin"] == "<dict>"


def test_a_dict_can_layer_over_a_base():
    d = {"base": "forest_fire", "name": "short", "sim": {"duration_s": 2.0}}
    s = supertwist.Scenario(d)
    assert s.name == "short" and s.duration_s == 2.0
    assert s.to_dict()["mission"]["items"] == supertwist.Scenario().to_dict()["mission"]["items"]


def test_log_every_keeps_the_last_row_and_not_the_metrics():
    every = supertwist.run({"sim": {"duration_s": 1.0}}, log_every=300)
    full = supertwist.run({"sim": {"duration_s": 1.0}})
    assert every.log["t"].tolist() == [0.0, 0.3, 0.6, 0.9, 1.0]
    assert without_wall(every.metrics) == without_wall(full.metrics)
    with pytest.raises(ValueError, match="log_every"):
        supertwist.run(None, log_every=0)


def test_to_pandas_names_the_modes():
    df = supertwist.run({"sim": {"duration_s": 0.5}}).to_pandas()
    assert list(df.columns) == list(supertwist.LOG_COLUMNS)
    assert len(df) == 501 and set(df["mode"]) == {"manual"}
