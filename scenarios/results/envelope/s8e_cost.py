"""Session 8e: the e estimators' cost on the 500 fps climb of one_run.py 500 181 (capture 1.5 s, levels 0.4 / 0.4 / 5 s).
Usage (repository root): python scenarios/results/envelope/s8e_cost.py"""
import time
import numpy as np
from components.control.strain_rate_estimate import StrainRateEstimator, ValveChipStrainRateEstimator
CHIP = dict(width=100e-6, viscosity=1e-3, junction_distance=1.5e-3, tube_length_main=0.1, tube_length_cell=0.1,
            syringe_compliance_main=0.0, syringe_compliance_cell=0.0)
VALVE = dict(actuator="A12-17-000A", force_constant=0.2946, resistance=4.0, inductance=0.4e-3, moving_mass=3.5e-3,
             amplifier_gain=0.0341, viscosity=1e-3)
u = 1e-9 / 60
for name, est in (("chip_only", StrainRateEstimator(CHIP, 30.2e-6)), ("valve_chip", ValveChipStrainRateEstimator(CHIP, VALVE, 0.6608, 30.2e-6))):
    w = time.perf_counter(); n = 0
    plan = [(1.3 * u, 1.5), (2.05 * u, 0.4), (3.15 * u, 0.4), (4.834 * u, 5.0)]
    t = 0.0; setup = None
    for q, hold in plan:
        est.command(q, 0.0)
        for k in range(int(round(hold * 500))):
            t += 2e-3; est.advance(t); n += 1
    total = time.perf_counter() - w
    w = time.perf_counter()
    for k in range(2000):
        t += 2e-3; est.advance(t)
    steady = (time.perf_counter() - w) / 2000
    print(name, f"{n} frames (500 fps climb of one_run 500 181) in {total:.2f} s; per frame once cached {1e6*steady:.1f} us;",
          f"models {len(getattr(est, '_models', {}))}")
