#!/usr/bin/env bash
# A real one-node Slurm on this machine (munge, slurmctld and slurmd on localhost, started here and
# stopped at the end): a project of the bundled clip goes through `weft-cli farm submit` (the fit,
# then the render in four chunks) and its frames must be byte for byte those of a render on this
# machine alone. Exits 77 (ctest: skipped) where Slurm is not installed or cannot start.
# usage: slurm_render.sh WEFT_CLI CLIP TEXTURE
set -euo pipefail
cli=$1 clip=$2 texture=$3
skip() { echo "SKIPPED: $*"; exit 77; }
for program in munged slurmctld slurmd sbatch scontrol sinfo; do
  command -v $program > /dev/null || skip "$program is not installed (Debian: munge slurmctld slurmd slurm-client)"
done
[ "$(id -u)" = 0 ] || skip "starting slurmd needs root"

work=$(mktemp -d)
pids=()
finish() {
  for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null || true; done
  wait 2> /dev/null || true
  rm -rf "$work"
}
trap finish EXIT

# munge with a key and socket of its own, so that nothing of the machine's is touched.
mkdir -p "$work/munge" "$work/state" "$work/spool"
head -c 1024 /dev/urandom > "$work/munge/munge.key"
chmod 711 "$work/munge"; chmod 400 "$work/munge/munge.key"
munged --force --foreground --key-file="$work/munge/munge.key" --socket="$work/munge/socket" \
  --pid-file="$work/munge/pid" --log-file="$work/munge/log" --seed-file="$work/munge/seed" \
  > "$work/munge/out" 2>&1 &
pids+=($!)

port=$((20000 + RANDOM % 20000))
node=$(hostname -s)
export SLURM_CONF=$work/slurm.conf
cat > "$SLURM_CONF" <<CONF
ClusterName=weft-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$work/munge/socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=weft Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
sleep 1
slurmctld -D -i -f "$SLURM_CONF" > "$work/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" > "$work/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 60); do
  if sinfo -h -o %t 2> /dev/null | grep -q idle; then break; fi
  sleep 1
done
if ! sinfo -h -o %t 2> /dev/null | grep -q idle; then
  tail -5 "$work"/slurmctld.log "$work"/slurmd.log 2> /dev/null || true
  skip "Slurm did not start here (its logs above)"
fi

# The project: a copy of the bundled clip (its fit lands in the copy), a short fit.
cp -r "$clip" "$work/clip"
cat > "$work/shot.weft" <<JSON
{"weft_project": 1, "clip": "clip", "fit": {"preset": "preview", "iterations": 40},
 "render": {"texture": {"file": "$texture", "cm_per_repeat": 30.0}}}
JSON
"$cli" farm submit "$work/shot.weft" --out "$work/farm/f.####.png" --chunk 2
status=3
for _ in $(seq 300); do
  status=0
  "$cli" farm status "$work/shot.weft" > "$work/status.txt" || status=$?
  [ $status = 3 ] || break
  sleep 1
done
cat "$work/status.txt"
if [ $status != 0 ]; then
  tail -20 "$work"/shot.farm/*.log
  echo "the farm's jobs did not complete"; exit 1
fi
grep -q "render: job [0-9]* COMPLETED (4 of 4 tasks done)" "$work/status.txt"

"$cli" render "$work/shot.weft" --out "$work/local/f.####.png" > /dev/null
(cd "$work/farm" && ls) > "$work/farm.list"
(cd "$work/local" && ls) > "$work/local.list"
diff "$work/farm.list" "$work/local.list"
[ "$(wc -l < "$work/local.list")" = 8 ]
for f in $(cat "$work/local.list"); do cmp "$work/farm/$f" "$work/local/$f"; done
echo "farm render through Slurm: the same 8 frames as one machine's"
