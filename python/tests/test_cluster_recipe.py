"""examples/campaign_shard.sh, the shard script of the Slurm job-array and Kubernetes
Indexed-Job recipes (docs/python.md): shards indexed the Slurm way (1-based), the Kubernetes
way (0-based) and by hand, then merged, give the campaign byte for byte."""

import os
import subprocess

import supertwist

SHORT = "python/tests/data/campaign_short.toml"


def test_sharded_by_index_variables_and_merged_it_is_the_campaign(cli, tmp_path):
    exe = cli("--version").args[0]
    out = tmp_path / "out"
    index_env = [{"SLURM_ARRAY_TASK_ID": "1"}, {"JOB_COMPLETION_INDEX": "1"},
                 {"SHARD_INDEX": "3"}]
    for env in index_env:
        e = {k: v for k, v in os.environ.items()
             if k not in ("SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX", "SHARD_INDEX")}
        e.update(env, SUPERTWIST=exe)
        subprocess.run(["bash", "examples/campaign_shard.sh", "run", SHORT, "3", out, "10", "5"],
                       env=e, check=True, capture_output=True)
    assert sorted(p.name for p in out.iterdir()) == [f"shard-{k}-of-3" for k in (1, 2, 3)]
    subprocess.run(["bash", "examples/campaign_shard.sh", "merge", "3", out],
                   env={**os.environ, "SUPERTWIST": exe}, check=True, capture_output=True)
    whole = supertwist.campaign(SHORT, runs=10, seed=5)
    assert (out / "campaign" / "campaign.csv").read_text() == whole.csv
    assert (out / "campaign" / "campaign.json").read_text() == whole.json
    missing = subprocess.run(["bash", "examples/campaign_shard.sh", "run", SHORT, "3", out],
                             env={"PATH": os.environ["PATH"], "SUPERTWIST": exe},
                             capture_output=True, text=True)
    assert missing.returncode == 2 and "no shard index" in missing.stderr
