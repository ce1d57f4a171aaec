# Clearpath Jackal, as recorded in robot_localization's test bag 2 (shared/data/odometry/
# jackal_rl_test2, SOURCE.md there). Schema: docs/robots/README.md.
# Where each number comes from (none was fitted to a trajectory):
#  - topics, frames: the bag (`ground_app import bag` lists them).
#  - IMU noise densities: the bag's own angular_velocity_covariance and
#    linear_acceleration_covariance, 2.5e-5 per sample at 50 Hz: sigma 0.005 per sample,
#    N = 0.005 / sqrt(50) = 7.07e-4 per sqrt(Hz).
#  - bias terms: a consumer MEMS IMU's datasheet class (10 deg/h instability, 0.2 deg/s turn-on).
#  - vibration: the spread of |f| on this drive, 0.42 m/s^2 (mean 9.87; `ground_app import bag
#    --json` and docs/results/estimation.md show how it was measured).
#  - wheels: a skid-steer Jackal reports its own twist; its covariance says 0.001 m^2/s^2 on vx.
name: jackal
base_frame: base_link
topics:
  imu: /imu/data
  wheel_odometry: /jackal_velocity_controller/odom
imu:
  frame_id: base_link            # the driver publishes in base_link: no rotation, no lever arm
  mounting: {rotation_rpy_deg: [0, 0, 0], translation_m: [0, 0, 0]}
  rate_hz: 50
  gravity_mps2: 9.80665
  vibration_accel_sigma_mps2: 0.42
  gyro:
    noise_density: 7.07e-4       # rad/s/sqrt(Hz)
    turn_on_bias_sigma: 3.5e-3   # rad/s (0.2 deg/s)
    bias_instability_sigma: 4.8e-5   # rad/s (10 deg/h)
    bias_instability_tau_s: 300
    bias_random_walk: 1.0e-5     # rad/s/sqrt(s)
  accel:
    noise_density: 7.07e-4       # m/s^2/sqrt(Hz)
    turn_on_bias_sigma: 0.05     # m/s^2
    bias_instability_sigma: 0.005
wheels:
  source: odometry
  rate_hz: 43
  track_width_m: 0.37
  speed_noise_mps: 0.03          # sqrt(0.001), the twist covariance
  scale_error_sigma: 0.02
  distance_noise_m2_per_m: 1.0e-3
  lateral_noise_m2_per_m: 1.0e-3
  slip: {slip_flat: 0.02, slip_noise_sigma: 0.02, skid_factor: 1.5}
heading:
  source: imu_orientation        # the IMU's own orientation output (what the peer EKF fused)
  sigma_deg: 2.0
  policy: always
  max_rate_hz: 1.0               # its errors are correlated: at most one update per second
gps:
  fuse: false                    # the bag has no GPS
estimator:
  initial_attitude: still        # the log starts moving: falls back to the first sample
  disturbance: detect            # a skid-steer robot slides in every turn: report, do not integrate
  zero_rate_updates: true
  gravity_gate_mps2: 0.4         # widened to 3 x vibration by the filter
