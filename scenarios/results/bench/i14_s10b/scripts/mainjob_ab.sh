#!/bin/bash
# The main job (hold_and_ramp, 13 s, ideal camera) before / after, alternating, each variant's
# `components` first on PYTHONPATH (cosim is the same): summary.json and /usr/bin/time per run.
#   bash mainjob_ab.sh BEFORE_ROOT AFTER_ROOT OUTDIR REPEATS [FIDELITY]
set -u
before=$1; after=$2; out=$3; reps=$4; fid=${5:-ideal}
wt=/work/wt/i15
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MPLBACKEND=Agg
mkdir -p "$out"
for rep in $(seq 1 "$reps"); do
  for v in before after; do
    root=$before; [ "$v" = after ] && root=$after
    dir="$out/${fid}_${v}_$rep"
    ( cd "$root" && PYTHONPATH="$root" /usr/bin/time -f "%e s wall %U s user %S s sys %M kB" \
        $wt/.venv/bin/cosim run $wt/scenarios/hold_and_ramp.yaml --out "$dir" \
        --set components.camera.parameters.fidelity=$fid --no-plots --quiet > "$dir.log" 2>&1 )
    echo "$fid $v $rep $(tail -1 "$dir.log") load $(cut -d' ' -f1-3 /proc/loadavg)"
  done
done
