#!/bin/sh
# Single envelope runs of session 10 (issue 16, the scheduled law), one at a time (run from the
# repository root): s10d_runs.sh OUT.jsonl "FPS E FACTOR SEED [extra one_run.py args]" ...
# Each run's header line (run, start time, load) then one_run.py's JSON line go to OUT.jsonl.
out=$1; shift
for spec in "$@"; do
  set -- $spec
  fps=$1 e=$2 f=$3 seed=$4; shift 4
  echo "{\"run\": \"$fps $e $f seed $seed $*\", \"start\": \"$(date -u +%H:%M:%S)\", \"load\": \"$(cut -d' ' -f1 /proc/loadavg)\"}" >> "$out"
  .venv/bin/python scenarios/results/envelope/one_run.py "$fps" "$e" "$f" "/tmp/s10d/run_${fps}_${e}_${f}_s${seed}" "$@" \
    components.camera.parameters.seed=$seed 2>/dev/null | tail -1 >> "$out"
done
