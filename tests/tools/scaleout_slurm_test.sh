#!/usr/bin/env bash
# The Slurm way out, against a real single-node Slurm: munged, slurmctld and slurmd (Debian's
# munge and slurm-wlm) are started on this host in a temporary folder with their own key, socket
# and ports, and stopped (by pid) when the test ends. `experiment --emit-slurm` writes an sbatch
# array over the experiment's commands; the array is submitted and waited for; `collect` then
# gives the CSV `experiment` itself writes for the same runs. Then a longer array task is requeued
# while it trains (as a preemption would) and must continue from its checkpoint: it ends with the
# same scores as a run never stopped. Exit 77 (skipped) only when the programs are not installed.
set -euo pipefail
sim=$1
root=$2
for program in munged munge slurmctld slurmd sbatch squeue scontrol sinfo; do
  command -v "$program" > /dev/null || {
    echo "skipped: $program is not installed (apt-get install slurm-wlm munge)"
    exit 77
  }
done
if [ "$(id -u)" != 0 ]; then
  echo "skipped: slurmd runs jobs as their users and must be started as root"
  exit 77
fi
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$root"
mkdir -p "$root"
# The daemons' files: a short path (the munge socket's name must fit a sockaddr_un).
daemons=$(mktemp -d -t rls-slurm.XXXXXX)
pids=()
stop_daemons() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  if [ -f "$daemons/munged.pid" ]; then kill "$(cat "$daemons/munged.pid")" 2>/dev/null || true; fi
  sleep 0.5
  rm -rf "$daemons"
}
trap stop_daemons EXIT
mkdir -p "$daemons/state" "$daemons/spool"
chmod 700 "$daemons"
head -c 1024 /dev/urandom > "$daemons/munge.key"
chmod 600 "$daemons/munge.key"
munged --force --key-file="$daemons/munge.key" --socket="$daemons/munge.socket" \
  --pid-file="$daemons/munged.pid" --log-file="$daemons/munged.log" \
  --seed-file="$daemons/munged.seed" || fail "munged did not start"
host=$(hostname -s)
port=$((20000 + RANDOM % 20000))
cat > "$daemons/slurm.conf" <<CONF
ClusterName=rlstest
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
CredType=cred/munge
# cred_expire: a requeued job waits this long (default 120 s) before it may start again.
AuthInfo=socket=$daemons/munge.socket,cred_expire=10
SlurmUser=$(id -un)
SlurmdUser=root
StateSaveLocation=$daemons/state
SlurmdSpoolDir=$daemons/spool
SlurmctldPidFile=$daemons/slurmctld.pid
SlurmdPidFile=$daemons/slurmd.pid
SlurmctldLogFile=$daemons/slurmctld.log
SlurmdLogFile=$daemons/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
KillWait=30
$(slurmd -C | head -1) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$daemons/slurm.conf
slurmctld -D > "$daemons/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D > "$daemons/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 1 100); do
  sinfo -h -o %T 2>/dev/null | grep -q idle && break
  sleep 0.2
done
sinfo -h -o %T | grep -q idle || fail "the node did not come up: $(tail -5 "$daemons/slurmd.log")"

tiny=(fig4 --grid 5 --seeds 2 --epochs 2 --steps-per-epoch 300 --replay-start 100)
out=$("$sim" experiment "${tiny[@]}" --emit-slurm "$root/fig4.sbatch" --out "$root/cluster/fig4")
grep -q "an array of 4 tasks" <<< "$out" || fail "emit-slurm: $out"
grep -q '^#SBATCH --array=1-4$' "$root/fig4.sbatch" || fail "no array line"
timeout 600 sbatch --wait "$root/fig4.sbatch" > /dev/null ||
  fail "the array failed: $(cat "$root"/cluster/fig4/slurm-*.out)"
out=$("$sim" experiment collect "$root/cluster/fig4")
grep -q '4 of 4 runs finished' <<< "$out" || fail "collect: $out"
"$sim" experiment "${tiny[@]}" --jobs 2 --out "$root/reference/fig4" > "$root/reference.log"
diff "$root/reference/fig4/fig4.csv" "$root/cluster/fig4/fig4.csv" || fail "CSV differs"

# Preemption: a requeued task continues from its checkpoint.
long=(fig4 --grid 5 --seeds 1 --epochs 6 --steps-per-epoch 300 --replay-start 100)
"$sim" experiment "${long[@]}" --emit-slurm "$root/long.sbatch" --out "$root/preempt/long" > /dev/null
job=$(sbatch --parsable "$root/long.sbatch")
run=$root/preempt/long/shaping/seed1
for _ in $(seq 1 600); do
  [ -f "$run/scores.csv" ] && [ "$(wc -l < "$run/scores.csv")" -ge 3 ] && break
  sleep 0.1
done
[ "$(wc -l < "$run/scores.csv")" -ge 3 ] || fail "task 1 did not start training"
scontrol requeue "${job}_1"
for _ in $(seq 1 1200); do
  [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
  sleep 0.5
done
[ -z "$(squeue -h -j "$job")" ] || fail "the array did not finish"
grep -q '"resumed": true' "$run/summary.json" || fail "task 1 was not resumed after the requeue"
grep -q '"epochs_completed": 6,' "$run/summary.json" || fail "task 1 did not finish"
"$sim" train --grid 5 --shaping on --target-update adaptive --seed 1 --epochs 6 \
  --steps-per-epoch 300 --replay-start 100 --quiet --out "$root/straight"
diff <(cut -d, -f1-8 "$root/straight/scores.csv") <(cut -d, -f1-8 "$run/scores.csv") ||
  fail "the requeued run's scores differ from a run never stopped"
echo "scale-out with a Slurm job array: ok"
