#!/bin/bash
# Runs the job scripts beside this file on a real single-node Slurm cluster started here
# (Debian's slurm-wlm and munge: `apt install slurm-wlm munge`), and stops it after:
#   1. a 3-frame growth animation as a job array (animate.sbatch), compared byte for
#      byte with `sprig animate` on this machine;
#   2. a 4-tile render (render-tiles.sbatch) merged by a dependent job, compared with
#      the one-piece render.
# Needs root (munged and slurmd run as root here). Usage:
#   scripts/slurm/test-local-cluster.sh [SPRIG_BINARY]   (default target/release/sprig)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
sprig=$(realpath "${1:-$root/target/release/sprig}")
model=$root/examples/flowering-stem
work=$(mktemp -d /tmp/sprig-slurm.XXXXXX)
host=$(hostname -s)
cpus=$(nproc)
mkdir -p "$work"/{state,spool,log,out}
cat > "$work/slurm.conf" <<CONF
ClusterName=sprig-test
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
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
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf
munge_pid=""
cleanup() {
    scontrol shutdown >/dev/null 2>&1 || true
    sleep 1
    for f in "$work/slurmd.pid" "$work/slurmctld.pid"; do
        [ -f "$f" ] && kill "$(cat "$f")" 2>/dev/null || true
    done
    [ -n "$munge_pid" ] && kill "$munge_pid" 2>/dev/null || true
}
trap cleanup EXIT
# munge: a key of our own, a socket of our own.
mungekey --create --keyfile="$work/munge.key" --force >/dev/null 2>&1 || dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 2>/dev/null
chmod 600 "$work/munge.key"
mkdir -p /run/munge
munged --key-file="$work/munge.key" --socket=/run/munge/munge.socket.2 \
    --pid-file="$work/munged.pid" --log-file="$work/log/munged.log" --seed-file="$work/munge.seed" --force
munge_pid=$(cat "$work/munged.pid")
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 30); do
    sinfo -h -o %T 2>/dev/null | grep -qE "idle|mix|alloc" && break
    sleep 1
done
sinfo
wait_jobs() {
    for _ in $(seq 600); do
        [ -z "$(squeue -h -o %i 2>/dev/null)" ] && return 0
        sleep 1
    done
    echo "jobs did not finish" >&2; squeue; return 1
}
cd "$work/out"
# 1. Frames 1..3 as an array of 3 tasks.
SPRIG=$sprig sbatch --export=ALL --array=1-3 "$root/scripts/slurm/animate.sbatch" "$model" \
    "$work/out/array/frame%04d.png" --size 96x96
wait_jobs
"$sprig" animate "$model" -o "$work/out/local/frame%04d.png" --size 96x96 --frames 1..3 -q
for k in 1 2 3; do
    f=$(printf frame%04d.png "$k")
    cmp "$work/out/array/$f" "$work/out/local/$f"
done
echo "animation: 3 frames from a 3-task Slurm array equal sprig animate's, byte for byte"
# 2. Four tiles and a dependent merge.
jid=$(SPRIG=$sprig sbatch --parsable --export=ALL --array=1-4 "$root/scripts/slurm/render-tiles.sbatch" \
    "$model" "$work/out/parts" --size 64x48 --spp 8)
sbatch --dependency=afterok:"$jid" --export=ALL --output="$work/out/merge.out" \
    --wrap "$sprig merge $work/out/parts/tile-*.exr -o $work/out/merged.png"
wait_jobs
"$sprig" render "$model" -o "$work/out/one.png" --size 64x48 --spp 8 -q
cmp "$work/out/merged.png" "$work/out/one.png"
echo "tiles: a 4-task Slurm array merged by a dependent job equals the one-piece render, byte for byte"
echo "slurm test passed ($work)"
