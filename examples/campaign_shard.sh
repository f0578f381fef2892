#!/usr/bin/env bash
# One shard of a supertwist campaign, for a Slurm job array or a Kubernetes Indexed Job, and the
# merge of the shards once they are all done. See docs/python.md ("Clusters without Ray").
#
#   campaign_shard.sh run SCENARIO N OUTDIR [RUNS] [SEED]
#       runs shard K of N of the campaign of SCENARIO into OUTDIR/shard-K-of-N, where K is
#       $SHARD_INDEX (1-based) if set, else $SLURM_ARRAY_TASK_ID (Slurm, --array=1-N, 1-based),
#       else $JOB_COMPLETION_INDEX + 1 (a Kubernetes Indexed Job's 0-based index);
#       RUNS and SEED default to the scenario's [campaign] runs and seed.
#   campaign_shard.sh merge N OUTDIR
#       merges OUTDIR/shard-1-of-N .. OUTDIR/shard-N-of-N into OUTDIR/campaign: the same
#       campaign.csv, campaign.json and envelope.csv, byte for byte, as one unsharded
#       `supertwist campaign SCENARIO`.
#
# Every shard must see the same scenario file and write to a directory all of them share (a
# network file system, a persistent volume). Run i's seed depends only on (SEED, i): where and
# when a shard runs does not change its results. SUPERTWIST names the command (default
# `supertwist` on PATH); JOBS the threads per shard (default: one per core).
set -euo pipefail

supertwist=${SUPERTWIST:-supertwist}

usage() {
  sed -n '2,15p' "$0" >&2
  exit 2
}

shard_index() {
  if [[ -n ${SHARD_INDEX:-} ]]; then
    echo "$SHARD_INDEX"
  elif [[ -n ${SLURM_ARRAY_TASK_ID:-} ]]; then
    echo "$SLURM_ARRAY_TASK_ID"
  elif [[ -n ${JOB_COMPLETION_INDEX:-} ]]; then
    echo $((JOB_COMPLETION_INDEX + 1))
  else
    echo "campaign_shard.sh: no shard index: set SHARD_INDEX, or run in a Slurm job array" \
      "or a Kubernetes Indexed Job" >&2
    exit 2
  fi
}

case ${1:-} in
  run)
    [[ $# -ge 4 && $# -le 6 ]] || usage
    scenario=$2 n=$3 out=$4
    k=$(shard_index)
    args=(campaign "$scenario" --shard "$k/$n" --out "$out/shard-$k-of-$n" --force --quiet)
    [[ $# -ge 5 ]] && args+=(--runs "$5")
    [[ $# -ge 6 ]] && args+=(--seed "$6")
    [[ -n ${JOBS:-} ]] && args+=(--jobs "$JOBS")
    exec "$supertwist" "${args[@]}"
    ;;
  merge)
    [[ $# -eq 3 ]] || usage
    n=$2 out=$3
    dirs=()
    for ((k = 1; k <= n; k++)); do
      dirs+=("$out/shard-$k-of-$n")
    done
    exec "$supertwist" campaign merge "${dirs[@]}" --out "$out/campaign" --force
    ;;
  *)
    usage
    ;;
esac
