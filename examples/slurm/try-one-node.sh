#!/bin/bash
# Runs examples/slurm/sweep.sbatch on a real one-node Slurm cluster made on this machine
# and checks that the merged parts are byte for byte an unsharded run. Needs root on
# Debian 12 or similar (apt-get install slurm-wlm: slurmctld, slurmd, munge); it writes
# /etc/slurm/slurm.conf and starts munged, slurmctld and slurmd. Not part of CI (a bare
# machine has no Slurm); tests/sweep.rs runs the same script with the variables Slurm sets.
#
#   sudo examples/slurm/try-one-node.sh [path/to/vts]
set -euo pipefail
REPO=$(cd "$(dirname "$0")/../.." && pwd)
VTS=${1:-$REPO/target/release/vts}
command -v slurmctld >/dev/null || DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm
H=$(hostname -s)
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/munge
chown munge:munge /run/munge
if [ ! -f /etc/slurm/slurm.conf ]; then
  cat > /etc/slurm/slurm.conf <<CONF
ClusterName=vts
SlurmctldHost=$H
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
$(slurmd -C | head -1) State=UNKNOWN
PartitionName=debug Nodes=$H Default=YES MaxTime=INFINITE State=UP
CONF
fi
pgrep -x munged >/dev/null || su -s /bin/sh munge -c /usr/sbin/munged
pgrep -x slurmctld >/dev/null || slurmctld
pgrep -x slurmd >/dev/null || slurmd
sleep 3
sinfo
WORK=$(mktemp -d)
cat > "$WORK/small.toml" <<'T'
name = "small"
runs = 4
seed = 7
[[param]]
key = "people.0.position_m.1"
name = "distance_m"
uniform = [1.3, 1.6]
[[param]]
key = "people.0.skin_albedo"
grid = [0.25, 0.55]
T
"$VTS" sweep "$WORK/small.toml" --out "$WORK/whole" --quiet
JOB=$(sbatch --parsable --array=1-3 --cpus-per-task=1 --chdir="$WORK" \
  --export=ALL,SWEEP="$WORK/small.toml",OUT="$WORK/parts",VTS="$VTS" "$REPO/examples/slurm/sweep.sbatch")
sbatch --parsable --wait --dependency=afterok:"$JOB" --chdir="$WORK" \
  --wrap "$VTS sweep merge $WORK/parts --out $WORK/merged" >/dev/null
diff -r "$WORK/whole" "$WORK/merged"
echo "Slurm array job $JOB: 3 shards merged, byte for byte the unsharded run ($WORK)"
