#!/bin/bash
# The main job (scenarios/hold_and_ramp.yaml, 13 s, rendered camera, its default) with the code of
# snapshot A then B (i14_s9b/scripts/snapshot.sh folders, each first on PYTHONPATH, so its own
# cosim and components are imported), alternating REPEATS times: summary.json per run and
# /usr/bin/time's wall / user CPU of the whole process (set-up included) with the load.
#   bash mainjob_pairs.sh A_ROOT B_ROOT OUTDIR REPEATS
set -u
a=$1; b=$2; out=$3; reps=$4
py=$(cd "$(dirname "$0")" && git rev-parse --show-toplevel)/.venv/bin/python
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MPLBACKEND=Agg
mkdir -p "$out"
for rep in $(seq 1 "$reps"); do
  for v in A B; do
    root=$a; [ "$v" = B ] && root=$b
    dir="$out/mainjob_${v}_$rep"
    ( cd "$root" && PYTHONPATH="$root" /usr/bin/time -f "%e s wall %U s user" \
        "$py" -c "from cosim.cli import main; main()" run scenarios/hold_and_ramp.yaml --out "$dir" --no-plots --quiet \
        > "$dir.log" 2>&1 )
    echo "$v $rep $(tail -1 "$dir.log") load $(cut -d' ' -f1-3 /proc/loadavg)"
  done
done
