#!/usr/bin/env bash
# A sharded granular job with GNU parallel, then its merge: on one workstation, or
# over ssh with a shared filesystem (add --sshlogin HOSTS --workdir . to the
# parallel line; each host needs the same build; without a shared filesystem add
# --return "$PARTS/part-{}-*.granular" so the parts come back for the merge).
#
#     SHARDS=8 JOBS=2 bash cluster/parallel.sh audit --budget full
#     SHARDS=4 bash cluster/parallel.sh run scenes/thermostat-2d.toml --set replicas=16
#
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
[ "$#" -gt 0 ] || { echo "usage: SHARDS=N bash $0 run|audit|plot|converge ARGS..." >&2; exit 2; }
mkdir -p "$PARTS"
seq 0 $((SHARDS - 1)) | parallel --will-cite --halt now,fail=1 -j "$JOBS" -q \
    "$GRANULAR" "$@" --threads 1 --shard "{}/$SHARDS" --out "$PARTS"
"$GRANULAR" merge "$PARTS" ${OUT:+--out "$OUT"}
