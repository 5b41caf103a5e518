#!/bin/sh
# snapshot.sh DIR [COMMIT]: the code a run imports (cosim/, components/, scenarios/*.yaml and tuned/)
# at COMMIT (default: the working tree) into DIR, for ab_framework.py's PYTHONPATH.
set -e
rm -rf "$1" && mkdir -p "$1/scenarios"
cd "$(git rev-parse --show-toplevel)"
if [ -n "$2" ]; then
  git archive "$2" cosim components scenarios/tuned $(git ls-tree --name-only "$2" scenarios/ | grep '\.yaml$') | tar -x -C "$1"
else
  cp -r cosim components "$1/" && cp -r scenarios/tuned scenarios/*.yaml "$1/scenarios/"
fi
