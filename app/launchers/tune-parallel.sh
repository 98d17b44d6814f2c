#!/bin/bash
# Runs a riasmc-tuner plan generation by generation with GNU parallel: every generation's
# batch is cut into N shards, run by `parallel` (local cores, or other hosts with
# --sshlogin: the hosts need riasmc-tuner and a shared folder), then merged; the merge writes
# the next generation's plan until the budget is spent, then BEST.json and the report.
#
#   tune-parallel.sh PLAN.json N WORKDIR [parallel options ...]
#
#   PLAN.json  the first plan (riasmc-tuner tune ... --write-plan PLAN.json)
#   N          shards per generation
#   WORKDIR    shards, the next plans, BEST.json and report/ go here (a shared folder when
#              other hosts run shards)
#   TUNER      the riasmc-tuner program (default: riasmc-tuner on PATH)
#   JOBS       threads per shard (default 1)
set -euo pipefail
if [ $# -lt 3 ]; then
    sed -n '2,17p' "$0" >&2
    exit 2
fi
plan=$1
shards=$2
work=$3
shift 3
tuner=${TUNER:-riasmc-tuner}
jobs=${JOBS:-1}
mkdir -p "$work"
gen=0
while :; do
    parallel --halt now,fail=1 "$@" "$tuner" tune --plan "$plan" --shard {}/"$shards" \
        --jobs "$jobs" --out "$work/shard-$gen-{}.csv" ::: $(seq 0 $((shards - 1)))
    next="$work/plan-$((gen + 1)).json"
    files=()
    for i in $(seq 0 $((shards - 1))); do files+=("$work/shard-$gen-$i.csv"); done
    "$tuner" tune --plan "$plan" --merge "${files[@]}" --write-plan "$next" \
        --out "$work/BEST.json" --report "$work/report"
    if [ ! -e "$next" ]; then
        break
    fi
    plan=$next
    gen=$((gen + 1))
done
echo "tune-parallel: done: $work/BEST.json, $work/report/report.md"
