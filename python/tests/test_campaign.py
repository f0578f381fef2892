"""`supertwist.campaign` and `supertwist.merge` give `supertwist campaign`'s results byte for
byte (campaign.csv, campaign.json, envelope.csv), whatever the threads or the shards, and the
shards of either side merge with the other's."""

import pickle

import numpy as np

import supertwist

SHORT = "python/tests/data/campaign_short.toml"  # 40 runs of 20 s


def test_a_campaign_is_the_cli_campaign_byte_for_byte(cli, tmp_path):
    cli("campaign", SHORT, "--out", tmp_path / "cli", "-q", "--jobs", "2")
    c = supertwist.campaign(SHORT, jobs=2)
    assert c.csv == (tmp_path / "cli" / "campaign.csv").read_text()
    assert c.json == (tmp_path / "cli" / "campaign.json").read_text()
    assert c.envelope_csv == (tmp_path / "cli" / "envelope.csv").read_text()
    assert c.scenario_toml == (tmp_path / "cli" / "scenario.toml").read_text()
    assert c.summary["runs_in_results"] == 40 and c.runs == 40 and c.shard == (1, 1)
    rec = c.records
    assert rec["index"].tolist() == list(range(40))
    assert rec["max_error_m"].dtype == np.float64 and np.all(np.isfinite(rec["max_error_m"]))
    assert list(c.to_pandas().columns) == c.csv.splitlines()[0].split(",")


def test_threads_and_shards_do_not_change_a_bit(cli, tmp_path):
    whole = supertwist.campaign(SHORT, runs=12, seed=7, jobs=1)
    assert supertwist.campaign(SHORT, runs=12, seed=7, jobs=2) == whole
    parts = [supertwist.campaign(SHORT, runs=12, seed=7, shard=(k, 3)) for k in (1, 2, 3)]
    assert [p.shard for p in parts] == [(1, 3), (2, 3), (3, 3)]
    assert supertwist.merge(parts) == whole
    assert supertwist.merge(parts[::-1]) == whole
    # Shards written by Python merge in the CLI, and the CLI's shards merge in Python.
    for k, p in enumerate(parts, 1):
        p.write(tmp_path / f"py-{k}")
        cli("campaign", SHORT, "--runs", 12, "--seed", 7, "--shard", f"{k}/3",
            "--out", tmp_path / f"cli-{k}", "-q")
    cli("campaign", "merge", *(tmp_path / f"py-{k}" for k in (1, 2, 3)),
        "--out", tmp_path / "merged")
    assert (tmp_path / "merged" / "campaign.csv").read_text() == whole.csv
    assert (tmp_path / "merged" / "campaign.json").read_text() == whole.json
    assert supertwist.merge([tmp_path / f"cli-{k}" for k in (1, 2, 3)]) == whole


def test_shards_that_do_not_make_a_campaign_are_refused():
    a = supertwist.campaign(SHORT, runs=4, shard=(1, 2))
    b = supertwist.campaign(SHORT, runs=4, seed=1, shard=(2, 2))
    for parts, message in (([a], "run 2 is missing"), ([a, a], "more than one slice"),
                           ([a, b], "not slices of one campaign: seed 0 vs 1"),
                           ([], "nothing to merge")):
        try:
            supertwist.merge(parts)
        except supertwist.CampaignError as e:
            assert message in str(e), str(e)
        else:
            raise AssertionError(f"{message}: not refused")


def test_a_campaign_and_a_scenario_pickle_exactly():
    c = supertwist.campaign(SHORT, runs=3)
    back = pickle.loads(pickle.dumps(c))
    assert back == c and back.csv == c.csv and back.json == c.json
    s = supertwist.Scenario(SHORT)
    t = pickle.loads(pickle.dumps(s))
    assert t.to_toml() == s.to_toml() and t.origin == s.origin == SHORT
    assert supertwist.campaign(t, runs=3) == c
