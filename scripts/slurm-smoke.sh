#!/usr/bin/env bash
# A real one-node Slurm cluster on this machine for one campaign: munged, slurmctld and slurmd on localhost
# with a private configuration in a temporary folder, the documented array script submitted for a small
# campaign, `hil merge` over its shards, and the merged trials.csv compared with an unsharded run's.
# Everything is torn down afterwards, whatever happens. Needs root (the daemons run as root here) and
# Debian's slurm-wlm and munge (`scripts/bootstrap.sh --with-slurm`).
#   scripts/slurm-smoke.sh [SPEC] [SHARDS]
# Exit: 0 the merge equals the unsharded run; 1 it differs or a job failed; 77 skipped (no Slurm, not root).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
spec=${1:-$root/tests/harness/campaign/data/campaign_small.yaml}
shards=${2:-3}
hil=${HIL:-$root/build/bin/hil}
deadline_s=${SLURM_SMOKE_TIMEOUT_S:-600}

for tool in munged slurmctld slurmd sbatch squeue sacct scontrol; do
  if ! command -v "$tool" >/dev/null; then
    echo "slurm-smoke: skipped: $tool not installed (scripts/bootstrap.sh --with-slurm installs slurm-wlm and munge)"
    exit 77
  fi
done
if [[ $(id -u) -ne 0 ]]; then echo "slurm-smoke: skipped: the private cluster's daemons need root"; exit 77; fi
[[ -x $hil ]] || { echo "slurm-smoke: $hil not built (scripts/bootstrap.sh)" >&2; exit 1; }

work=$(mktemp -d "${TMPDIR:-/tmp}/hil-slurm-XXXXXX")
pids=()
teardown() {
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  rm -rf "$work"
}
trap teardown EXIT

# Two free TCP ports for slurmctld and slurmd, chosen by the system.
read -r ctld_port slurmd_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')

mkdir -p "$work"/{munge,state,spool,log,jobs}
chmod 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
munged --key-file="$work/munge/munge.key" --socket="$work/munge/munge.socket" --pid-file="$work/munge/munged.pid" \
       --log-file="$work/log/munged.log" --seed-file="$work/munge/munged.seed" --foreground --force \
       > "$work/log/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [[ -S $work/munge/munge.socket ]] && break; sleep 0.1; done
[[ -S $work/munge/munge.socket ]] || { echo "slurm-smoke: munged did not start ($work/log/munged.log)" >&2; cat "$work/log/munged.log" >&2; exit 1; }

cpus=$(nproc)
export SLURM_CONF=$work/slurm.conf
cat > "$SLURM_CONF" <<CONF
ClusterName=hilsmoke
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=hilnode NodeAddr=127.0.0.1 NodeHostname=localhost CPUs=$cpus State=UNKNOWN
PartitionName=smoke Nodes=hilnode Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -D -f "$SLURM_CONF" -i > "$work/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N hilnode > "$work/log/slurmd.out" 2>&1 &
pids+=($!)
up=0
for _ in $(seq 100); do
  if sinfo -h -N -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then up=1; break; fi
  sleep 0.2
done
if [[ $up -ne 1 ]]; then
  echo "slurm-smoke: the node did not come up; logs:" >&2
  tail -n 20 "$work"/log/*.log "$work"/log/*.out >&2 || true
  exit 1
fi
echo "slurm-smoke: one-node cluster up (slurmctld :$ctld_port, slurmd :$slurmd_port, $cpus CPUs)"

# The documented array script, submitted from the project's root as a user would.
out_root=$work/jobs/campaign
job=$(cd "$root" && sbatch --parsable --array=0-$((shards - 1)) --output="$work/jobs/task-%a.log" \
        scripts/slurm/campaign-array.sbatch "$spec" "$out_root")
echo "slurm-smoke: submitted array job $job ($shards tasks)"
start=$SECONDS
while squeue -h -j "$job" 2>/dev/null | grep -q .; do
  if ((SECONDS - start > deadline_s)); then
    echo "slurm-smoke: the array did not finish within $deadline_s s" >&2
    scancel "$job" || true
    exit 1
  fi
  sleep 1
done
failed=0
for ((k = 0; k < shards; k++)); do
  if [[ ! -f $out_root/shard-$k/trials.csv ]]; then
    echo "slurm-smoke: task $k left no trials.csv; its log:" >&2
    cat "$work/jobs/task-$k.log" >&2 || true
    failed=1
  fi
done
((failed == 0)) || exit 1
for ((k = 0; k < shards; k++)); do
  echo "slurm-smoke: task $k ran $(($(wc -l < "$out_root/shard-$k/trials.csv") - 1)) trials"
done
echo "slurm-smoke: $shards tasks done in $((SECONDS - start)) s"

"$hil" merge "$spec" "$out_root"/shard-* --out "$out_root/merged" > "$work/jobs/merge.log" || { cat "$work/jobs/merge.log" >&2; exit 1; }
"$hil" campaign "$spec" -j 2 --out "$work/jobs/unsharded" > "$work/jobs/unsharded.log" 2>&1 || { cat "$work/jobs/unsharded.log" >&2; exit 1; }
if cmp -s "$out_root/merged/trials.csv" "$work/jobs/unsharded/trials.csv"; then
  echo "slurm-smoke: merged trials.csv equals the unsharded run's ($(($(wc -l < "$work/jobs/unsharded/trials.csv") - 1)) trials)"
  exit 0
fi
echo "slurm-smoke: merged trials.csv differs from the unsharded run's:" >&2
diff "$out_root/merged/trials.csv" "$work/jobs/unsharded/trials.csv" | head -20 >&2
exit 1
