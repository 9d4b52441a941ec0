#!/usr/bin/env bash
#SBATCH --job-name=granular
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=parts/slurm-%A_%a.out
#
# A sharded granular job as a Slurm job array, and its merge.
#
# Submit from the project root (this file submits itself, then the merge):
#
#     SHARDS=16 bash cluster/slurm-array.sh audit --budget full
#     SHARDS=8  bash cluster/slurm-array.sh run scenes/thermostat-2d.toml --set replicas=64
#     SHARDS=8  bash cluster/slurm-array.sh report rrc --budget full
#
# Task K of the array runs `granular ARGS --shard K/SHARDS --out PARTS` and writes
# PARTS/part-K-of-SHARDS.granular; a merge job, submitted with
# --dependency=afterok on the whole array, runs `granular merge PARTS [--out OUT]`
# once every task has succeeded (its output: PARTS/merge-JOBID.out).
#
# `report` runs in rounds (a study's later scenes may depend on its earlier
# results: rrc runs at its measured R*): ROUNDS arrays (default 2 for report, else
# 1), each --dependency=afterok on the one before, every task reading the earlier
# rounds' parts in PARTS (a shared filesystem); a round with nothing left to run
# does nothing.
#
# Environment: SHARDS (default 4), PARTS (default parts), OUT (the merge's --out;
# default: the command's own), GRANULAR (default target/release/granular; build
# it first with `cargo build --release`), CPUS (cpus per task, default 2).
#
# N is SHARDS, never $SLURM_ARRAY_TASK_COUNT, so that a rerun of some tasks keeps
# the sharding. A task that failed: the merge job stays pending (scancel it), then
# rerun that K only, with the same SHARDS, e.g.
#     sbatch --array=5 --export=ALL,SHARDS=16,PARTS=parts,GRANULAR=target/release/granular cluster/slurm-array.sh audit --budget full
# and merge by hand: target/release/granular merge parts --out verification/reports
# Use a fresh PARTS directory for each job: the merge refuses parts of another job.
set -euo pipefail
GRANULAR=${GRANULAR:-target/release/granular}
SHARDS=${SHARDS:-4}
PARTS=${PARTS:-parts}
CPUS=${CPUS:-2}

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
    [ "$#" -gt 0 ] || { echo "usage: SHARDS=N bash $0 run|audit|plot|converge|report ARGS..." >&2; exit 2; }
    [ -x "$GRANULAR" ] || { echo "$GRANULAR: not built (cargo build --release)" >&2; exit 2; }
    mkdir -p "$PARTS"
    # The tasks get the values explicitly (some sites submit with SBATCH_EXPORT=NONE).
    ROUNDS=${ROUNDS:-$([ "$1" = report ] && echo 2 || echo 1)}
    after=""
    arrays=""
    for _ in $(seq "$ROUNDS"); do
        array=$(sbatch --parsable ${after:+--dependency="afterok:$after"} --array="0-$((SHARDS - 1))" --cpus-per-task="$CPUS" \
            --output="$PARTS/slurm-%A_%a.out" --export="ALL,GRANULAR=$GRANULAR,SHARDS=$SHARDS,PARTS=$PARTS" "$0" "$@")
        after=${array%%;*}
        arrays="$arrays $after"
    done
    merge=$(sbatch --parsable --dependency="afterok:$after" --job-name=granular-merge --cpus-per-task="$CPUS" \
        --output="$PARTS/merge-%j.out" --wrap "'$GRANULAR' merge '$PARTS' ${OUT:+--out '$OUT'}")
    echo "submitted array job(s)$arrays ($SHARDS tasks each) and merge job $merge"
    exit 0
fi

exec "$GRANULAR" "$@" --threads "${SLURM_CPUS_PER_TASK:-1}" --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" --out "$PARTS"
