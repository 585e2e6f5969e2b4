#!/usr/bin/env bash
# inerterlab on a real Slurm (not a mock): one node on localhost, 2 CPUs, one partition.
# Installs Slurm and munge from Debian when absent (needs root), starts its own munged,
# slurmctld and slurmd (private socket, ports, state and logs under a temp dir), then:
#   1. a study of 240 tasks through `inerterlab slurm --jobs 4 --submit`, one array task of it
#      killed mid-run: the command names the failed index, its log and the rerun line;
#   2. the printed rerun (only the failed index, then the report job) completes the study;
#   3. its reports equal a local `inerterlab run`'s byte for byte, `plan` has nothing left, and
#      the report job computed nothing (a search beside the sweep was driven whole by one shard).
# Stops every daemon it started, however it exits. Accounting is disabled (no slurmdbd), so
# `inerterlab slurm` reads states from scontrol; its fallback is what this exercises.
set -euo pipefail
cd "$(dirname "$0")/../.."
REPO=$PWD
started=$(date +%s)
BIN=${INERTERLAB_BIN:-${CARGO_TARGET_DIR:-$REPO/target}/debug/inerterlab}
[ -x "$BIN" ] || cargo build --quiet --bin inerterlab
say() { echo "slurm test [$(( $(date +%s) - started )) s]: $*"; }

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null \
    || ! command -v sbatch >/dev/null; then
    [ "$(id -u)" = 0 ] || { echo "slurm test: Slurm is not installed and this is not root" >&2; exit 1; }
    say "installing slurm-wlm, slurmctld, slurmd, munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null
    apt-get install -y -qq --no-install-recommends slurm-wlm slurmctld slurmd munge >/dev/null
fi

