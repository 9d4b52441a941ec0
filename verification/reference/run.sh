#!/bin/bash
# usage: run.sh OUTFILE NSEEDS SEED0 args...   (runs sequentially, one process at a time)
out=$1; ns=$2; s0=$3; shift 3
: > "$out"
for ((k=0;k<ns;k++)); do ./dsmc "$@" seed=$((s0+k)) >> "$out"; done
./agg.py "$out"
