#include "common/estimation/track_estimator.hpp"

#include <cmath>
#include <deque>
#include <sstream>

#include "common/core/pose.hpp"
#include "common/estimation/quaternion_kf.hpp"

namespace terramesh::estimation {
namespace {

double YawOfRotation(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

Status CheckIncreasing(const char* what, const std::vector<double>& t) {
  for (size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) {
      return InvalidArgument(std::string(what) + " sample " + std::to_string(i) +
                             ": time is not finite");
    }
    if (i > 0 && !(t[i] > t[i - 1])) {
      std::ostringstream s;
      s.precision(17);
      s << what << " sample " << i << ": t_s " << t[i] << " is not after the previous " << t[i - 1];
      return InvalidArgument(s.str());
    }
  }
  return Status::Ok();
}

struct WindowTracker {
  std::vector<GateWindow>* out = nullptr;
  std::string kind;
  double min_s = 0.0;
  bool open = false;
  GateWindow current;
  double last_t = 0.0;
  void Step(double t_s, bool active) {
    if (active) {
      if (!open) {
        open = true;
        current = GateWindow{kind, last_t, t_s, 0};
      }
      current.end_s = t_s;
      ++current.samples;
    } else if (open) {
      Close();
    }
    last_t = t_s;
  }
  void Close() {
    if (open && current.end_s - current.start_s >= min_s) out->push_back(current);
    open = false;
  }
};

}  // namespace

ImuToBase::ImuToBase(const SensorMounting& mounting, double alpha_window_s)
    : mounting_(mounting), window_s_(alpha_window_s), identity_(mounting.IsIdentity()) {}

ImuReading ImuToBase::Apply(const ImuReading& in) {
  ImuInput i;
  i.t_s = in.t_s;
  i.gyro_radps = in.gyro_radps;
  i.accel_mps2 = in.accel_mps2;
  return Apply(i);
}

ImuReading ImuToBase::Apply(const ImuInput& in) {
  if (identity_) return ImuReading{in.t_s, in.gyro_radps, in.accel_mps2};
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();
  if (!mounting_.t_base_sensor_m.isZero(0.0)) {
    rates_.emplace_back(in.t_s, mounting_.q_base_sensor.toRotationMatrix() * in.gyro_radps);
    while (rates_.size() > 2 && rates_.front().first < in.t_s - window_s_) rates_.pop_front();
    const size_t n = rates_.size();
    if (n >= 3) {
      double mt = 0.0;
      Eigen::Vector3d mw = Eigen::Vector3d::Zero();
      for (const auto& [t, w] : rates_) {
        mt += t;
        mw += w;
      }
      mt /= static_cast<double>(n);
      mw /= static_cast<double>(n);
      double stt = 0.0;
      Eigen::Vector3d stw = Eigen::Vector3d::Zero();
      for (const auto& [t, w] : rates_) {
        stt += (t - mt) * (t - mt);
        stw += (t - mt) * (w - mw);
      }
      if (stt > 0.0) alpha = stw / stt;
    }
  }
  return ToBaseFrame(in, mounting_, alpha);
}

ImuReading ToBaseFrame(const ImuInput& in, const SensorMounting& m,
                       const Eigen::Vector3d& alpha_base_radps2) {
  const Eigen::Matrix3d R = m.q_base_sensor.toRotationMatrix();
  ImuReading r;
  r.t_s = in.t_s;
  r.gyro_radps = R * in.gyro_radps;
  const Eigen::Vector3d& lever = m.t_base_sensor_m;
  r.accel_mps2 = R * in.accel_mps2 - r.gyro_radps.cross(r.gyro_radps.cross(lever)) -
                 alpha_base_radps2.cross(lever);
  return r;
}

Result<TrackEstimate> EstimateTrack(const SensorStreams& streams, const RobotConfig& robot) {
  TM_RETURN_IF_ERROR(robot.Validate());
  if (streams.imu.size() < 2) {
    return InvalidArgument("the log has " + std::to_string(streams.imu.size()) +
                           " IMU samples (at least 2 are needed)");
  }
  {
    std::vector<double> t;
    t.reserve(streams.imu.size());
    for (const ImuInput& s : streams.imu) {
      t.push_back(s.t_s);
      if (!s.gyro_radps.allFinite() || !s.accel_mps2.allFinite()) {
        return InvalidArgument("IMU sample " + std::to_string(t.size() - 1) +
                               ": a non-finite rate or acceleration");
      }
    }
    TM_RETURN_IF_ERROR(CheckIncreasing("IMU", t));
    t.clear();
    for (const WheelReading& w : streams.wheels) {
      t.push_back(w.t_s);
      if (!std::isfinite(w.v_mps) || !std::isfinite(w.omega_radps)) {
        return InvalidArgument("wheel sample " + std::to_string(t.size() - 1) +
                               ": a non-finite speed");
      }
    }
    TM_RETURN_IF_ERROR(CheckIncreasing("wheel", t));
  }
  if (robot.imu.mounting.from_tf || robot.gps.antenna.from_tf) {
    return InvalidArgument(
        "the robot file asks for a mounting from the bag's static tf (from_tf: true), which the "
        "import resolves; estimate from an imported log, or give the mounting in the file");
  }

  const SensorMounting& mount = robot.imu.mounting;
  const EstimatorSpec& es = robot.estimator;
  Odometry3DConfig config = OdometryConfigFor(robot);
  TrackEstimate out;

  // Base-frame readings (the lever arm needs α: the rate's slope over 0.1 s).
  std::vector<ImuReading> base;
  base.reserve(streams.imu.size());
  {
    ImuToBase to_base(mount);
    for (const ImuInput& in : streams.imu) base.push_back(to_base.Apply(in));
  }
  const double t0 = base.front().t_s;

  // The still period the log starts with: the IMU quiet and the wheels (if any) at rest. The
  // per-sample test allows the configured white noise (4 σ of the norm of a 3-axis sample).
  size_t still_end = 0;  // one past the last still sample
  {
    const double dt_mean = (base.back().t_s - base.front().t_s) /
                           static_cast<double>(std::max<size_t>(base.size() - 1, 1));
    const double gyro_gate =
        es.still_gyro_radps + 4.0 * std::sqrt(3.0 / dt_mean) * robot.imu.gyro.noise_density;
    const double accel_gate =
        es.still_accel_mps2 + 4.0 * std::sqrt(3.0 / dt_mean) * robot.imu.accel.noise_density;
    size_t wi = 0;
    double v_held = 0.0, w_held = 0.0;
    for (size_t i = 0; i < base.size(); ++i) {
      while (wi < streams.wheels.size() && streams.wheels[wi].t_s <= base[i].t_s) {
        v_held = streams.wheels[wi].v_mps;
        w_held = streams.wheels[wi].omega_radps;
        ++wi;
      }
      const bool quiet =
          base[i].gyro_radps.norm() <= gyro_gate &&
          std::abs(base[i].accel_mps2.norm() - robot.imu.gravity_mps2) <= accel_gate &&
          std::abs(v_held) <= config.stopped_speed_mps &&
          std::abs(w_held) <= config.stopped_yaw_rate_radps;
      if (!quiet) break;
      still_end = i + 1;
    }
  }
  const double still_s = still_end > 0 ? base[still_end - 1].t_s - t0 : 0.0;

  // Initial attitude and bias.
  Eigen::Quaterniond q0 = Eigen::Quaterniond::Identity();
  Eigen::Vector3d b0 = Eigen::Vector3d::Zero();
  double tilt_sigma = config.filter.initial_tilt_sigma_rad;
  double g_used = robot.imu.gravity_mps2;
  std::optional<double> yaw0;
  const auto first_orientation = [&]() -> std::optional<Eigen::Quaterniond> {
    for (const ImuInput& in : streams.imu) {
      if (in.t_s - t0 > 1.0) break;
      if (in.q_world_imu && in.q_world_imu->coeffs().allFinite()) {
        return Eigen::Quaterniond(*in.q_world_imu * mount.q_base_sensor.conjugate()).normalized();
      }
    }
    return std::nullopt;
  };
  // Yaw: the heading source's first reading within 1 s, else the given yaw.
  if (robot.heading.source == HeadingSource::kCompass && !streams.compass.empty() &&
      streams.compass.front().t_s - t0 <= 1.0) {
    yaw0 = streams.compass.front().heading_rad;
    out.initial_yaw_source = "compass";
  } else if (robot.heading.source == HeadingSource::kImuOrientation) {
    if (auto q = first_orientation()) {
      yaw0 = YawOfRotation(q->toRotationMatrix());
      out.initial_yaw_source = "imu orientation";
    }
  }
  if (!yaw0) {
    yaw0 = es.initial_rpy_rad.z();
    out.initial_yaw_source = "robot file (estimator.initial_rpy)";
  }

  switch (es.initial_attitude) {
    case InitialAttitude::kGiven:
      q0 = Eigen::Quaterniond(
          RotationFromRollPitchYaw(es.initial_rpy_rad.x(), es.initial_rpy_rad.y(), *yaw0));
      out.initial_attitude_source = "given (robot file)";
      break;
    case InitialAttitude::kImuOrientation: {
      const auto q = first_orientation();
      if (!q) {
        return InvalidArgument(
            "estimator.initial_attitude: imu_orientation, but the IMU reports no orientation in "
            "its first second");
      }
      const Eigen::Vector3d rpy = RollPitchYawFromRotation(q->toRotationMatrix());
      q0 = Eigen::Quaterniond(RotationFromRollPitchYaw(rpy.x(), rpy.y(), *yaw0));
      out.initial_attitude_source = "imu orientation";
      break;
    }
    case InitialAttitude::kStill:
      if (still_s >= es.still_window_s) {
        Eigen::Vector3d f = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
        double norm = 0.0;
        for (size_t i = 0; i < still_end; ++i) {
          f += base[i].accel_mps2;
          w += base[i].gyro_radps;
          norm += base[i].accel_mps2.norm();
        }
        const double n = static_cast<double>(still_end);
        q0 = QuaternionKalmanFilter::AttitudeFromGravity(f / n, *yaw0);
        b0 = w / n;
        g_used = norm / n;
        out.initial_attitude_source = "still period";
        out.initial_still_s = still_s;
      } else {
        // Moving at the start: the first sample, less the motion the wheels explain.
        Eigen::Vector3d f = base.front().accel_mps2;
        if (!streams.wheels.empty() && streams.wheels.front().t_s - t0 <= 0.5) {
          const double v = streams.wheels.front().v_mps;
          f -= Eigen::Vector3d(0.0, v * base.front().gyro_radps.z(),
                               -v * base.front().gyro_radps.y());
        }
        q0 = QuaternionKalmanFilter::AttitudeFromGravity(f, *yaw0);
        tilt_sigma = std::max(tilt_sigma, es.moving_start_tilt_sigma_rad);
        out.initial_attitude_source = "first sample (the log starts moving)";
      }
      break;
  }
  config.filter.gravity_mps2 = g_used;
  out.gravity_used_mps2 = g_used;
  out.initial_rpy_rad = RollPitchYawFromRotation(q0.toRotationMatrix());
  out.initial_gyro_bias_radps = b0;

  // GPS: the map is the local ENU frame of the fixes when they are fused.
  const bool fuse_gps = robot.gps.fuse && !streams.gps.empty();
  const Eigen::Vector3d gps_lever = robot.gps.antenna.t_base_sensor_m;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  if (fuse_gps) p0 = streams.gps.front().p_map - q0.toRotationMatrix() * gps_lever;

  // Covariance: tilt about the map x, y axes, yaw about z, as QuaternionKalmanFilter::Reset.
  Matrix9d P = Matrix9d::Zero();
  {
    const Eigen::Matrix3d R = q0.toRotationMatrix();
    const double yaw_sigma = fuse_gps && robot.heading.source == HeadingSource::kNone
                                 ? kPi / 2.0
                                 : config.filter.initial_yaw_sigma_rad;
    const Eigen::Vector3d s_map(tilt_sigma, tilt_sigma, yaw_sigma);
    P.block<3, 3>(kAttitudeIndex, kAttitudeIndex) =
        R.transpose() * Eigen::Matrix3d(s_map.cwiseAbs2().asDiagonal()) * R;
    const double ps = fuse_gps ? 3.0 : config.filter.initial_position_sigma_m;
    P.block<3, 3>(kPositionIndex, kPositionIndex) = ps * ps * Eigen::Matrix3d::Identity();
    const double bs = still_end > 0 && out.initial_still_s > 0.0
                          ? config.filter.gyro_noise_density / std::sqrt(out.initial_still_s)
                          : config.filter.initial_bias_sigma_radps;
    P.block<3, 3>(kBiasIndex, kBiasIndex) = std::max(bs * bs, 1e-16) * Eigen::Matrix3d::Identity();
  }
  TM_RETURN_IF_ERROR(config.Validate());
  Odometry3D odo(config);
  odo.Initialize(t0, q0, p0, b0, P);
  WheelOnlyOdometry wheel_only(t0, p0.x(), p0.y(), p0.z(), *yaw0);
  double dr_x = p0.x(), dr_y = p0.y(), dr_yaw = *yaw0, dr_v = 0.0;

  WindowTracker gated{&out.gravity_gated_windows, "gravity_gated", 0.5, false, {}, 0.0};
  WindowTracker stopped{&out.stopped_windows, "stopped", 0.0, false, {}, 0.0};
  gated.last_t = stopped.last_t = t0;
  const bool use_heading = es.fuse_heading && robot.heading.source != HeadingSource::kNone;
  const double heading_period =
      robot.heading.max_rate_hz > 0.0 ? 1.0 / robot.heading.max_rate_hz : 0.0;
  double last_heading_t = -1e300;
  const auto heading = [&](double t_s, double yaw_rad) {
    ++out.heading_readings;
    if (!use_heading) return;
    if (t_s - last_heading_t < heading_period - 1e-9) {
      ++out.heading_skipped_rate;
      return;
    }
    if (odo.AddHeading(CompassReading{t_s, yaw_rad}, robot.heading.sigma_rad)) {
      last_heading_t = t_s;
      ++out.heading_applied;
    } else {
      ++out.heading_refused_policy;
    }
  };

  size_t wi = 0, ci = 0, gi = 0;
  out.rows.reserve(base.size());
  for (size_t i = 0; i < base.size(); ++i) {
    const ImuReading& r = base[i];
    while (wi < streams.wheels.size() && streams.wheels[wi].t_s <= r.t_s) {
      odo.AddWheels(streams.wheels[wi]);
      wheel_only.AddWheels(streams.wheels[wi]);
      dr_v = streams.wheels[wi].v_mps;
      ++wi;
    }
    std::optional<GravityUpdate> g;
    if (i > 0) {
      const double dt = r.t_s - base[i - 1].t_s;
      // Dead reckoning, for comparison: the wheel speed along the gyro's yaw (body z rate
      // projected on the vertical through the current attitude estimate's tilt is ignored).
      const double yaw_mid = dr_yaw + 0.5 * r.gyro_radps.z() * dt;
      dr_x += dr_v * std::cos(yaw_mid) * dt;
      dr_y += dr_v * std::sin(yaw_mid) * dt;
      dr_yaw += r.gyro_radps.z() * dt;
      g = odo.AddImu(r);
    }
    while (ci < streams.compass.size() && streams.compass[ci].t_s <= r.t_s) {
      if (robot.heading.source == HeadingSource::kCompass) {
        heading(streams.compass[ci].t_s, streams.compass[ci].heading_rad);
      }
      ++ci;
    }
    if (robot.heading.source == HeadingSource::kImuOrientation && streams.imu[i].q_world_imu &&
        streams.imu[i].q_world_imu->coeffs().allFinite()) {
      const Eigen::Quaterniond q_wb = *streams.imu[i].q_world_imu * mount.q_base_sensor.conjugate();
      heading(r.t_s, YawOfRotation(q_wb.toRotationMatrix()));
    }
    while (gi < streams.gps.size() && streams.gps[gi].t_s <= r.t_s) {
      ++out.gps_readings;
      if (fuse_gps) {
        const PositionInput& fix = streams.gps[gi];
        Eigen::Matrix3d cov = fix.covariance;
        if (robot.gps.sigma_m > 0.0 || !cov.allFinite()) {
          const double s = robot.gps.sigma_m > 0.0 ? robot.gps.sigma_m : 5.0;
          cov = s * s * Eigen::Matrix3d::Identity();
        }
        odo.AddPosition(fix.p_map, gps_lever, cov, robot.gps.gate_nis);
      }
      ++gi;
    }
    TrackRow row;
    row.t_s = r.t_s;
    row.q_map_base = odo.filter().attitude();
    row.p_map = odo.filter().position();
    const Eigen::Matrix3d Pp =
        odo.filter().covariance().block<3, 3>(kPositionIndex, kPositionIndex);
    row.p_sigma_m = Pp.diagonal().cwiseMax(0.0).cwiseSqrt();
    row.yaw_sigma_rad = std::sqrt(std::max(odo.filter().YawVariance(), 0.0));
    if (g) row.gravity = static_cast<uint8_t>(g->outcome);
    row.in_disturbance = odo.disturbed();
    row.stopped = odo.stopped();
    row.wheel_only_xy = wheel_only.pose().translation().head<2>();
    row.dead_reckoning_xy = Eigen::Vector2d(dr_x, dr_y);
    out.rows.push_back(row);
    gated.Step(r.t_s, row.gravity == 1 || row.gravity == 2 || row.gravity == 3);
    stopped.Step(r.t_s, row.stopped);
  }
  gated.Close();
  stopped.Close();
  out.stats = odo.stats();
  out.disturbance_windows = odo.windows();
  out.final_pose = odo.Estimate();
  out.duration_s = base.back().t_s - t0;
  return out;
}

}  // namespace terramesh::estimation
