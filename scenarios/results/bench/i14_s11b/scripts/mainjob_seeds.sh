#!/bin/bash
# The main job (hold_and_ramp, 13 s, the default rendered camera) before / after, interleaved per
# camera seed (before, after, next seed ...), each variant's `components` first on PYTHONPATH (cosim
# and the scenario file are this worktree's): summary.json and /usr/bin/time per run.
#   bash mainjob_seeds.sh BEFORE_ROOT AFTER_ROOT OUTDIR "SEEDS" [FIDELITY]
# Optional environment: VARIANTS (default "before after": which to run), EXTRA (one more --set
# KEY=VALUE for every run, e.g. a round-off bump of a parameter), TAG (suffix of the run folders).
set -u
before=$1; after=$2; out=$3; seeds=$4; fid=${5:-render}
wt=$(cd "$(dirname "$0")/../../../../.." && pwd)
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MPLBACKEND=Agg
mkdir -p "$out"
extra=(); [ -n "${EXTRA:-}" ] && extra=(--set "$EXTRA")
for seed in $seeds; do
  for v in ${VARIANTS:-before after}; do
    root=$before; [ "$v" = after ] && root=$after
    dir="$out/${fid}_seed${seed}_$v${TAG:-}"
    ( cd "$root" && PYTHONPATH="$root" /usr/bin/time -f "%e s wall %U s user %S s sys %M kB" \
        "$wt/.venv/bin/cosim" run "$wt/scenarios/hold_and_ramp.yaml" --out "$dir" \
        --set components.camera.parameters.fidelity=$fid --set components.camera.parameters.seed=$seed \
        "${extra[@]}" --no-plots --quiet > "$dir.log" 2>&1 )
    echo "$fid seed $seed $v $(tail -1 "$dir.log") load $(cut -d' ' -f1-3 /proc/loadavg)"
  done
done
