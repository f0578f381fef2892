"""`supertwist.ray.campaign` on a local Ray cluster (`ray.init()`) equals the local campaign and
`supertwist campaign`, byte for byte in campaign.csv (and campaign.json, envelope.csv)."""

import ray

import supertwist
import supertwist.ray

SHORT = "python/tests/data/campaign_short.toml"  # 40 runs of 20 s


def test_a_ray_campaign_of_40_runs_equals_the_local_and_the_cli_campaign(cli, tmp_path):
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        assert ray.is_initialized()
        remote = supertwist.ray.campaign(SHORT, runs=40, shards=4)
    finally:
        ray.shutdown()
    local = supertwist.campaign(SHORT, runs=40)
    assert remote == local and remote.summary["runs_in_results"] == 40
    cli("campaign", SHORT, "--out", tmp_path / "cli", "-q")
    assert remote.csv == (tmp_path / "cli" / "campaign.csv").read_text()
    assert remote.json == (tmp_path / "cli" / "campaign.json").read_text()
