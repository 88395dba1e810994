#!/usr/bin/env bash
# Nightly `trasse batch` on Slurm: a job array of 4 tasks, each converting its shard of
# the drives (`--shard $SLURM_ARRAY_TASK_ID/4`, assigned by drive id) into one network
# database. Every drive is converted by exactly one task; rerun a failed task
# (`sbatch --array=<its index> examples/cluster/slurm-array.sh`) and it skips what is
# already in the database. Change the 4 in --array and --shard together;
# tests/cluster.rs checks that they agree.
#
# The database is a GeoPackage (SQLite): the tasks take turns on it through the lock
# file .network.gpkg.lock beside it, which needs a filesystem with working POSIX locks
# (a node's local disk, Lustre or GPFS with locking; not NFS without it).
#
#   sbatch examples/cluster/slurm-array.sh
#
#SBATCH --job-name=trasse-nightly
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=02:00:00
#SBATCH --output=trasse-nightly-%A_%a.log
set -euo pipefail

DRIVES=${TRASSE_DRIVES:-/data/drives}
OUT=${TRASSE_OUT:-/data/network}

exec trasse batch "$DRIVES" --out "$OUT" --db "$OUT/network.gpkg" \
  --jobs "${SLURM_CPUS_PER_TASK:-2}" --quiet --shard "$SLURM_ARRAY_TASK_ID/4" \
  --summary "$OUT/summary-shard-$SLURM_ARRAY_TASK_ID.json"
