#!/bin/sh
# check_identical.sh NAME: snapshot the working tree into /tmp/s14e_NAME, run the main job (seed 2, ideal and
# rendered) on it and compare with i14_s14e/data/sha_base.jsonl (main at bb528aa, snapshot.sh /tmp/s14e_base bb528aa, the
# same runs); lines into i14_s14e/data/sha_NAME.jsonl.
set -e
cd "$(git rev-parse --show-toplevel)"
D=scenarios/results/bench/i14_s14e
sh scenarios/results/bench/i14_s9b/scripts/snapshot.sh /tmp/s14e_$1
rm -f $D/data/sha_$1.jsonl
for c in ideal render; do
  PYTHONPATH=/tmp/s14e_$1 python scenarios/results/bench/i14_s14a/scripts/main_job.py $c 2 >> $D/data/sha_$1.jsonl
done
python scenarios/results/bench/i14_s14d/scripts/same_outputs.py $D/data/sha_base.jsonl $D/data/sha_$1.jsonl
