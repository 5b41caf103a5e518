# One main-job run per camera seed, its summary as a JSON line: bash seeds.sh OUT.jsonl SEED... (EXTRA="--set ..." for overrides; run from anywhere, uses /work/main and its venv)
cd /work/main
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MPLBACKEND=Agg
. /work/venv-main/bin/activate
OUT=$1; shift
for S in "$@"; do
  cosim run scenarios/hold_and_ramp.yaml --out /tmp/s14seeds/s$S --set components.camera.parameters.seed=$S $EXTRA > /dev/null 2>&1
  python3 -c "
import json,sys;d=json.load(open('/tmp/s14seeds/s$S/summary.json'));d['seed']=$S;d['commit']='$(git rev-parse --short HEAD)';d['load']=open('/proc/loadavg').read().split()[0]
d.pop('D_at_hold_levels',None);print(json.dumps(d))" >> $OUT
done
