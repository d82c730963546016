#include "nav_source.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace rov::fw {

namespace {

constexpr std::uint16_t eta_bit(unsigned i) { return static_cast<std::uint16_t>(1U << i); }
constexpr std::uint16_t nu_bit(unsigned i) { return static_cast<std::uint16_t>(1U << (6U + i)); }
/// A DVL report whose time of validity is this far past the newest MRU sample uses that
/// sample's attitude (the A50's stamp is before its transmission, so this is a margin only).
constexpr std::int64_t kAttitudeHoldNs = 50'000'000;

}  // namespace

NavMotionSource::NavMotionSource(rov::hal::MotionSensor& mru, rov::hal::DepthSensor* depth, rov::hal::Dvl* dvl)
    : mru_(mru), depth_(depth), dvl_(dvl) {}

std::string NavMotionSource::configure(const NavSettings& nav, const DvlSettings& dvl) {
  Filter::Config c;
  c.q_xy_m2_s3 = nav.q_xy_m2_s3;
  c.q_z_m2_s3 = nav.q_z_m2_s3;
  c.depth_std_m = nav.depth_std_m;
  c.depth_timeout_s = nav.depth_timeout_s;
  c.xy_std_max_m = nav.xy_std_max_m;
  c.xy_std_resume_m = nav.xy_std_resume_m;
  c.dvl_lever_arm_m = Filter::Vec3(dvl.lever_arm_m[0], dvl.lever_arm_m[1], dvl.lever_arm_m[2]);
  const rov::core::NavConfigError e = filter_.configure(c);
  if (e != rov::core::NavConfigError::kOk) return std::string("[nav]: ") + rov::core::to_string(e);
  started_ = false;
  return {};
}

rov::hal::Status NavMotionSource::update() {
  rov::hal::MotionSample s;
  status_ = mru_.read(s);
  fresh_ = status_ == rov::hal::Status::kOk;
  if (!fresh_) return status_;
  ++counters_.mru_samples;
  fuse(s);
  return status_;
}

void NavMotionSource::fuse(const rov::hal::MotionSample& s) {
  Filter::Attitude att;
  att.rpy_rad = Filter::Vec3(s.eta[3], s.eta[4], s.eta[5]);
  att.omega_rad_s = Filter::Vec3(s.nu[3], s.nu[4], s.nu[5]);
  (void)history_.push({s.stamp_ns, att});
  if (!started_) {
    (void)filter_.reset(Filter::Vec3(origin_north_m_, origin_east_m_, 0.0), s.stamp_ns);
    started_ = true;
  } else {
    // dt from the samples' own stamps; the filter refuses and counts a bad one.
    (void)filter_.predict(static_cast<double>(s.stamp_ns - last_stamp_ns_) * 1e-9, s.stamp_ns);
  }
  last_stamp_ns_ = s.stamp_ns;
  if (have_depth_) {
    have_depth_ = false;
    Filter::Depth d;
    d.stamp_ns = depth_sample_.stamp_ns;
    d.depth_m = depth_sample_.depth_m;
    (void)filter_.update_depth(d);
  }
  if (have_dvl_) {
    have_dvl_ = false;
    Filter::Attitude at;
    const auto look = history_.at(dvl_sample_.stamp_ns, kAttitudeHoldNs, at);
    if (look == rov::core::NavAttitudeLookup::kInterpolated || look == rov::core::NavAttitudeLookup::kHeldNewest) {
      Filter::Dvl m;
      m.stamp_ns = dvl_sample_.stamp_ns;
      m.v_m_s = Filter::Vec3(dvl_sample_.v_m_s[0], dvl_sample_.v_m_s[1], dvl_sample_.v_m_s[2]);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) m.cov_m2_s2(r, c) = dvl_sample_.cov_m2_s2[static_cast<std::size_t>(3 * r + c)];
      }
      m.valid = dvl_sample_.valid;
      (void)filter_.update_dvl(m, at);
    } else {
      ++counters_.dvl_no_attitude;
    }
  }

  fused_ = s;
  fused_.valid_mask = static_cast<std::uint16_t>(
      s.valid_mask & ~(eta_bit(0) | eta_bit(1) | eta_bit(2) | nu_bit(0) | nu_bit(1) | nu_bit(2)));
  for (std::size_t i = 0; i < 3; ++i) {
    fused_.eta[i] = 0.0;
    fused_.nu[i] = 0.0;
  }
  const Filter::Validity& v = filter_.validity();
  const Filter::Vec3 p = filter_.position_m();
  const NavAvailability a = availability();
  if (a.position) {
    fused_.eta[0] = p(0);
    fused_.eta[1] = p(1);
    fused_.valid_mask = static_cast<std::uint16_t>(fused_.valid_mask | eta_bit(0) | eta_bit(1));
  }
  if (a.depth) {
    fused_.eta[2] = p(2);
    fused_.valid_mask = static_cast<std::uint16_t>(fused_.valid_mask | eta_bit(2));
  }
  const Filter::Vec3 vn = filter_.velocity_m_s();
  if (a.position && v.vx && v.vy && v.vz) {
    const Filter::Vec3 vb = Filter::body_to_ned(att.rpy_rad).transpose() * vn;
    for (std::size_t i = 0; i < 3; ++i) fused_.nu[i] = vb(static_cast<int>(i));
    fused_.valid_mask = static_cast<std::uint16_t>(fused_.valid_mask | nu_bit(0) | nu_bit(1) | nu_bit(2));
  } else if (a.depth && v.vz) {
    const double c = std::cos(s.eta[3]) * std::cos(s.eta[4]);
    if (std::fabs(c) > 0.1) {
      fused_.nu[2] = vn(2) / c;
      fused_.valid_mask = static_cast<std::uint16_t>(fused_.valid_mask | nu_bit(2));
    }
  }
}

