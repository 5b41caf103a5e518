# cosim size-actuator --spec scenarios/specs/size_actuator_dual.yaml --out scenarios/results/size_actuator/dual
# The two-way spec (chamber pressure per DAC step judged at the cell, displacement-flow
# bandwidth, holding force) for the linear dual valve of fig. 5.27 (hold_and_ramp_dual.yaml):
# one coil, two membranes, centred by symmetry (components/valve/sizing.py, _two_way_terms).
dual: true
