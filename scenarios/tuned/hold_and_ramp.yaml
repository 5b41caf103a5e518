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
- 0.6
- 1.0
- 1.3
controller:
  pid_schedule:
  - strain_rate: 0.652
    kp: 7.33377
    ki: 5.587786
    kd: 0.0
    spectral_radius: 0.98961
    method: casadi
  - strain_rate: 1.2872
    kp: 6.32451
    ki: 4.216356
    kd: 0.0062
    spectral_radius: 0.98159
    method: casadi
  - strain_rate: 2.5414
    kp: 5.41748
    ki: 2.946497
    kd: 0.02928
    spectral_radius: 0.96963
    method: casadi
  - strain_rate: 5.0176
    kp: 3.88671
    ki: 1.030606
    kd: 0.07443
    spectral_radius: 0.96967
    method: casadi
  - strain_rate: 9.9064
    kp: 2.73565
    ki: 0.297198
    kd: 0.1493
    spectral_radius: 0.97336
    method: casadi
  - strain_rate: 19.5588
    kp: 1.84365
    ki: 0.059319
    kd: 0.19066
    spectral_radius: 0.98134
    method: nelder-mead
  lqr_x_ref: 1.0e-06
  lqr_u_ref: 10.0
  lqg_schedule:
  - strain_rate: 0.8938
    u_ref: 0.0018384
    q_bias: 9.7836e-08
    q_position: 1.0732e-10
    radius: 0.96652
    x_rms: 2.8547e-07
    u_rms: 0.0089788
    gain_margin:
    - 0.052
    - 3.318
    theta:
    - 0.3388
    - 4.9905
    - 2.0307
  - strain_rate: 1.4529
    u_ref: 0.0018389
    q_bias: 4.304e-08
    q_position: 1.4628e-10
    radius: 0.94814
    x_rms: 2.9624e-07
    u_rms: 0.0058672
    gain_margin:
    - 0.084
    - 3.223
    theta:
    - 0.3389
    - 4.6339
    - 2.1652
  - strain_rate: 2.3619
    u_ref: 6.3408e-05
    q_bias: 9.8332e-05
    q_position: 7.5826e-07
    radius: 0.96413
    x_rms: 3.033e-07
    u_rms: 0.0047257
    gain_margin:
    - 0.129
    - 3.093
    theta:
    - -1.207
    - 7.9927
    - 5.8798
  - strain_rate: 3.8395
    u_ref: 8.6132e-05
    q_bias: 6.1297e-05
    q_position: 1.3587e-06
    radius: 0.94561
    x_rms: 3.2772e-07
    u_rms: 0.0049155
    gain_margin:
    - 0.198
    - 2.867
    theta:
    - -1.2466
    - 7.7874
    - 6.1331
  - strain_rate: 6.2415
    u_ref: 0.00011628
    q_bias: 3.8823e-05
    q_position: 2.4496e-06
    radius: 0.92733
    x_rms: 3.7213e-07
    u_rms: 0.0054905
    gain_margin:
    - 0.291
    - 2.535
    theta:
    - -1.2847
    - 7.5891
    - 6.3891
  - strain_rate: 10.1463
    u_ref: 0.00015789
    q_bias: 2.762e-05
    q_position: 4.4175e-06
    radius: 0.94241
    x_rms: 4.6302e-07
    u_rms: 0.0069942
    gain_margin:
    - 0.401
    - 2.127
    theta:
    - -1.3182
    - 7.4412
    - 6.6452
  - strain_rate: 16.494
    u_ref: 0.00021925
    q_bias: 2.4582e-05
    q_position: 6.3316e-06
    radius: 0.96507
    x_rms: 7.0885e-07
    u_rms: 0.011661
    gain_margin:
    - 0.513
    - 1.683
    theta:
    - -1.3423
    - 7.3906
    - 6.8015
  - strain_rate: 21.0298
    u_ref: 0.00024226
    q_bias: 3.2302e-05
    q_position: 6.5719e-06
    radius: 0.98
    x_rms: 1.1025e-06
    u_rms: 0.019606
    gain_margin:
    - 0.56
    - 1.48
    theta:
    - -1.3831
    - 7.5092
    - 6.8177
  - strain_rate: 23.7459
    u_ref: 0.042618
    q_bias: 1.0e-11
    q_position: 2.1358e-09
    radius: 0.98
    x_rms: 1.1283e-06
    u_rms: 0.02462
    gain_margin:
    - 0.567
    - 1.471
    theta:
    - 0.82
    - 1.0
    - 3.3296
  - strain_rate: 26.8129
    u_ref: 0.085655
    q_bias: 1.0e-11
    q_position: 0.0001
    radius: 0.9999
    x_rms: 3.1012e-06
    u_rms: 0.056953
    gain_margin:
    - 0.598
    - 1.412
    theta:
    - 1.0807
    - 1.0
    - 8.0
limits:
  pid_max_strain_rate: 21.732
  lqg_max_strain_rate: 26.813
  lqr_max_strain_rate: 24.542
  vs_frame_rate: []
