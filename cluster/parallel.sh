#!/usr/bin/env bash
# A sharded granular job with GNU parallel, then its merge: on one workstation, or
# over ssh with a shared filesystem (add --sshlogin HOSTS --workdir . to the
# parallel line; each host needs the same build; without a shared filesystem add
# --return "$PARTS/part-{}-*.granular" so the parts come back for the merge).
#
#     SHARDS=8 JOBS=2 bash cluster/parallel.sh audit --budget full
#     SHARDS=4 bash cluster/parallel.sh run scenes/thermostat-2d.toml --set replicas=16
#     SHARDS=8 bash cluster/parallel.sh report rrc --budget full --out parts   # in rounds
#
# `report` runs in rounds (a study's later scenes may depend on its earlier
# results: rrc runs at its measured R*): ROUNDS (default 2 for report, else 1)
# passes of the shards, each reading the earlier rounds' parts in PARTS; a round
# with nothing left to run does nothing.
# Environment: SHARDS (default 4), JOBS (shards at once, default the core count),
# PARTS (default parts), OUT (the merge's --out; default: the command's own),
# GRANULAR (default target/release/granular). A failed shard K: rerun
#     target/release/granular ARGS --shard K/SHARDS --out parts
# and merge again: target/release/granular merge parts
set -euo pipefail
GRANULAR=${GRANULAR:-target/release/granular}
SHARDS=${SHARDS:-4}
JOBS=${JOBS:-$(nproc)}
PARTS=${PARTS:-parts}
[ "$#" -gt 0 ] || { echo "usage: SHARDS=N bash $0 run|audit|plot|converge|report ARGS..." >&2; exit 2; }
ROUNDS=${ROUNDS:-$([ "$1" = report ] && echo 2 || echo 1)}
mkdir -p "$PARTS"
for _ in $(seq "$ROUNDS"); do
    seq 0 $((SHARDS - 1)) | parallel --will-cite --halt now,fail=1 -j "$JOBS" -q \
        "$GRANULAR" "$@" --threads 1 --shard "{}/$SHARDS" --out "$PARTS"
done
"$GRANULAR" merge "$PARTS" ${OUT:+--out "$OUT"}
