#!/usr/bin/env bash
# The cluster path for real, on a one-node Slurm: installs Debian's
# slurm-wlm and munge when missing (as root, apt-get), writes a one-node
# slurm.conf (this host, CPUs=2, no cgroups, no accounting) in a temporary
# folder, starts munged, slurmctld and slurmd (stopped again at the end,
# whatever happens), submits the shipped docs/cluster/slurm-array.sh for a
# 2 × 2 sweep in 2 shards, waits for its merge job and checks the merged
# result byte for byte against the same sweep run unsharded. Fails (exit 1)
# and says what is missing or what failed; it never skips.
set -euo pipefail
cd "$(dirname "$0")/.."

fail() { echo "test-slurm: FAILED: $*" >&2; exit 1; }

need=()
for cmd in munged slurmctld slurmd sbatch sinfo; do
  command -v "$cmd" >/dev/null 2>&1 || need+=("$cmd")
done
if [[ ${#need[@]} -gt 0 ]]; then
  if [[ $(id -u) -ne 0 ]]; then
    fail "missing ${need[*]}: install the Debian packages slurm-wlm and munge (as root: apt-get install slurm-wlm munge)"
  fi
  echo "test-slurm: installing slurm-wlm and munge (missing: ${need[*]})"
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null 2>&1 \
    || { apt-get update >/dev/null 2>&1 && apt-get install -y --no-install-recommends slurm-wlm munge >/dev/null; } \
    || fail "apt-get could not install slurm-wlm and munge"
fi
[[ $(id -u) -eq 0 ]] || fail "a one-node Slurm with SlurmUser=root needs root (run as root)"

cargo build --locked --bin rollsim >/dev/null 2>&1 || cargo build --locked --bin rollsim
BIN=$PWD/target/debug/rollsim

WORK=$(mktemp -d /tmp/rollsim-slurm.XXXXXX)
HOST=$(hostname -s)
mkdir -p "$WORK"/{etc,state,spool,log,munge}
chmod 700 "$WORK/munge"
pids=()
cleanup() {
  local rc=$?
  for f in "$WORK/slurmd.pid" "$WORK/slurmctld.pid" "$WORK/munge/munged.pid"; do
    if [[ -s $f ]]; then kill "$(cat "$f")" 2>/dev/null || true; fi
  done
  sleep 1
  for f in "$WORK/slurmd.pid" "$WORK/slurmctld.pid" "$WORK/munge/munged.pid"; do
    if [[ -s $f ]]; then kill -9 "$(cat "$f")" 2>/dev/null || true; fi
  done
  if [[ $rc -ne 0 ]]; then
    echo "test-slurm: logs (kept in $WORK/log):" >&2
    tail -n 20 "$WORK"/log/*.log "$WORK"/out/logs/*.out 2>/dev/null >&2 || true
  else
    rm -rf "$WORK"
  fi
}
trap cleanup EXIT

# munge: its own socket, key and pid file (no system service needed).
KEY=$WORK/munge/munge.key
if [[ -r /etc/munge/munge.key ]]; then cp /etc/munge/munge.key "$KEY"; else dd if=/dev/urandom of="$KEY" bs=1024 count=1 2>/dev/null; fi
chmod 400 "$KEY"
SOCK=$WORK/munge/munge.sock
munged --force --key-file="$KEY" --socket="$SOCK" --pid-file="$WORK/munge/munged.pid" \
  --log-file="$WORK/log/munged.log" --seed-file="$WORK/munge/munged.seed" \
  || fail "munged did not start (see $WORK/log/munged.log)"
for _ in $(seq 50); do [[ -S $SOCK ]] && break; sleep 0.2; done
[[ -S $SOCK ]] || fail "munged did not open its socket $SOCK"

PORT=$((20000 + RANDOM % 20000))
export SLURM_CONF=$WORK/etc/slurm.conf
cat > "$SLURM_CONF" <<CONF
ClusterName=rollsim-test
SlurmctldHost=$HOST
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SchedulerParameters=kill_invalid_depend
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
ReturnToService=2
MpiDefault=none
NodeName=$HOST CPUs=2 State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start (see $WORK/log/slurmctld.log)"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start (see $WORK/log/slurmd.log)"
state=""
for _ in $(seq 60); do
  state=$(sinfo -h -N -o '%t' 2>/dev/null | head -n 1 || true)
  [[ $state == idle* ]] && break
  sleep 1
done
[[ $state == idle* ]] || fail "the node $HOST did not become idle (state: '${state:-no answer from slurmctld}')"
echo "test-slurm: one-node Slurm up ($HOST, slurmctld port $PORT)"

sweep=(sweep scenarios/j_turn.toml --set initial.speed_kmh=40,60 --set vehicle.h=1.2,1.8 --controller none,rac-discrete)
SHARDS=2 OUT=$WORK/out ROLLSIM=$BIN CPUS=1 WAIT=1 timeout 300 docs/cluster/slurm-array.sh "${sweep[@]}" \
  || fail "the array and merge jobs did not finish successfully"
"$BIN" "${sweep[@]}" --out "$WORK/unsharded" >/dev/null
[[ -s $WORK/out/merged/sweep.csv ]] || fail "the merge job wrote no sweep.csv"
diff -r "$WORK/out/merged" "$WORK/unsharded" >&2 \
  || fail "the merged result differs from the unsharded sweep"
n=$(ls "$WORK/out/merged" | wc -l)
echo "test-slurm: 1 passed, 0 failed: the Slurm job array (2 shards) and its merge job give the unsharded sweep's $n files byte for byte"
