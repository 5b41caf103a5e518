#!/bin/bash
# The main job (scenarios/hold_and_ramp.yaml, 13 s, rendered camera) at camera seeds 2, 3, 5 with the
# code of snapshot A then B (i14_s9b/scripts/snapshot.sh folders, each first on PYTHONPATH),
# alternating A B per seed: summary.json per run, /usr/bin/time's wall / user CPU of the whole
# process and the load.   bash closed_loop_seeds.sh A_ROOT B_ROOT OUTDIR [VARIANTS, default "A B"]
set -u
a=$1; b=$2; out=$3; variants=${4:-A B}
py=$(cd "$(dirname "$0")" && git rev-parse --show-toplevel)/.venv/bin/python
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MPLBACKEND=Agg
mkdir -p "$out"
for seed in 2 3 5; do
  for v in $variants; do
    root=$a; [ "$v" = B ] && root=$b
    dir="$out/seed${seed}_$v"
    ( cd "$root" && PYTHONPATH="$root" /usr/bin/time -f "%e s wall %U s user" \
        "$py" -c "from cosim.cli import main; main()" run scenarios/hold_and_ramp.yaml --out "$dir" --no-plots --quiet \
        --set components.camera.parameters.seed=$seed > "$dir.log" 2>&1 )
    echo "$v seed $seed $(tail -1 "$dir.log") load $(cut -d' ' -f1-3 /proc/loadavg)"
  done
done
