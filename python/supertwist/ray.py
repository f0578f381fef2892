"""Campaigns over a Ray cluster: ``supertwist.ray.campaign`` runs the shards of a campaign as
Ray tasks and merges them, with results identical to one local campaign (and to ``supertwist
campaign``): the same ``campaign.csv``, ``campaign.json`` and ``envelope.csv``, byte for byte.

Run i's seed derives from (campaign seed, i) only, so where and in which order the shards run
does not change a bit. The scenario travels to the workers as its resolved TOML (no file is
needed on them).

For Slurm job arrays and Kubernetes Indexed Jobs without Ray, see ``docs/python.md`` and
``examples/campaign_shard.sh``.
"""

from __future__ import annotations

from typing import Optional

import ray as _ray

import supertwist

__all__ = ["campaign"]


def _shard(scenario: supertwist.Scenario, runs: int, seed: Optional[int], jobs: int,
           shard: tuple[int, int]) -> supertwist.Campaign:
    return supertwist.campaign(scenario, runs, seed, jobs, shard=shard)


def campaign(scenario: supertwist.ScenarioLike = None, runs: Optional[int] = None,
             shards: Optional[int] = None, seed: Optional[int] = None, *,
             jobs_per_shard: int = 1) -> supertwist.Campaign:
    """Runs the campaign of ``scenario`` (see :func:`supertwist.campaign`) as ``shards`` Ray
    tasks (default: one per CPU of the cluster, at most one per run), each on
    ``jobs_per_shard`` threads (and as many Ray CPUs), and merges them.

    Uses the Ray connection of the process, or starts one with ``ray.init()`` (a local
    cluster, or the cluster of ``RAY_ADDRESS``) if there is none.

    Raises:
        ScenarioError: a bad scenario (raised here, before any task starts).
        CampaignError: bad runs, seed or shards.
    """
    sc = supertwist.Scenario(scenario)
    runs = sc.campaign_runs if runs is None else int(runs)
    if not _ray.is_initialized():
        _ray.init()
    if shards is None:
        cpus = int(_ray.cluster_resources().get("CPU", 1))
        shards = max(1, min(runs, cpus // max(1, jobs_per_shard)))
    if shards < 1:
        raise supertwist.CampaignError(f"shards {shards}: expected at least 1")
    task = _ray.remote(num_cpus=jobs_per_shard)(_shard)
    ref = _ray.put(sc)
    parts = _ray.get([task.remote(ref, runs, seed, jobs_per_shard, (k, shards))
                      for k in range(1, shards + 1)])
    return supertwist.merge(parts)
