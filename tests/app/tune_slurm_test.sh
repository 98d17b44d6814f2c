#!/bin/bash
# The Slurm launcher (app/launchers/tune-slurm.sbatch) on a real single-node Slurm that this
# test starts itself (munged, slurmctld, slurmd with a configuration in a scratch folder),
# then the GNU parallel launcher: a small two-generation NSGA-II search is cut into shards,
# run as job arrays chained by dependencies (Slurm) or by parallel, merged generation by
# generation, and the result must equal the one-process run row for row. Everything started
# here is stopped by its PID at the end. Exit 77 (skipped) with the reason when the daemons
# cannot start on this machine.
#
#   tune_slurm_test.sh BIN_DIR SOURCE_DIR
set -u
bin=$1
src=$2
tuner=$bin/riasmc-tuner
scratch=$(mktemp -d /tmp/riasmc-slurm-test.XXXXXX)
pids=()
skip() {
    echo "SKIPPED: $*"
    cleanup
    exit 77
}
fail() {
    echo "FAIL: $*"
    for f in "$scratch"/*.log "$scratch"/work/slurm-*.out; do
        [ -f "$f" ] && { echo "--- $f"; tail -20 "$f"; }
    done
    cleanup
    exit 1
}
cleanup() {
    for f in "$scratch/slurmd.pid" "$scratch/slurmctld.pid" "$scratch/munged.pid"; do
        if [ -f "$f" ]; then
            pid=$(cat "$f")
            kill "$pid" 2>/dev/null
            for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
            kill -9 "$pid" 2>/dev/null
        fi
    done
    rm -rf "$scratch"
}
trap 'cleanup; exit 1' INT TERM

search=(tune --preset sma-setpoint-500g --budget 16 --population 8 --variations 1 --rescore 1
        --seed 5 --set scenario.duration_s=4 --set scenario.metrics_from_s=1)

# The reference: one process.
"$tuner" "${search[@]}" --jobs 2 --out "$scratch/one.json" --report "$scratch/one" > /dev/null 2>&1 ||
    fail "the one-process tune failed"

# --- GNU parallel (local cores) ---
if command -v parallel > /dev/null; then
    mkdir -p "$scratch/par"
    "$tuner" "${search[@]}" --write-plan "$scratch/par/plan-0.json" > /dev/null || fail "write-plan"
    TUNER=$tuner "$src/app/launchers/tune-parallel.sh" "$scratch/par/plan-0.json" 3 "$scratch/par" -j 2 \
        > "$scratch/parallel.log" 2>&1 || fail "tune-parallel.sh failed"
    cmp "$scratch/one/evaluations.csv" "$scratch/par/report/evaluations.csv" ||
        fail "GNU parallel: the merged evaluations differ from the one-process run"
    cmp "$scratch/one.json" "$scratch/par/BEST.json" || fail "GNU parallel: BEST.json differs"
    echo "GNU parallel launcher: 2 generations x 3 shards, merged rows equal the one-process run"
else
    fail "GNU parallel is not installed (quickstart's PACKAGES has it)"
fi

# --- Slurm ---
for p in munged slurmctld slurmd sbatch squeue sinfo; do
    command -v "$p" > /dev/null || skip "$p is not installed (Debian slurm-wlm, munge)"
done
[ "$(id -u)" = 0 ] || skip "the single-node Slurm of this test runs as root (SlurmUser=root)"
host=$(hostname -s)
mkdir -p "$scratch/state" "$scratch/spool" "$scratch/work"
head -c 1024 /dev/urandom > "$scratch/munge.key"
chmod 0400 "$scratch/munge.key"
munged --force --key-file="$scratch/munge.key" --socket="$scratch/munge.socket" \
    --pid-file="$scratch/munged.pid" --log-file="$scratch/munged.log" \
    --seed-file="$scratch/munged.seed" > "$scratch/munged.start.log" 2>&1 ||
    skip "munged does not start here: $(tail -2 "$scratch/munged.start.log")"
port=$((20000 + RANDOM % 20000))
cat > "$scratch/slurm.conf" <<CONF
ClusterName=riasmctest
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$scratch/munge.socket
CredType=cred/munge
StateSaveLocation=$scratch/state
SlurmdSpoolDir=$scratch/spool
SlurmctldPidFile=$scratch/slurmctld.pid
SlurmdPidFile=$scratch/slurmd.pid
SlurmctldLogFile=$scratch/slurmctld.log
SlurmdLogFile=$scratch/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
NodeName=$host CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$scratch/slurm.conf
slurmctld > "$scratch/slurmctld.start.log" 2>&1 || skip "slurmctld does not start: $(tail -2 "$scratch/slurmctld.start.log")"
slurmd > "$scratch/slurmd.start.log" 2>&1 || skip "slurmd does not start: $(tail -2 "$scratch/slurmd.start.log")"
up=0
for _ in $(seq 120); do
    if sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)'; then up=1; break; fi
    sleep 0.5
done
[ $up = 1 ] || skip "the Slurm node did not come up within 60 s: $(sinfo 2>&1 | tail -2)"

"$tuner" "${search[@]}" --write-plan "$scratch/work/plan-0.json" > /dev/null || fail "write-plan"
TUNER=$tuner JOBS=1 "$src/app/launchers/tune-slurm.sbatch" submit "$scratch/work/plan-0.json" 3 \
    "$scratch/work" > "$scratch/submit.log" 2>&1 || fail "submit: $(cat "$scratch/submit.log")"
done=0
for _ in $(seq 600); do   # a loaded machine: up to 5 minutes
    [ -e "$scratch/work/DONE" ] && { done=1; break; }
    sleep 0.5
done
[ $done = 1 ] || fail "the Slurm chain did not finish within 5 minutes: $(squeue 2>&1 | tail -5)"
[ -e "$scratch/work/plan-1.json" ] || fail "the second generation was not planned"
cmp "$scratch/one/evaluations.csv" "$scratch/work/report/evaluations.csv" ||
    fail "Slurm: the merged evaluations differ from the one-process run"
cmp "$scratch/one.json" "$scratch/work/BEST.json" || fail "Slurm: BEST.json differs"
arrays=$(ls "$scratch"/work/slurm-plan-*-[0-9].out 2>/dev/null | wc -l)
[ "$arrays" = 6 ] || fail "expected 6 array tasks (2 generations x 3), found $arrays"
echo "Slurm launcher: 2 generations x 3 array tasks, chained by afterok, merged rows equal the one-process run"
cleanup
exit 0
