"""Simulation CPU of the main job with the valve-chip e estimate (default) against the chip-only
one, interleaved A/B/A/B in one process.  Usage: python ab_e_estimator.py DURATION CAMERA REPEATS"""
import json
import os
import sys
import time

from cosim.run import run_scenario
from cosim.scenario import read_scenario

duration, camera, repeats = sys.argv[1], sys.argv[2], int(sys.argv[3])
common = [f"duration={duration}", f"components.camera.parameters.fidelity={camera}"]
variants = {"valve_chip": [], "chip_only": ["components.controller.parameters.flow_model_valve={}"]}
for r in range(repeats):
    for name, extra in variants.items():
        spec, raw = read_scenario("scenarios/hold_and_ramp.yaml", [*common, *extra])
        c0 = time.process_time()
        res = run_scenario(spec, raw, out_dir=None, progress=False, plots=False)
        cpu = time.process_time() - c0
        s = res.summary
        print(json.dumps(dict(variant=name, repeat=r, cpu_s=round(cpu, 2), wall_s=round(s["wall_time_s"], 2),
                              e_err=s["strain_rate_estimate_error_rel"], rms_um=s["position_error_rms_um"],
                              capture=s["capture_time_s"], load=os.getloadavg()[0])), flush=True)