W=$(mktemp -d /tmp/inerterlab-slurm.XXXXXX)
PIDS=()
cleanup() {
    local code=$?
    # Jobs of this private controller only (its own SLURM_CONF): none is left running.
    if [ -s "$W/slurmctld.pid" ]; then scancel --quiet --user "$(id -un)" 2>/dev/null || true; sleep 1; fi
    for pidfile in "$W/slurmd.pid" "$W/slurmctld.pid" "$W/munged.pid"; do
        if [ -s "$pidfile" ]; then
            local pid; pid=$(cat "$pidfile")
            kill "$pid" 2>/dev/null || true
            for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
            kill -9 "$pid" 2>/dev/null || true
        fi
    done
    for pid in "${PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
    if [ "$code" != 0 ]; then
        echo "slurm test FAILED (exit $code); logs in $W" >&2
        tail -n 20 "$W"/*.log >&2 || true
    else
        rm -rf "$W"
    fi
    exit "$code"
}
trap cleanup EXIT

mkdir -p "$W/state" "$W/spool" "$W/munge"
chmod 700 "$W/munge"
dd if=/dev/urandom of="$W/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$W/munge/munge.key"
munged --force --socket="$W/munge/munge.sock" --key-file="$W/munge/munge.key" \
    --pid-file="$W/munged.pid" --log-file="$W/munged.log" --seed-file="$W/munge/munge.seed"

export SLURM_CONF="$W/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=inerterlab-test
SlurmctldHost=localhost
AuthType=auth/munge
AuthInfo=socket=$W/munge/munge.sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16917
SlurmdPort=16918
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool
SlurmctldPidFile=$W/slurmctld.pid
SlurmdPidFile=$W/slurmd.pid
SlurmctldLogFile=$W/slurmctld.log
SlurmdLogFile=$W/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MinJobAge=600
ReturnToService=2
MpiDefault=none
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -c
slurmd -N localhost
for _ in $(seq 60); do
    sinfo -h -o %T 2>/dev/null | grep -q idle && break
    sleep 0.5
done
sinfo -h -o %T | grep -q idle || { echo "slurm test: the node never came up" >&2; exit 1; }
say "slurmctld and slurmd up ($(sinfo -h -o '%P %D %c %T'))"

# Two projects with the same study: one run locally, one on the cluster.
# 240 variable-inerter simulations of 300 s (a few seconds a shard in a debug build, long
# enough for a kill to land mid-run).
STUDY='name: cluster-sweep
title: Damping and flywheel density on a cluster
study: quarter-car
vehicle: table3
duration: 300.0
sample_rate: 10
vary:
  vehicle.suspension_damping: { from: 1000, to: 3300, step: 100 }
  inerter.variable.flywheel.density: { from: 1000, to: 10000, step: 1000 }
configurations:
  Variable: { inerter: { variable: { flywheel: table4 } } }
'
# A search beside it: one study driven whole by the shard that owns it, so that after all
# shards the report job computes nothing.
SEARCH='name: cluster-search
title: A small H2 search on a cluster
study: optimisation
vehicle: table3
configuration:
  strut:
    parallel:
      - { spring: 20000, name: k }
      - series: [ { damper: 1500, name: c }, { inerter: 10, name: b } ]
variables:
  strut.c: [100, 20000]
  strut.b: [0.1, 1000]
objectives: [ minimise h2.J1, minimise h2.J3 ]
algorithm: { nsga2: { population: 12, generations: 10, seed: 1 } }
'
for p in local cluster; do
    mkdir -p "$W/$p/experiments"
    cp -r "$REPO/experiments/presets" "$W/$p/experiments/"
    printf '%s' "$STUDY" > "$W/$p/experiments/sweep.yaml"
    printf '%s' "$SEARCH" > "$W/$p/experiments/search.yaml"
done
t0=$(date +%s)
"$BIN" run --root "$W/local" > /dev/null
say "local run: $(( $(date +%s) - t0 )) s"

cd "$W/cluster"
"$BIN" slurm --jobs 4 --submit > "$W/submit.out" 2> "$W/submit.err" &
SUBMIT=$!
PIDS+=("$SUBMIT")
job=""
for _ in $(seq 300); do
    job=$(sed -n 's/^submitted array job \([0-9]*\).*/\1/p' "$W/submit.err")
    [ -n "$job" ] && break
    sleep 0.2
done
[ -n "$job" ] || { cat "$W/submit.err" >&2; exit 1; }
say "submitted array job $job"
log=""
for _ in $(seq 600); do
    log=$(ls "$W"/cluster/cache/slurm/*/logs/"${job}_2.out" 2>/dev/null || true)
    [ -n "$log" ] && grep -q "tasks to compute" "$log" && break
    sleep 0.05
done
grep -q "shard 2/4: .* tasks to compute" "$log"
scancel --signal=KILL --full "${job}_2"
say "killed array task 2 mid-run: $(tail -n 1 "$log")"
set +e
wait "$SUBMIT"; code=$?
set -e
cat "$W/submit.out" | sed -n '/^array job/,$p'
[ "$code" = 1 ] || { echo "slurm --submit exited $code, expected 1" >&2; cat "$W/submit.err" >&2; exit 1; }
grep -q "^failed: array task 2: " "$W/submit.out"
# Killed before it finished: its log never got the shard's closing line.
! grep -q "tasks are this shard's" "$log"
[ "$(grep -c '^failed: ' "$W/submit.out")" = 1 ]
rerun=$(sed -n 's/^  \(id=.*--array=2 .*\)$/\1/p' "$W/submit.out")
[ -n "$rerun" ] || { echo "no rerun line" >&2; exit 1; }
left=$("$BIN" plan | tail -n 1)
say "after the kill: $left"
echo "$left" | grep -qv " 0 to compute"

report=$(eval "$rerun")
say "resubmitted only index 2, report job $report"
state=""
for _ in $(seq 1200); do
    state=$(scontrol show job -o "$report" | grep -o 'JobState=[A-Z_]*' | cut -d= -f2)
    case "$state" in COMPLETED|FAILED|CANCELLED|TIMEOUT) break ;; esac
    sleep 0.25
done
[ "$state" = COMPLETED ] || { echo "report job $report: $state" >&2; exit 1; }
# The shards computed everything, the search included: the report job only renders.
rlog=$(ls "$W"/cluster/cache/slurm/*/logs/report-"$report".out)
grep -q "^computed 0, reused [0-9]*$" "$rlog" || { echo "the report job computed: $(tail -n 1 "$rlog")" >&2; exit 1; }
say "report job: $(tail -n 1 "$rlog")"
"$BIN" plan | tail -n 1 | grep -q " 0 to compute"
diff -r "$W/local/reports" "$W/cluster/reports"
say "reports of the 4-shard Slurm run equal the local run's; $(ls "$W/cluster/reports" | wc -l) files"
say "passed in $(( $(date +%s) - started )) s"
