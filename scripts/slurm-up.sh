#!/usr/bin/env bash
# Installs (if needed) and starts a one-node Slurm cluster on this machine — munged, slurmctld and
# slurmd, the node being localhost with all its cores — and waits until `sinfo` shows it idle.
# Needs root and Debian's packages. Used by .ci/run before the Slurm integration test, and usable by
# hand; `scripts/slurm-down.sh` stops it.
set -euo pipefail

if [ "$(id -u)" != 0 ]; then
  echo "slurm-up: needs root (it installs packages and starts daemons)" >&2
  exit 1
fi
if ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge > /dev/null
fi

host=$(hostname -s)
cpus=$(nproc)

# munge: its folders belong to its user; a key exists (the package makes one; make it if not).
mkdir -p /etc/munge /var/lib/munge /var/log/munge /run/munge
[ -s /etc/munge/munge.key ] || (umask 077 && dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 2> /dev/null)
chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge /run/munge
chmod 0700 /etc/munge /var/lib/munge /var/log/munge
chmod 0400 /etc/munge/munge.key
if ! munge -n 2> /dev/null | unmunge > /dev/null 2>&1; then
  runuser -u munge -- munged
fi
for _ in $(seq 50); do munge -n 2> /dev/null | unmunge > /dev/null 2>&1 && break; sleep 0.1; done
munge -n | unmunge | grep -q 'STATUS: *Success' || { echo "slurm-up: munge does not answer" >&2; exit 1; }

mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=local
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
JobCompType=jobcomp/filetxt
JobCompLoc=/var/log/slurm/jobcomp.log
ReturnToService=2
MpiDefault=none
SchedulerParameters=sched_min_interval=100000
NodeName=$host CPUs=$cpus RealMemory=4000 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

pgrep -x slurmctld > /dev/null || slurmctld
pgrep -x slurmd > /dev/null || slurmd
for _ in $(seq 100); do
  state=$(sinfo -h -N -o '%T' 2> /dev/null | head -1 || true)
  case "$state" in
    idle|mixed|allocated) echo "slurm-up: node $host ($cpus CPUs) is $state"; exit 0 ;;
    down*|drain*) scontrol update nodename="$host" state=resume 2> /dev/null || true ;;
  esac
  sleep 0.2
done
echo "slurm-up: the node never became idle (sinfo says '${state:-nothing}'); see /var/log/slurm/" >&2
exit 1
