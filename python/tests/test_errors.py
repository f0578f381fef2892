"""Bad scenarios raise `supertwist.ScenarioError` with the message `supertwist` prints for the
same file: every file of the hostile-input corpus, and errors of dicts and options."""

from pathlib import Path

import pytest

import supertwist

CORPUS = sorted(Path("crates/sim/tests/corpus/bad").glob("*.toml"))


def test_the_corpus_is_there():
    assert len(CORPUS) > 50


@pytest.mark.parametrize("path", [str(p) for p in CORPUS], ids=[p.stem for p in CORPUS])
def test_a_bad_file_raises_the_cli_message(cli, path):
    p = cli("scenario", "--check", path, check=False)
    assert p.returncode == 1, p.stdout
    prefix = "supertwist: error: "
    lines = p.stderr.splitlines()
    assert lines[-1].startswith(prefix), p.stderr
    with pytest.raises(supertwist.ScenarioError) as e:
        supertwist.Scenario(path)
    assert str(e.value) == lines[-1][len(prefix):]
    expected = Path(path).with_suffix(".expected").read_text().splitlines()
    for want in filter(None, (w.strip() for w in expected)):
        assert want in str(e.value)
    assert isinstance(e.value, ValueError)
    assert e.value.origin.startswith(path) or e.value.origin.startswith("scenarios/")


def test_run_and_campaign_raise_it_too():
    path = str(CORPUS[0])
    for call in (supertwist.run, supertwist.campaign, supertwist.Simulation):
        with pytest.raises(supertwist.ScenarioError):
            call(path)


def test_a_dict_error_names_the_field():
    with pytest.raises(supertwist.ScenarioError) as e:
        supertwist.Scenario({"sim": {"dt_s": -1.0}})
    assert e.value.field == "sim.dt_s"
    assert e.value.origin == "<dict>" and e.value.line == 0
    assert str(e.value).startswith("<dict>: field `sim.dt_s`: ")
    with pytest.raises(supertwist.ScenarioError, match="unknown field `dtt`"):
        supertwist.Scenario({"sim": {"dtt": 1.0}})
    with pytest.raises(supertwist.ScenarioError, match=r"field `sim.seed`: .*no TOML form"):
        supertwist.Scenario({"sim": {"seed": None}})


def test_a_toml_text_error_has_its_line():
    with pytest.raises(supertwist.ScenarioError) as e:
        supertwist.Scenario("[sim]\ndt_s = 0.0\n")
    assert str(e.value).startswith("<string>:2:")


def test_a_missing_file_and_a_wrong_type_are_named():
    with pytest.raises(supertwist.ScenarioError, match="cannot open"):
        supertwist.Scenario("no/such/file.toml")
    with pytest.raises(TypeError, match="a scenario is a path"):
        supertwist.Scenario(42)


def test_bad_options_raise_value_errors():
    sim = supertwist.Simulation({"sim": {"duration_s": 1.0}})
    with pytest.raises(ValueError, match="unknown mode `hover`"):
        sim.request_mode("hover")
    with pytest.raises(ValueError, match="roll must be finite"):
        sim.set_attitude_setpoint(float("nan"), 0.0, 0.0)
    with pytest.raises(supertwist.ScenarioError, match="duration"):
        supertwist.Simulation(None, duration_s=-1.0)
    with pytest.raises(supertwist.CampaignError, match="runs 0"):
        supertwist.campaign(None, runs=0)
    with pytest.raises(supertwist.CampaignError, match="shard 3/2"):
        supertwist.campaign(None, runs=2, shard=(3, 2))
    with pytest.raises(supertwist.MissionError):
        sim.set_mission([{"kind": "waypoint", "x": 1e9, "y": 0.0, "z": 2.0}])
    sim.finish()
    with pytest.raises(RuntimeError, match="finished"):
        sim.step()
