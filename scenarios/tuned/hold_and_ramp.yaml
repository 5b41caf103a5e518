scenario: scenarios/hold_and_ramp.yaml
design:
  frame_period: 0.016666666666666666
  latency: 0.016667
  plant_gain: -0.000187084311
  tau_valve: 0.000101847172
  valve_fn: 0.0
  valve_zeta: 0.0
  tau_hydraulic: 0.0
  sigma_meas: 3.0e-07
  q_position: 1.0e-12
  q_bias: 1.0e-11
plant_gain_schedule:
- q_main: 8.33333e-13
  strain_rate: 1.87216
  plant_gain: -0.00118679
- q_main: 1.40642e-12
  strain_rate: 3.15964
  plant_gain: -0.000769474
- q_main: 2.37361e-12
  strain_rate: 5.33252
  plant_gain: -0.000505517
- q_main: 4.00593e-12
  strain_rate: 8.99968
  plant_gain: -0.000334529
- q_main: 6.76081e-12
  strain_rate: 15.18875
  plant_gain: -0.000221507
- q_main: 1.14102e-11
  strain_rate: 25.63404
  plant_gain: -0.000145854
- q_main: 1.9257e-11
  strain_rate: 43.26253
  plant_gain: -9.50535e-05
- q_main: 3.25e-11
  strain_rate: 73.01413
  plant_gain: -6.11357e-05
gain_factors:
- 0.7
- 1.0
- 1.3
controller:
  pid_schedule:
  - strain_rate: 0.7475
    kp: 6.66794
    ki: 5.345528
    kd: 0.00335
    spectral_radius: 0.98696
    method: casadi
  - strain_rate: 1.4759
    kp: 33.56851
    ki: 19.795627
    kd: 0.18691
    spectral_radius: 0.98488
    method: nelder-mead
  - strain_rate: 2.914
    kp: 4.74033
    ki: 2.312434
    kd: 0.04325
    spectral_radius: 0.96757
    method: casadi
  - strain_rate: 5.7532
    kp: 3.43373
    ki: 0.809349
    kd: 0.09411
    spectral_radius: 0.96773
    method: casadi
  - strain_rate: 11.3589
    kp: 3.07964
    ki: 0.886456
    kd: 0.34715
    spectral_radius: 0.90625
    method: nelder-mead
  - strain_rate: 22.4264
    kp: 1.56159
    ki: 0.042153
    kd: 0.19943
    spectral_radius: 0.97919
    method: nelder-mead
  lqr_x_ref: 1.0e-06
  lqr_u_ref: 10.0
  lqg_schedule:
  - strain_rate: 1.1584
    u_ref: 0.00036274
    q_bias: 1.782e-09
    q_position: 1.0e-12
    radius: 0.97996
    x_rms: 2.8676e-07
    u_rms: 0.0048783
    gain_margin:
    - 0.07
    - 3.397
    theta:
    - -0.366
    - 3.2509
    - 0.0
  - strain_rate: 1.8832
    u_ref: 0.00033656
    q_bias: 6.2986e-10
    q_position: 1.0005e-12
    radius: 0.96884
    x_rms: 2.9871e-07
    u_rms: 0.0032292
    gain_margin:
    - 0.111
    - 3.242
    theta:
    - -0.4007
    - 2.7992
    - 0.0002
  - strain_rate: 3.0613
    u_ref: 0.00044089
    q_bias: 2.2088e-10
    q_position: 1.0005e-12
    radius: 0.95288
    x_rms: 3.1858e-07
    u_rms: 0.0033216
    gain_margin:
    - 0.175
    - 3.022
    theta:
    - -0.4581
    - 2.3442
    - 0.0002
  - strain_rate: 4.9765
    u_ref: 0.00056153
    q_bias: 7.8885e-11
    q_position: 1.0005e-12
    radius: 0.93156
    x_rms: 3.526e-07
    u_rms: 0.0036182
    gain_margin:
    - 0.267
    - 2.704
    theta:
    - -0.5228
    - 1.897
    - 0.0002
  - strain_rate: 8.0898
    u_ref: 0.00069025
    q_bias: 3.0695e-11
    q_position: 1.0005e-12
    radius: 0.91145
    x_rms: 4.1444e-07
    u_rms: 0.0043519
    gain_margin:
    - 0.383
    - 2.322
    theta:
    - -0.6
    - 1.4871
    - 0.0002
  - strain_rate: 13.1509
    u_ref: 0.0008281
    q_bias: 1.4953e-11
    q_position: 1.0005e-12
    radius: 0.93366
    x_rms: 5.4318e-07
    u_rms: 0.0061633
    gain_margin:
    - 0.51
    - 1.903
    theta:
    - -0.6872
    - 1.1747
    - 0.0002
  - strain_rate: 21.3782
    u_ref: 0.0010909
    q_bias: 1.2005e-11
    q_position: 1.0005e-12
    radius: 0.96543
    x_rms: 9.2599e-07
    u_rms: 0.012449
    gain_margin:
    - 0.63
    - 1.533
    theta:
    - -0.7353
    - 1.0794
    - 0.0002
  - strain_rate: 27.2572
    u_ref: 0.0016453
    q_bias: 2.2221e-11
    q_position: 1.0004e-12
    radius: 0.98
    x_rms: 2.0158e-06
    u_rms: 0.030936
    gain_margin:
    - 0.668
    - 1.356
    theta:
    - -0.6417
    - 1.3468
    - 0.0002
  - strain_rate: 30.7777
    u_ref: 0.1422
    q_bias: 3.4224e-09
    q_position: 1.0205e-06
    radius: 0.98
    x_rms: 2.3064e-06
    u_rms: 0.041233
    gain_margin:
    - 0.649
    - 1.348
    theta:
    - 1.2519
    - 3.5343
    - 6.0088
  - strain_rate: 34.7528
    u_ref: 0.057573
    q_bias: 1.6509e-11
    q_position: 0.0001
    radius: 0.99985
    x_rms: 3.3022e-06
    u_rms: 0.057406
    gain_margin:
    - 0.696
    - 1.324
    theta:
    - 0.816
    - 1.2177
    - 8.0
limits:
  pid_max_strain_rate: 24.918
  lqg_max_strain_rate: 34.753
  lqr_max_strain_rate: 27.298
  vs_frame_rate: []
