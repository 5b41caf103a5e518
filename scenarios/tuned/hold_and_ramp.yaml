scenario: scenarios/hold_and_ramp.yaml
design:
  frame_period: 0.016666666666666666
  latency: 0.016667
  plant_gain: -0.000187084311
  tau_valve: 0.000107409369
  valve_fn: 0.0
  valve_zeta: 0.0
  tau_hydraulic: 0.0
  sigma_meas: 3.0e-07
  q_position: 1.0e-12
  q_bias: 1.0e-11
plant_gain_schedule:
- q_main: 8.33333e-13
  strain_rate: 1.87216
  plant_gain: -0.00184404
- q_main: 1.30982e-12
  strain_rate: 2.94262
  plant_gain: -0.00117178
- q_main: 2.05875e-12
  strain_rate: 4.62517
  plant_gain: -0.000745077
- q_main: 3.23591e-12
  strain_rate: 7.26976
  plant_gain: -0.000474589
- q_main: 5.08615e-12
  strain_rate: 11.42649
  plant_gain: -0.000303412
- q_main: 7.99433e-12
  strain_rate: 17.95996
  plant_gain: -0.000195285
- q_main: 1.25653e-11
  strain_rate: 28.22916
  plant_gain: -0.000127013
- q_main: 1.975e-11
  strain_rate: 44.37012
  plant_gain: -8.38246e-05
