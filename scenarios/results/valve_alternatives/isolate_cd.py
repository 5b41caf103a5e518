"""Commissioned static G vs the loop's G schedule at the operating strain rate, both drives."""
import numpy as np
from cosim.scenario import read_scenario
from cosim.units import parse_quantity
for s in ['scenarios/hold_and_ramp.yaml', 'scenarios/hold_and_ramp_current_drive.yaml']:
    spec, raw = read_scenario(s)
    c = raw['components']['controller']['parameters']
    d = raw['derived']['commissioning']
    G = parse_quantity(c['plant_gain'], 'm/V')
    e = float(d['strain_rate'])
    rows = c['plant_gain_schedule']
    Gs = np.interp(e, [r['strain_rate'] for r in rows], [r['plant_gain'] for r in rows])
    vp = raw['components']['valve_left']['parameters']
    print(f"{s}: drive {vp.get('drive_mode','voltage')} gain {vp.get('amplifier_gain')}; static G {G*1e6:.2f} um/V; "
          f"schedule G at e={e:.2f} 1/s: {Gs*1e6:.2f} um/V; ratio {Gs/G:.2f}")
