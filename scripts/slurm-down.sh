#!/usr/bin/env bash
# Stops the one-node Slurm cluster that scripts/slurm-up.sh started.
set -uo pipefail
scontrol shutdown 2> /dev/null || true
for _ in $(seq 50); do pgrep -x slurmctld > /dev/null || pgrep -x slurmd > /dev/null || exit 0; sleep 0.1; done
pkill -x slurmd; pkill -x slurmctld