rov::hal::Status NavMotionSource::read(rov::hal::MotionSample& out) {
  if (!fresh_) return status_ == rov::hal::Status::kOk ? rov::hal::Status::kNoData : status_;
  fresh_ = false;
  out = fused_;
  return rov::hal::Status::kOk;
}

void NavMotionSource::service(std::int64_t now_ns) {
  if (depth_ != nullptr) {
    depth_->service(now_ns);
    rov::hal::DepthSample d;
    const rov::hal::Status st = depth_->read(d);
    if (st == rov::hal::Status::kOk && d.valid) {
      if (have_depth_) ++counters_.depth_overwritten;
      depth_sample_ = d;
      have_depth_ = true;
      last_depth_ = d;
      ++counters_.depth_samples;
    } else if (st == rov::hal::Status::kInvalid || (st == rov::hal::Status::kOk && !d.valid)) {
      last_depth_ = d;
      ++counters_.depth_unusable;
    }
  }
  if (dvl_ != nullptr) {
    dvl_->service(now_ns);
    rov::hal::DvlVelocitySample v;
    const rov::hal::Status st = dvl_->read_velocity(v);
    if (st == rov::hal::Status::kOk && v.valid) {
      if (have_dvl_) ++counters_.dvl_overwritten;
      dvl_sample_ = v;
      have_dvl_ = true;
      ++counters_.dvl_reports;
    } else if (st == rov::hal::Status::kInvalid || (st == rov::hal::Status::kOk && !v.valid)) {
      ++counters_.dvl_no_lock;
    }
    rov::hal::DvlPositionSample pos;
    (void)dvl_->read_position(pos);  // informational; taken so the backend does not count it as overwritten
  }
}

NavAvailability NavMotionSource::availability() const {
  NavAvailability a;
  if (!started_) return a;
  const Filter::Validity& v = filter_.validity();
  a.depth = depth_ != nullptr && v.z;
  a.velocity = dvl_ != nullptr && v.vx && v.vy && filter_.counters().dvl.accepted > 0U;
  a.position = a.depth && a.velocity && v.horizontal_position();
  return a;
}

bool NavMotionSource::restart_position() {
  const NavAvailability a = availability();
  if (a.position || !a.velocity) return false;
  const Filter::Vec3 p = filter_.position_m();
  if (!filter_.reset_horizontal_position(p(0), p(1))) return false;
  ++counters_.position_restarts;
  return true;
}

double NavMotionSource::horizontal_std_m() const {
  const Eigen::Matrix2d pxy = filter_.covariance().topLeftCorner<2, 2>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(pxy, Eigen::EigenvaluesOnly);
  const double lmax = es.eigenvalues()(1);
  return lmax > 0.0 ? std::sqrt(lmax) : 0.0;
}

}  // namespace rov::fw
