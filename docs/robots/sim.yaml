# The simulated rover (common/sim): its IMU300 preset, wheel-odometry, slip and compass models,
# and the estimator settings the simulated traverses use. These are RobotConfig's defaults, every
# number with 17 significant digits so the file reads back bit for bit (robot_config_test checks
# that this file equals the defaults; robot_sim_test that the defaults equal the simulator's
# presets). `rover_server --robot docs/robots/sim.yaml` and `ground_app estimate --robot` take it.
# `ground_app robot check` prints it. Schema: docs/robots/README.md.
name: sim
base_frame: base_link
topics:
  imu: ""
  magnetometer: ""
  gps: ""
  wheel_odometry: ""
  twist: ""
  tf: /tf
  tf_static: /tf_static
  point_cloud: ""
imu:
  frame_id: imu_link
  mounting:
    rotation_wxyz: [1, 0, 0, 0]
    translation_m: [0, 0, 0]
    from_tf: false
  rate_hz: 100
  gravity_mps2: 9.8066499999999994   # standard g
  vibration_accel_sigma_mps2: 0
  gyro:
    noise_density: 0.00065449846949787352   # 2.25 deg/sqrt(h): the IMU300 (seed Table 1)
    turn_on_bias_sigma: 0
    bias_instability_sigma: 1.454441043328608e-05   # 3 deg/h
    bias_instability_tau_s: 300
    bias_random_walk: 8.4842394194168795e-07   # 10.5 deg/h/sqrt(h)
    bias_ramp_sigma: 1.4948421834210693e-07   # 111 deg/h^2
    scale_factor_sigma: 0.0030000000000000001
    misalignment_sigma_rad: 0.0008726646259971648   # 0.05 deg
  accel:
    noise_density: 0.0029419950000000002   # 300 ug/sqrt(Hz)
    turn_on_bias_sigma: 0.0098066500000000001   # 1000 ug
    bias_instability_sigma: 0.0019613300000000003   # 200 ug
    bias_instability_tau_s: 300
    bias_random_walk: 0
    bias_ramp_sigma: 0
    scale_factor_sigma: 0.0030000000000000001
    misalignment_sigma_rad: 0.0008726646259971648   # 0.05 deg
wheels:
  source: odometry
  rate_hz: 50
  track_width_m: 0.59999999999999998
  speed_noise_mps: 0.002
  scale_error_sigma: 0.002
  distance_noise_m2_per_m: 0.0001
  lateral_noise_m2_per_m: 0.0001
  slip:
    slip_flat: 0.01
    slip_per_grade: 0.10000000000000001
    slip_per_roughness_m: 0.5
    slip_noise_sigma: 0.0050000000000000001
    slip_noise_tau_s: 2
    lateral_slide_gain: 0.050000000000000003
    skid_factor: 1.3
    yaw_noise_sigma: 0.01
    max_slip: 0.90000000000000002
heading:
  source: compass
  sigma_rad: 0.017500000000000002
  policy: stopped
  max_rate_hz: 0
  compass_model:
    noise_sigma_rad: 0.0086999999999999994
    bias_sigma_rad: 0.0086999999999999994
    motor_disturbance_sigma_rad: 0.1396
    motor_disturbance_tau_s: 3
    rate_hz: 10
gps:
  antenna:
    rotation_wxyz: [1, 0, 0, 0]
    translation_m: [0, 0, 0]
    from_tf: false
  fuse: false
  sigma_m: 0
  gate_nis: 16.27
estimator:
  initial_attitude: still
  still_window_s: 1
  still_gyro_radps: 0.02
  still_accel_mps2: 0.20000000000000001
  moving_start_tilt_sigma_rad: 0.17499999999999999
  initial_rpy_rad: [0, 0, 0]
  disturbance: integrate
  disturbance_sigmas: 5
  disturbance_max_fraction: 0.5
  zero_rate_updates: false
  gravity_gate_mps2: 0.40000000000000002
  gravity_direction_noise_density: 0.0050000000000000001
  fuse_gravity: true
  fuse_heading: true
  compensate_motion_acceleration: true
