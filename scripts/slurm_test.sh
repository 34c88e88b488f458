#!/usr/bin/env bash
# A real single-node Slurm cluster runs a georay plan as a job array and the merge must equal the
# single-process colorize output byte for byte. Installs slurm-wlm + munge (Debian) when missing,
# starts munged, slurmctld and slurmd with a throwaway configuration, and stops them at the end
# (also on failure). Needs root. Time limit: SLURM_TEST_TIMEOUT_S (default 300) for the array.
# Usage: scripts/slurm_test.sh [GEORAY_BINARY]   (default target/release/georay, built if missing)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
GEORAY=${1:-$ROOT/target/release/georay}
LIMIT_S=${SLURM_TEST_TIMEOUT_S:-300}
fail() { echo "slurm_test: FAILED: $*" >&2; exit 1; }
[ "$(id -u)" = 0 ] || fail "needs root (it starts munged, slurmctld and slurmd)"
start=$(date +%s)
if [ ! -x "$GEORAY" ]; then cargo build --release --bin georay || fail "cargo build"; fi
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y slurm-wlm munge >/tmp/slurm_test_apt.log 2>&1 \
        || { apt-get update >/dev/null 2>&1 && DEBIAN_FRONTEND=noninteractive apt-get install -y slurm-wlm munge >/tmp/slurm_test_apt.log 2>&1; } \
        || fail "apt-get install slurm-wlm munge (see /tmp/slurm_test_apt.log)"
fi
WORK=$(mktemp -d /tmp/georay_slurm.XXXXXX)
chmod 755 "$WORK"
CONF=$WORK/etc
mkdir -p "$CONF" "$WORK/spool/ctld" "$WORK/spool/d" "$WORK/log" "$WORK/run"
chmod 1777 "$WORK/run" "$WORK/log" # munged runs as the munge user and writes its pid file here
export SLURM_CONF=$CONF/slurm.conf
# Stop the daemons this script started (by their pid files), then remove the work folder unless
# the run failed (SLURM_TEST_KEEP=1 keeps it always).
stop() {
    local rc=$?
    for name in slurmd slurmctld munged; do
        if [ -f "$WORK/run/$name.pid" ]; then
            kill "$(cat "$WORK/run/$name.pid")" 2>/dev/null || true
        fi
    done
    sleep 1
    if [ "$rc" = 0 ] && [ "${SLURM_TEST_KEEP:-0}" != 1 ]; then rm -rf "$WORK"; else echo "slurm_test: logs and outputs kept in $WORK" >&2; fi
}
trap stop EXIT
# munge: a fresh key, its own socket and pid file (no systemd here).
mkdir -p /etc/munge /var/lib/munge /var/log/munge /run/munge
[ -s /etc/munge/munge.key ] || dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge /run/munge 2>/dev/null || true
chmod 400 /etc/munge/munge.key
SOCKET=/run/munge/munge.socket.2
if ! munge -n -S "$SOCKET" >/dev/null 2>&1; then
    runuser -u munge -- munged --pid-file="$WORK/run/munged.pid" -S "$SOCKET" -f 2>"$WORK/log/munged.err" \
        || munged --force --pid-file="$WORK/run/munged.pid" -S "$SOCKET" -f \
        || fail "munged did not start ($(cat "$WORK/log/munged.err"))"
fi
munge -n -S "$SOCKET" | unmunge -S "$SOCKET" >/dev/null || fail "munge round trip"
HOST=$(hostname)
CPUS=$(nproc)
MEM_MB=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))
cat >"$SLURM_CONF" <<CONF
ClusterName=georaytest
SlurmctldHost=$HOST
AuthType=auth/munge
AuthInfo=socket=$SOCKET
CryptoType=crypto/munge
SlurmUser=root
SlurmdUser=root
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
StateSaveLocation=$WORK/spool/ctld
SlurmdSpoolDir=$WORK/spool/d
SlurmctldPidFile=$WORK/run/slurmctld.pid
SlurmdPidFile=$WORK/run/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
NodeName=$HOST CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=30 State=UP
CONF
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start (see $WORK/log/slurmctld.log)"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start (see $WORK/log/slurmd.log)"
for _ in $(seq 1 30); do
    sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && break
    sleep 1
done
sinfo -h -o %T | grep -qE '^(idle|mixed|allocated)' || fail "node not idle: $(sinfo 2>&1) (logs in $WORK/log)"

# A small corridor, planned into 7 tiles over 4 tasks (short colorize windows so each tile reads
# only part of it), and the single-process reference with the same settings.
SIM=$WORK/sim
"$GEORAY" sim --length-m 50 --no-kitti --image-size-px 320 200 --out "$SIM" >/dev/null || fail "georay sim"
WIN=(--time-window-s 0.4 --occluder-window-s 0.2 --chunk-points 20000)
"$GEORAY" colorize "$SIM/project.toml" --out "$WORK/single.laz" --backend cpu "${WIN[@]}" >/dev/null 2>&1 \
    || fail "single-process colorize"
mkdir -p "$WORK/job"
"$GEORAY" plan "$SIM/project.toml" --tile-m 6 --buffer-m 2 --tasks 4 "${WIN[@]}" --out "$WORK/job/plan.json" \
    || fail "georay plan"
TASKS=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['tasks']))" "$WORK/job/plan.json")
[ "$TASKS" -ge 4 ] || fail "plan has $TASKS tasks, expected >= 4"
cd "$WORK/job"
JOB=$(GEORAY=$GEORAY GEORAY_BACKEND=cpu sbatch --parsable --export=ALL --array=0-$((TASKS - 1)) \
    "$ROOT/deploy/slurm/georay_shard.sbatch" "$WORK/job/plan.json") || fail "sbatch"
echo "slurm_test: job array $JOB with $TASKS tasks submitted"
deadline=$(( $(date +%s) + LIMIT_S ))
while squeue -h -j "$JOB" 2>/dev/null | grep -q .; do
    [ "$(date +%s)" -lt "$deadline" ] || { scancel "$JOB"; fail "job array $JOB not done after ${LIMIT_S} s: $(squeue -j "$JOB")"; }
    sleep 2
done
cd "$ROOT"
"$GEORAY" status "$WORK/job/plan.json" | head -1
for out in "$WORK"/job/georay-shard-*.out; do
    grep -q "colorized" "$out" || fail "task output $out: $(cat "$out")"
done
"$GEORAY" merge "$WORK/job/plan.json" --out "$WORK/merged.laz" || fail "georay merge ($(cat "$WORK"/job/georay-shard-*.out))"
cmp "$WORK/single.laz" "$WORK/merged.laz" || fail "merged Slurm output differs from single-process colorize"
echo "slurm_test: OK: $TASKS array tasks merged byte-identical to single-process colorize in $(( $(date +%s) - start )) s"
