#!/bin/bash
#SBATCH --job-name=riasmc-tune
#SBATCH --output=slurm-%x-%A_%a.out
# Runs a riasmc-tuner plan on a Slurm cluster as job arrays, one generation after the other:
# a generation is an array of N shard tasks (each evaluates shard SLURM_ARRAY_TASK_ID of N);
# a merge job, which depends on the whole array (afterok), merges the shards and, while the
# budget is not spent, submits the next generation the same way; at the end it writes
# BEST.json and the report.
#
# Start it from the login node (not with sbatch):
#
#   riasmc-tuner tune --preset ... --budget ... --write-plan WORKDIR/plan-0.json
#   tune-slurm.sbatch submit WORKDIR/plan-0.json N WORKDIR
#
# WORKDIR must be on a file system the compute nodes share. Environment: TUNER (the
# riasmc-tuner program, default riasmc-tuner on PATH), JOBS (threads per shard, default
# SLURM_CPUS_PER_TASK or 1), SBATCH_ARGS (extra sbatch options, e.g. "-p batch -t 10").
# The partition, time limit and accounts are your cluster's: give them in SBATCH_ARGS.
set -euo pipefail
mode=${1:-}
plan=${2:-}
shards=${3:-}
work=${4:-}
tuner=${TUNER:-riasmc-tuner}
jobs=${JOBS:-${SLURM_CPUS_PER_TASK:-1}}
self=${TUNE_SLURM_SCRIPT:-$(readlink -f "$0")}
if [ -z "$mode" ] || [ -z "$plan" ] || [ -z "$shards" ] || [ -z "$work" ]; then
    sed -n '2,20p' "$self" >&2
    exit 2
fi
gen=$(basename "$plan" .json)
case "$mode" in
submit)
    mkdir -p "$work"
    export TUNER JOBS TUNE_SLURM_SCRIPT="$self"
    array=$(sbatch --parsable ${SBATCH_ARGS:-} --array=0-$((shards - 1)) \
        -o "$work/slurm-$gen-%a.out" "$self" shard "$plan" "$shards" "$work")
    array=${array%%;*}
    merge=$(sbatch --parsable ${SBATCH_ARGS:-} --dependency=afterok:"$array" \
        -o "$work/slurm-$gen-merge.out" "$self" merge "$plan" "$shards" "$work")
    echo "tune-slurm: $gen: shards job $array, merge job ${merge%%;*}"
    ;;
shard)
    i=${SLURM_ARRAY_TASK_ID:?shard runs as an array task (sbatch --array)}
    "$tuner" tune --plan "$plan" --shard "$i/$shards" --jobs "$jobs" \
        --out "$work/shard-$gen-$i.csv"
    ;;
merge)
    n=${gen#plan-}
    next="$work/plan-$((n + 1)).json"
    files=()
    for i in $(seq 0 $((shards - 1))); do files+=("$work/shard-$gen-$i.csv"); done
    "$tuner" tune --plan "$plan" --merge "${files[@]}" --write-plan "$next" \
        --out "$work/BEST.json" --report "$work/report"
    if [ -e "$next" ]; then
        "$self" submit "$next" "$shards" "$work"
    else
        echo "tune-slurm: done" > "$work/DONE"
    fi
    ;;
*)
    echo "tune-slurm: unknown mode '$mode' (submit, shard, merge)" >&2
    exit 2
    ;;
esac
