#include "app.hpp"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "rov/core/angle.hpp"

namespace rov::fw {

std::uint16_t required_motion_mask(std::uint32_t dof_mask) {
  std::uint16_t m = (1U << 3) | (1U << 4) | (1U << 5);
  for (unsigned i = 3; i < 6; ++i) {
    if (((dof_mask >> i) & 1U) != 0U) m = static_cast<std::uint16_t>(m | (1U << (6U + i)));
  }
  return m;
}

std::uint16_t esc_pwm_us(const rov::core::ThrustCurve<double>& curve, bool reversed, double thrust_n) {
  const double u = (reversed ? -1.0 : 1.0) * curve.command(thrust_n);
  return static_cast<std::uint16_t>(std::lround(std::clamp(1500.0 + 400.0 * u, 1100.0, 1900.0)));
}

FirmwareApp::FirmwareApp(const FirmwareConfig& cfg, rov::hal::MotionSensor& sensor, rov::hal::ThrusterOutput& output,
                         const rov::hal::EscMonitor* escs, const BusHealth* bus, TelemetryLog* log)
    : cfg_(cfg),
      sensor_(sensor),
      output_(output),
      escs_(escs),
      bus_(bus),
      log_(log),
      ctrl_(rov::config::SixDofModel{}, rov::core::AllocationSaturation<double, 8>(&alloc_)),
      io_(alloc_, required_motion_mask(cfg.controller.dof_mask)),
      cycle_(ctrl_, io_, sensor_, output_, 3),
      sup_(SupervisorConfig{cfg.vehicle.thrusters.size(), cfg.esc_timeout_ns, cfg.require_escs && escs != nullptr}),
      params_(cfg.pilot) {
  // RMA judges the controller's command plus the pilot's open-loop wrench (STABILIZE).
  ctrl_.set_saturation(rov::core::AllocationSaturation<double, 8>(&alloc_, &io_.feedforward()));
}

std::string FirmwareApp::init(std::int64_t now_ns) {
  const auto aerr = rov::config::make_allocator(cfg_.vehicle, cfg_.controller.dof_mask, 0U, alloc_);
  if (aerr != rov::core::AllocationError::kOk) return std::string("thruster allocation: ") + rov::core::to_string(aerr);
  const auto cerr = ctrl_.configure(rov::config::make_controller_config(cfg_.controller, 1.0 / cfg_.rate_hz));
  if (cerr != rov::core::ConfigError::kOk) return std::string("controller: ") + rov::core::to_string(cerr);
  const OpReply m = PilotModes::can_enter(cfg_.initial_mode);
  if (!m.ok()) return std::string("[pilot] initial_mode: ") + m.why;
  deliverable_ = alloc_.deliverable();
  const std::size_t nthr = std::min(cfg_.vehicle.thrusters.size(), curves_.size());
  for (std::size_t j = 0; j < nthr; ++j) curves_[j] = rov::config::thrust_curve(cfg_.vehicle.thrusters[j]);
  motor_test_.configure(curves_.data(), nthr);
  if (!esc_follow_.configure(cfg_.esc_follow, curves_.data(), nthr)) return "[can] follow_*: invalid";
  modes_.enter(cfg_.initial_mode, PilotModes::Vec6::Zero());
  ref_.r = modes_.reference();
  start_ns_ = now_ns;
  sup_.start(now_ns);
  fill_state(now_ns);
  return {};
}

SupervisorInputs FirmwareApp::inputs(std::int64_t now_ns) const {
  SupervisorInputs in;
  in.now_ns = now_ns;
  in.motion_stale = last_stale_;
  in.motion_frozen = sensor_.frozen();
  in.nonfinite = last_nonfinite_;
  in.bus_off = bus_ != nullptr && bus_->bus_off();
  if (escs_ != nullptr) {
    for (std::size_t j = 0; j < escs_->esc_count() && j < 8; ++j) {
      const auto t = escs_->esc(j);
      in.esc_ever_seen[j] = t.ever_seen;
      in.esc_last_seen_ns[j] = t.last_seen_ns;
      in.esc_not_following[j] = esc_follow_.not_following(j);
    }
  }
  return in;
}

void FirmwareApp::judge_escs(std::int64_t now_ns) {
  // The command sent in the last cycle against the rpm reported since (esc_follow_monitor.hpp).
  if (escs_ == nullptr || !cfg_.require_escs || !cfg_.esc_follow.enabled) return;
  const double dt_s = follow_last_ns_ == 0 ? 0.0 : static_cast<double>(now_ns - follow_last_ns_) * 1e-9;
  follow_last_ns_ = now_ns;
  const auto& sp = cycle_.last_setpoints();
  const std::size_t n = std::min({escs_->esc_count(), cfg_.vehicle.thrusters.size(), curves_.size()});
  for (std::size_t j = 0; j < n; ++j) {
    const auto t = escs_->esc(j);
    if (!t.ever_seen) continue;
    const double u = j < sp.count ? curves_[j].command(sp.thrust[j]) : 0.0;
    const double rpm = (cfg_.vehicle.thrusters[j].reversed ? -1.0 : 1.0) * static_cast<double>(t.rpm);
    const double age_s = static_cast<double>(now_ns - t.last_seen_ns) * 1e-9;
    if (esc_follow_.update(j, u, rpm, age_s, dt_s))
      say(Severity::kError, "Thruster %zu failed: ESC not following", j + 1);
  }
}

void FirmwareApp::rebuild_allocation() {
  const auto err = rov::config::make_allocator(cfg_.vehicle, cfg_.controller.dof_mask, sup_.failed_mask(), alloc_);
  sup_.set_allocation_ok(err == rov::core::AllocationError::kOk);
  deliverable_ = alloc_.deliverable();
}

PilotModes::Vec6 FirmwareApp::pose() const {
  const auto& smp = cycle_.last_sample();
  PilotModes::Vec6 eta;
  for (int i = 0; i < 6; ++i) eta(i) = smp.eta[static_cast<std::size_t>(i)];
  eta(5) = io_.heading_rad();
  return eta;
}

void FirmwareApp::say(Severity sev, const char* fmt, ...) {
  if (text_count_ == texts_.size()) {  // full: drop the oldest
    text_head_ = (text_head_ + 1) % texts_.size();
    --text_count_;
    ++texts_dropped_;
  }
  StatusText& t = texts_[(text_head_ + text_count_) % texts_.size()];
  t.severity = sev;
  va_list ap;
  va_start(ap, fmt);
  const int len = std::vsnprintf(t.text, sizeof t.text, fmt, ap);
  va_end(ap);
  // STATUSTEXT carries 50 characters; a longer text is a defect of its wording, so it is counted
  // (status_texts_truncated(), asserted zero by the unit tests for every text the app can say).
  if (len < 0 || static_cast<std::size_t>(len) >= sizeof t.text) ++texts_truncated_;
  ++text_count_;
}

bool FirmwareApp::pop_status_text(StatusText& out) {
  if (text_count_ == 0) return false;
  out = texts_[text_head_];
  text_head_ = (text_head_ + 1) % texts_.size();
  --text_count_;
  return true;
}

void FirmwareApp::announce_alarms(std::int64_t now_ns) {
  // Each alarm is said when it becomes active, at most once per 10 s (an overrun that comes
  // and goes under load does not flood the link).
  constexpr std::int64_t kRepeatNs = 10'000'000'000;
  const std::uint32_t active = sup_.active();
  for (unsigned b = 0; b < 8; ++b) {
    const std::uint32_t bit = 1U << b;
    if ((active & bit) == 0U) {
      announced_ &= ~bit;
      continue;
    }
    if ((announced_ & bit) != 0U) continue;
    announced_ |= bit;
    if (announced_ns_[b] != 0 && now_ns - announced_ns_[b] < kRepeatNs) continue;
    announced_ns_[b] = now_ns;
    char name[96];
    const bool critical =
        bit == kAlarmMotionStale || bit == kAlarmNonFinite || bit == kAlarmBusOff || bit == kAlarmAllocation;
    say(critical ? Severity::kCritical : Severity::kWarning, "Alarm: %s", alarm_names(bit, name, sizeof name));
  }
}

void FirmwareApp::cycle(std::int64_t now_ns, double dt_s, bool overran, std::int64_t wake_latency_ns) {
  // The navigation estimate first: a mode whose source is gone falls back before the
  // controller steps (POSHOLD -> ALT_HOLD -> STABILIZE; attitude stays closed loop, so a
  // fallback never zeroes the thrusters of a vehicle that still has attitude).
  if (nav_ != nullptr) {
    (void)nav_->update();
    nav_avail_ = nav_->availability();
  }
  const FlightMode was = modes_.mode();
  const FlightMode fb = PilotModes::fallback(was, nav_avail_);
  if (fb != was) {
    ++nav_fallbacks_;
    modes_.enter(fb, pose());
    ref_.r = modes_.reference();
    ctrl_.restart_reference();
    if (fb == FlightMode::kAltHold) {
      say(Severity::kCritical, "Position lost: %s -> ALT_HOLD", to_string(was));
    } else {
      say(Severity::kCritical, "Depth sensor error: %s -> %s", to_string(was), to_string(fb));
    }
  }
  judge_escs(now_ns);
  SupervisorInputs in = inputs(now_ns);
  in.overrun = overran;
  const SupervisorOutput s = sup_.update(in);
  if (s.failed_changed) {
    rebuild_allocation();
  }
  if (s.disarmed_now) say(Severity::kCritical, "Disarmed: %s", sup_.last_disarm_reason());
  announce_alarms(now_ns);

  const LinkFailsafe::Output lf = link_fs_.update(now_ns, armed(), params_);
  if (lf.pilot_lost_now) say(Severity::kCritical, "Lost manual control");
  if (lf.pilot_back_now) say(Severity::kInfo, "Manual control regained");
  if (lf.gcs_lost_now) say(Severity::kCritical, "GCS heartbeat lost");
  if (lf.disarm && armed()) {
    sup_.request_disarm();
    say(Severity::kCritical, "Disarmed: %s failsafe", lf.gcs_lost_now ? "GCS" : "pilot input");
  }

  const StickInput sticks = lf.neutral_sticks ? StickInput{} : normalize_sticks(sticks_);
  PilotModes::ReferenceState rs;
  rs.valid = ctrl_.active_mask();
  rs.x_d = ctrl_.x_d();
  rs.xdot_d = ctrl_.xdot_d();
  rs.omega0 = ctrl_.config().omega0_rad_s;
  rs.zeta = ctrl_.config().zeta;
  const PilotModes::Output out = modes_.update(sticks, pose(), deliverable_, params_, dt_s, rs);
  ref_.r = out.r;
  // The mode decides which of the configured DOFs are closed loop (depth only in ALT_HOLD and
  // POSHOLD, position only in POSHOLD); the others get the pilot's open-loop wrench.
  if (out.closed_loop) ctrl_.set_active_mask(out.dofs);
  io_.set_feedforward(armed() ? out.feedforward : PilotModes::Vec6::Zero());

  // Adaptation gates of the owner (the controller has its own error gate): held on deck or
  // near the surface (with a depth sensor), and after a cycle whose wrench the allocation had
  // to scale down (the thrusters did not give what the model asked for).
  const auto& cs = cfg_.controller;
  const bool shallow =
      cs.gate_min_depth_m > 0.0 && nav_avail_.depth && cycle_.last_sample().eta[2] < cs.gate_min_depth_m;
  const bool saturated = cs.gate_min_desat_scale > 0.0 && io_.last_scale() < cs.gate_min_desat_scale;
  ctrl_.set_adaptation_enabled(!shallow && !saturated);
  const bool control = s.control && armed();
  if (armed() && motor_test_.active(now_ns)) motor_test_.stop();
  if (motor_test_.active(now_ns)) {
    rov::hal::ThrusterSetpoints sp;
    motor_test_.setpoints(now_ns, sp);
    last_ = cycle_.run_with_setpoints(sp);
  } else if (out.closed_loop) {
    last_ = cycle_.run_once(ref_, dt_s, control);
  } else {
    last_ = cycle_.run_open_loop(control);
  }
  last_stale_ = last_.stale;
  last_nonfinite_ = last_.nonfinite;
  if (last_.stale && armed()) {
    // Zero was sent this cycle; disarm now rather than at the next update.
    if (sup_.update(inputs(now_ns)).disarmed_now) say(Severity::kCritical, "Disarmed: %s", sup_.last_disarm_reason());
  }
  service_estimate_store(now_ns);
  fill_state(now_ns);
  log_cycle(now_ns, wake_latency_ns);
}

std::uint64_t FirmwareApp::estimate_hash() const { return rov::fw::estimate_hash(cfg_.vehicle, ctrl_.config()); }

bool FirmwareApp::set_estimates(const EstimateVec& theta) {
  Controller::ParamVec t;
  for (std::size_t j = 0; j < theta.size(); ++j) t(static_cast<Eigen::Index>(j)) = theta[j];
  return ctrl_.set_estimate(t);
}

EstimateVec FirmwareApp::estimates() const {
  EstimateVec theta{};
  for (std::size_t j = 0; j < theta.size(); ++j) theta[j] = ctrl_.theta_hat()(static_cast<Eigen::Index>(j));
  return theta;
}

void FirmwareApp::save_estimates() { save_pending_ = true; }

OpReply FirmwareApp::reset_estimates() {
  if (armed()) return OpReply{OpResult::kTemporarilyRejected, "disarm first"};
  (void)ctrl_.set_estimate(ctrl_.config().theta0);
  say(Severity::kInfo, "Estimates reset to the configuration");
  save_pending_ = true;
  return OpReply{OpResult::kAccepted, ""};
}

void FirmwareApp::service_estimate_store(std::int64_t now_ns) {
  // EST_RESET over the operator link: an action parameter, read back as 0.
  if (params_.estimate_reset != 0) {
    params_.estimate_reset = 0;
    const OpReply r = reset_estimates();
    if (!r.ok()) say(Severity::kWarning, "Estimates not reset: %s", r.why);
  }
  const bool now_armed = armed();
  if (was_armed_ && !now_armed) save_pending_ = true;    // every disarm
  if (now_armed && !was_armed_) last_save_ns_ = now_ns;  // the period counts from the arm
  if (now_armed && save_interval_ns_ > 0 && now_ns - last_save_ns_ >= save_interval_ns_) save_pending_ = true;
  was_armed_ = now_armed;
  if (!save_pending_ || store_ == nullptr) return;
  if (store_->post(estimates())) {  // a try-lock: when the writer holds the slot, again next cycle
    save_pending_ = false;
    last_save_ns_ = now_ns;
    ++saves_posted_;
  }
}

void FirmwareApp::fill_state(std::int64_t now_ns) {
  VehicleState& v = state_;
  v.time_boot_ms = static_cast<std::uint32_t>((now_ns - start_ns_) / 1'000'000);
  v.armed = armed();
  v.mode = modes_.mode();
  v.alarms_active = sup_.active();
  v.alarms_latched = sup_.latched();
  const bool failsafe = link_fs_.pilot_lost() || link_fs_.gcs_lost();
  v.system_status = (v.alarms_active != 0U || failsafe) ? 5 : (v.armed ? 4 : 3);
  const auto& smp = cycle_.last_sample();
  v.motion_valid = !last_stale_ && !sensor_.frozen();
  v.depth_present = nav_ != nullptr && nav_->depth_fitted();
  v.depth_healthy = nav_avail_.depth;
  v.depth_m = nav_avail_.depth ? smp.eta[2] : 0.0;
  v.roll_rad = smp.eta[3];
  v.pitch_rad = smp.eta[4];
  v.yaw_rad = rov::core::wrap_pi(smp.eta[5]);
  v.roll_rate_rad_s = smp.nu[3];
  v.pitch_rate_rad_s = smp.nu[4];
  v.yaw_rate_rad_s = smp.nu[5];
  double hdg = std::fmod(smp.eta[5] * 180.0 / 3.14159265358979323846, 360.0);
  if (hdg < 0.0) hdg += 360.0;
  v.heading_deg = hdg;
  const auto& sp = cycle_.last_setpoints();
  v.thrusters = cfg_.vehicle.thrusters.size();
  for (std::size_t j = 0; j < 8; ++j) {
    const double f = j < sp.count ? sp.thrust[j] : 0.0;
    v.thrust_n[j] = f;
    // The ESC's command, as the thruster bus sends it (negated for a `reversed` thruster).
    v.pwm_us[j] = j < v.thrusters ? esc_pwm_us(curves_[j], cfg_.vehicle.thrusters[j].reversed, f) : 1500;
  }
  v.escs_present = escs_ != nullptr && cfg_.require_escs;
  v.thrusters_failed = sup_.failed_mask();
  double vsum = 0.0, isum = 0.0;
  int alive = 0;
  if (escs_ != nullptr) {
    const SupervisorInputs in = inputs(now_ns);
    for (std::size_t j = 0; j < escs_->esc_count() && j < 8; ++j) {
      v.esc[j] = escs_->esc(j);
      v.esc_alive[j] = sup_.esc_alive(in, j);
      if (v.esc_alive[j]) {
        vsum += static_cast<double>(v.esc[j].voltage_v);
        isum += static_cast<double>(v.esc[j].current_a);
        ++alive;
      }
    }
  }
  v.battery_voltage_v = alive > 0 ? vsum / alive : -1.0;
  v.battery_current_a = alive > 0 ? isum : -1.0;
  const double heave = alloc_.wrench(Eigen::Map<const Eigen::Matrix<double, 8, 1>>(v.thrust_n.data()))(2);
  v.vertical_throttle_pct = deliverable_(2) > 0.0 ? std::min(100.0, 100.0 * std::fabs(heave) / deliverable_(2)) : 0.0;
  v.dof_mask = cfg_.controller.dof_mask;
  const auto& th = ctrl_.theta_hat();
  for (int i = 0; i < 6; ++i) {
    v.mass_hat[static_cast<std::size_t>(i)] = th(rov::config::SixDofModel::kMass + i);
    v.damping_hat[static_cast<std::size_t>(i)] = th(rov::config::SixDofModel::kLinearDamping + i);
  }
  v.net_weight_hat_n = th(rov::config::SixDofModel::kNetWeight);
  v.adapting = last_.controlled && modes_.mode() != FlightMode::kManual;
  // MRU samples dropped for a required field not valid (saturating).
  const std::uint64_t unusable = cycle_.counters().unusable_samples;
  v.mru_bad_frames = unusable > UINT32_MAX ? UINT32_MAX : static_cast<std::uint32_t>(unusable);
  v.loop_overruns = sup_.overruns();
  v.motor_test_active = motor_test_.active(now_ns);
}

void FirmwareApp::log_cycle(std::int64_t now_ns, std::int64_t wake_latency_ns) {
  if (log_ == nullptr) return;
  TelemetryRecord r;
  r.t_ns = now_ns;
  r.state = armed() ? 1 : 0;
  r.alarms = sup_.active();
  const auto& smp = cycle_.last_sample();
  for (std::size_t i = 0; i < 6; ++i) {
    r.eta[i] = static_cast<float>(smp.eta[i]);
    r.nu[i] = static_cast<float>(smp.nu[i]);
    r.eta_d[i] = static_cast<float>(ctrl_.x_d()(static_cast<int>(i)));
    r.f_a[i] = static_cast<float>(ctrl_.f_a()(static_cast<int>(i)));
  }
  rov::config::SixDofAllocator::Thrusts f = rov::config::SixDofAllocator::Thrusts::Zero();
  const auto& sp = cycle_.last_setpoints();
  for (std::size_t j = 0; j < 8 && j < sp.count; ++j) {
    r.thrust[j] = static_cast<float>(sp.thrust[j]);
    f(static_cast<int>(j)) = sp.thrust[j];
  }
  const auto w = alloc_.wrench(f);
  for (int i = 0; i < 6; ++i) r.tau[static_cast<std::size_t>(i)] = static_cast<float>(w(i));
  r.m66 = static_cast<float>(ctrl_.theta_hat()(rov::config::SixDofModel::kMass + 5));
  r.dl66 = static_cast<float>(ctrl_.theta_hat()(rov::config::SixDofModel::kLinearDamping + 5));
  r.wmb = static_cast<float>(ctrl_.theta_hat()(rov::config::SixDofModel::kNetWeight));
  r.wake_latency_us = static_cast<float>(static_cast<double>(wake_latency_ns) * 1e-3);
  log_->push(r);
}

void FirmwareApp::manual_control(const PilotSticks& s, std::int64_t now_ns) {
  sticks_ = s;
  link_fs_.on_sticks(now_ns);
  const ButtonEvents e = buttons_.update(s.buttons);
  if (!e.any()) return;
  if (e.disarm) (void)arm(false, false, true, now_ns);
  if (e.arm) (void)arm(true, false, true, now_ns);
  if (e.manual) (void)set_mode(static_cast<std::uint32_t>(FlightMode::kManual), true, now_ns);
  if (e.stabilize) (void)set_mode(static_cast<std::uint32_t>(FlightMode::kStabilize), true, now_ns);
  if (e.depth_hold) (void)set_mode(static_cast<std::uint32_t>(FlightMode::kAltHold), true, now_ns);
  if (e.gain_up || e.gain_down) {
    params_.pilot_gain = step_gain(params_, e.gain_up);
    say(Severity::kInfo, "#Gain is %d%%", static_cast<int>(std::lround(params_.pilot_gain * 100.0)));
  }
}

OpReply FirmwareApp::arm(bool arm_it, bool /*force*/, bool from_link, std::int64_t now_ns) {
  // force (21196) is not honoured: the supervisor's preconditions are the vehicle's safety.
  if (!arm_it) {
    if (armed()) {
      sup_.request_disarm();
      say(Severity::kInfo, "Disarmed%s", from_link ? "" : " (maintenance socket)");
    }
    return {};
  }
  if (armed()) return {};
  if (motor_test_.active(now_ns)) motor_test_.stop();
  const char* why = sup_.request_arm(inputs(now_ns));
  if (why != nullptr) {
    say(Severity::kError, "Arm refused: %s", why);
    return {OpResult::kFailed, why};
  }
  // Bumpless: the mode's reference starts at the current pose (level in roll and pitch).
  modes_.enter(modes_.mode(), pose());
  ref_.r = modes_.reference();
  ctrl_.restart_reference();
  buttons_.reset();
  link_fs_.on_arm(now_ns);
  say(Severity::kInfo, "Armed in %s", to_string(modes_.mode()));
  return {};
}

OpReply FirmwareApp::set_mode(std::uint32_t custom_mode, bool /*from_link*/, std::int64_t /*now_ns*/) {
  const auto m = static_cast<FlightMode>(custom_mode);
  if (m == FlightMode::kPosHold && nav_ != nullptr && !nav_avail_.position && nav_avail_.velocity &&
      nav_->restart_position()) {
    // The position was lost in a DVL outage and the DVL is back: hold from here.
    nav_avail_ = nav_->availability();
    say(Severity::kInfo, "Position estimate restarted");
  }
  const OpReply r = PilotModes::can_enter(m, nav_avail_);
  if (!r.ok()) {
    if (std::strcmp(to_string(m), "UNKNOWN") == 0) {
      say(Severity::kWarning, "Mode %u refused: unknown mode", static_cast<unsigned>(custom_mode));
    } else {
      say(Severity::kWarning, "%s refused: %s", to_string(m), r.why);
    }
    return r;
  }
  if (m == modes_.mode()) return {};
  PilotModes::Vec6 eta = pose();
  if (m == FlightMode::kPosHold && nav_ != nullptr) {
    // The estimate's position now: the last cycle's sample has no x, y after a restart.
    const auto p = nav_->filter().position_m();
    eta(0) = p(0);
    eta(1) = p(1);
  }
  modes_.enter(m, eta);
  ref_.r = modes_.reference();
  ctrl_.restart_reference();
  say(Severity::kInfo, "Mode %s", to_string(m));
  return {};
}

OpReply FirmwareApp::motor_test(int motor, double throttle_pct, double seconds, std::int64_t now_ns) {
  const char* why = motor_test_.start(motor, throttle_pct, seconds, now_ns, armed(),
                                      params_.motor_test_max_throttle_pct, params_.motor_test_max_s);
  if (why != nullptr) {
    say(Severity::kWarning, "Motor test refused: %s", why);
    return {armed() ? OpResult::kDenied : OpResult::kFailed, why};
  }
  say(Severity::kInfo, "Motor test: motor %d at %.0f%% for %.1f s", motor, throttle_pct, seconds);
  return {};
}

rov::hal::Status FirmwareApp::send_zero() {
  rov::hal::ThrusterSetpoints sp;
  sp.count = output_.thruster_count();
  return output_.write(sp);
}

void FirmwareApp::command(const Command& c, std::int64_t now_ns, char* reply, std::size_t n) {
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  switch (c.kind) {
    case CommandKind::kArm: {
      const OpReply r = arm(true, false, false, now_ns);
      if (r.ok()) {
        std::snprintf(reply, n, "ok armed");
      } else {
        std::snprintf(reply, n, "error %s", r.why);
      }
      return;
    }
    case CommandKind::kDisarm:
      (void)arm(false, false, false, now_ns);
      std::snprintf(reply, n, "ok disarmed");
      return;
    case CommandKind::kDepth:
      if (modes_.mode() != FlightMode::kAltHold && modes_.mode() != FlightMode::kPosHold) {
        std::snprintf(reply, n, "error depth needs ALT_HOLD or POSHOLD (mode is %s)", to_string(modes_.mode()));
        return;
      }
      modes_.set_depth(c.value);
      ref_.r = modes_.reference();
      std::snprintf(reply, n, "ok depth %.2f", c.value);
      return;
    case CommandKind::kHold:
      if (modes_.mode() == FlightMode::kManual) {
        std::snprintf(reply, n, "error hold needs a closed-loop mode (mode is MANUAL)");
        return;
      }
      modes_.hold(pose());
      ref_.r = modes_.reference();
      std::snprintf(reply, n, "ok hold");
      return;
    case CommandKind::kHeading: {
      const FlightMode hm = modes_.mode();
      if (hm != FlightMode::kStabilize && hm != FlightMode::kAltHold && hm != FlightMode::kPosHold) {
        std::snprintf(reply, n, "error heading needs STABILIZE, ALT_HOLD or POSHOLD (mode is %s)", to_string(hm));
        return;
      }
      const double target = c.value / kDeg;
      const double r5 = modes_.reference()(5);
      modes_.set_heading(r5 + rov::core::wrap_pi(target - r5));
      ref_.r = modes_.reference();
      std::snprintf(reply, n, "ok heading %.2f", c.value);
      return;
    }
    case CommandKind::kClear: {
      const std::uint32_t before = sup_.failed_mask();
      for (std::size_t j = 0; j < EscFollowMonitor::kMax; ++j) esc_follow_.reset(j);
      sup_.clear(inputs(now_ns));
      if (sup_.failed_mask() != before) rebuild_allocation();  // thrusters back in service
      std::snprintf(reply, n, "ok cleared");
      return;
    }
    case CommandKind::kStatus: {
      char active[96], latched[96];
      const auto& smp = cycle_.last_sample();
      int used = std::snprintf(
          reply, n,
          "status state=%s alarms=%s latched=%s failed=0x%02x heading_deg=%.2f heading_ref_deg=%.2f roll_deg=%.2f "
          "pitch_deg=%.2f yaw_rate_deg_s=%.2f stale_cycles=%llu mru_unusable=%llu refused=%llu mode=%s gain=%.2f "
          "pilot=%s "
          "link_failsafe_gcs=%s statustext_dropped=%llu motor_test=%s%s%s",
          sup_.state() == ArmState::kArmed ? "armed" : "disarmed", alarm_names(sup_.active(), active, sizeof active),
          alarm_names(sup_.latched(), latched, sizeof latched), sup_.failed_mask(), io_.heading_rad() * kDeg,
          ref_.r(5) * kDeg, smp.eta[3] * kDeg, smp.eta[4] * kDeg, smp.nu[5] * kDeg,
          static_cast<unsigned long long>(cycle_.counters().stale_cycles),
          static_cast<unsigned long long>(cycle_.counters().unusable_samples),
          static_cast<unsigned long long>(cycle_.counters().refused_steps), to_string(modes_.mode()),
          params_.pilot_gain, link_fs_.pilot_lost() ? "lost" : "ok", link_fs_.gcs_lost() ? "lost" : "ok",
          static_cast<unsigned long long>(texts_dropped_), motor_test_.active(now_ns) ? "on" : "off",
          *extra_ != '\0' ? " " : "", extra_);
      if (nav_ != nullptr && used > 0 && static_cast<std::size_t>(used) < n) {
        const auto& f = nav_->filter();
        const auto p = f.position_m();
        const auto& nc = nav_->counters();
        used += std::snprintf(
            reply + used, n - static_cast<std::size_t>(used),
            " nav_depth=%s nav_position=%s nav_x_m=%.3f nav_y_m=%.3f nav_z_m=%.3f nav_xy_std_m=%.3f depth_ref_m=%.3f "
            "depth_raw_m=%.3f depth_samples=%llu depth_unusable=%llu depth_rejected=%u dvl_reports=%llu "
            "dvl_no_lock=%llu "
            "dvl_rejected=%u nav_fallbacks=%llu nav_position_restarts=%llu",
            nav_avail_.depth ? "ok" : "none", nav_avail_.position ? "ok" : "none", p(0), p(1), p(2),
            nav_->horizontal_std_m(), ref_.r(2), nav_->last_depth().depth_m,
            static_cast<unsigned long long>(nc.depth_samples), static_cast<unsigned long long>(nc.depth_unusable),
            f.counters().depth.rejected_gate + f.counters().depth.rejected_input + f.counters().depth.rejected_stale,
            static_cast<unsigned long long>(nc.dvl_reports), static_cast<unsigned long long>(nc.dvl_no_lock),
            f.counters().dvl.rejected_gate + f.counters().dvl.rejected_input + f.counters().dvl.rejected_stale,
            static_cast<unsigned long long>(nav_fallbacks_), static_cast<unsigned long long>(nc.position_restarts));
      }
      if (escs_ != nullptr) {
        const SupervisorInputs in = inputs(now_ns);
        for (std::size_t j = 0; j < escs_->esc_count() && used > 0 && static_cast<std::size_t>(used) < n; ++j) {
          const auto t = escs_->esc(j);
          used += std::snprintf(
              reply + used, n - static_cast<std::size_t>(used), " esc%zu=%s,rpm=%d,V=%.2f,A=%.2f,K=%.1f,err=%u", j + 1,
              !sup_.esc_alive(in, j)         ? "silent"
              : esc_follow_.not_following(j) ? "not_following"
                                             : "alive",
              static_cast<int>(t.rpm), static_cast<double>(t.voltage_v), static_cast<double>(t.current_a),
              static_cast<double>(t.temperature_k), static_cast<unsigned>(t.error_count));
        }
      }
      return;
    }
    case CommandKind::kMode: {
      const OpReply r = set_mode(static_cast<std::uint32_t>(c.mode), false, now_ns);
      if (r.ok()) {
        std::snprintf(reply, n, "ok mode %s", to_string(c.mode));
      } else {
        std::snprintf(reply, n, "error %s", r.why);
      }
      return;
    }
    case CommandKind::kMotorTest: {
      const OpReply r = motor_test(c.motor, c.throttle_pct, c.seconds, now_ns);
      if (r.ok()) {
        std::snprintf(reply, n, "ok motor-test %d %.1f %.1f", c.motor, c.throttle_pct, c.seconds);
      } else {
        std::snprintf(reply, n, "error %s", r.why);
      }
      return;
    }
    case CommandKind::kMotorTestStop:
      motor_test_.stop();
      std::snprintf(reply, n, "ok motor-test stopped");
      return;
    case CommandKind::kResetEstimates: {
      const OpReply r = reset_estimates();
      if (r.ok()) {
        std::snprintf(reply, n, "ok estimates reset");
      } else {
        std::snprintf(reply, n, "error %s", r.why);
      }
      return;
    }
    case CommandKind::kInvalid:
      std::snprintf(reply, n, "error %s", c.error);
      return;
  }
}

}  // namespace rov::fw