gain_factors:
- 0.7
- 1.0
- 1.3
controller:
  pid_schedule:
  - strain_rate: 0.7475
    kp: 6.66315
    ki: 5.331775
    kd: 0.00337
    spectral_radius: 0.98698
    method: casadi
  - strain_rate: 1.4759
    kp: 33.13557
    ki: 19.479328
    kd: 0.24387
    spectral_radius: 0.9849
    method: nelder-mead
  - strain_rate: 2.914
    kp: 4.74037
    ki: 2.312425
    kd: 0.04331
    spectral_radius: 0.96757
    method: casadi
  - strain_rate: 5.7532
    kp: 3.43376
    ki: 0.809337
    kd: 0.0942
    spectral_radius: 0.96773
    method: casadi
  - strain_rate: 11.3589
    kp: 3.07451
    ki: 0.881492
    kd: 0.35007
    spectral_radius: 0.90646
    method: nelder-mead
  - strain_rate: 22.4264
    kp: 1.56127
    ki: 0.04223
    kd: 0.189
    spectral_radius: 0.97916
    method: nelder-mead
  lqr_x_ref: 1.0e-06
  lqr_u_ref: 10.0
  lqg_schedule:
  - strain_rate: 1.1584
    u_ref: 0.00023328
    q_bias: 1.7822e-09
    q_position: 1.0e-12
    radius: 0.97997
    x_rms: 2.8677e-07
    u_rms: 0.0031397
    gain_margin:
    - 0.07
    - 3.377
    theta:
    - -0.3664
    - 3.251
    - 0.0
  - strain_rate: 1.8832
    u_ref: 0.00021661
    q_bias: 6.2999e-10
    q_position: 1.0005e-12
    radius: 0.96884
    x_rms: 2.9872e-07
    u_rms: 0.0020805
    gain_margin:
    - 0.111
    - 3.242
    theta:
    - -0.4011
    - 2.7993
    - 0.0002
  - strain_rate: 3.0613
    u_ref: 0.00030887
    q_bias: 2.2092e-10
    q_position: 1.0005e-12
    radius: 0.95288
    x_rms: 3.1859e-07
    u_rms: 0.0023296
    gain_margin:
    - 0.175
    - 3.022
    theta:
    - -0.4586
    - 2.3442
    - 0.0002
  - strain_rate: 4.9765
    u_ref: 0.00043266
    q_bias: 7.8885e-11
    q_position: 1.0005e-12
    radius: 0.93156
    x_rms: 3.5261e-07
    u_rms: 0.0027915
    gain_margin:
    - 0.267
    - 2.704
    theta:
    - -0.5234
    - 1.897
    - 0.0002
  - strain_rate: 8.0898
    u_ref: 0.00058731
    q_bias: 3.0695e-11
    q_position: 1.0005e-12
    radius: 0.91147
    x_rms: 4.1447e-07
    u_rms: 0.0037089
    gain_margin:
    - 0.383
    - 2.322
    theta:
    - -0.6007
    - 1.4871
    - 0.0002
  - strain_rate: 13.1509
    u_ref: 0.00077518
    q_bias: 1.4953e-11
    q_position: 1.0005e-12
    radius: 0.93367
    x_rms: 5.4323e-07
    u_rms: 0.0057806
    gain_margin:
    - 0.51
    - 1.903
    theta:
    - -0.688
    - 1.1747
    - 0.0002
  - strain_rate: 21.3782
    u_ref: 0.0011092
    q_bias: 1.2009e-11
    q_position: 1.0005e-12
    radius: 0.96544
    x_rms: 9.2615e-07
    u_rms: 0.012689
    gain_margin:
    - 0.63
    - 1.533
    theta:
    - -0.7363
    - 1.0795
    - 0.0002
  - strain_rate: 27.2572
    u_ref: 0.0017434
    q_bias: 2.2241e-11
    q_position: 1.0004e-12
    radius: 0.98
    x_rms: 2.0169e-06
    u_rms: 0.032705
    gain_margin:
    - 0.668
    - 1.356
    theta:
    - -0.6403
    - 1.3472
    - 0.0002
  - strain_rate: 28.0976
    u_ref: 0.0018846
    q_bias: 2.7419e-11
    q_position: 1.0005e-12
    radius: 0.98
    x_rms: 2.7113e-06
    u_rms: 0.045198
    gain_margin:
    - 0.672
    - 1.324
    theta:
    - -0.619
    - 1.4381
    - 0.0002
  - strain_rate: 28.964
    u_ref: 0.021157
    q_bias: 5.5912e-11
    q_position: 1.3629e-08
    radius: 0.97999
    x_rms: 1.2851e-06
    u_rms: 0.022574
    gain_margin:
    - 0.668
    - 1.437
    theta:
    - 0.419
    - 1.7475
    - 4.1344
  - strain_rate: 30.7777
    u_ref: 0.028911
    q_bias: 3.5458e-11
    q_position: 9.6075e-09
    radius: 0.98
    x_rms: 1.6469e-06
    u_rms: 0.029937
    gain_margin:
    - 0.672
    - 1.388
    theta:
    - 0.5304
    - 1.5497
    - 3.9826
  - strain_rate: 32.7049
    u_ref: 0.055217
    q_bias: 1.5687e-11
    q_position: 4.7952e-09
    radius: 0.98
    x_rms: 2.5961e-06
    u_rms: 0.049062
    gain_margin:
    - 0.676
    - 1.332
    theta:
    - 0.7872
    - 1.1955
    - 3.6808
  - strain_rate: 33.7133
    u_ref: 0.048368
    q_bias: 1.3191e-11
    q_position: 1.9239e-08
    radius: 0.99066
    x_rms: 2.6563e-06
    u_rms: 0.04999
    gain_margin:
    - 0.692
    - 1.332
    theta:
    - 0.7175
    - 1.1203
    - 4.2842
  - strain_rate: 34.7528
    u_ref: 0.062381
    q_bias: 2.5708e-11
    q_position: 0.0001
    radius: 0.99981
    x_rms: 3.305e-06
    u_rms: 0.062252
    gain_margin:
    - 0.696
    - 1.324
    theta:
    - 0.8159
    - 1.4101
    - 8.0
limits:
  pid_max_strain_rate: 24.918
  lqg_max_strain_rate: 34.753
  lqr_max_strain_rate: 27.298
  vs_frame_rate: []
