#include "app.hpp"

#include <cmath>
#include <cstdio>

#include "rov/core/angle.hpp"

namespace rov::fw {

std::uint16_t required_motion_mask(std::uint32_t dof_mask) {
  std::uint16_t m = (1U << 3) | (1U << 4) | (1U << 5);
  for (unsigned i = 3; i < 6; ++i) {
    if (((dof_mask >> i) & 1U) != 0U) m = static_cast<std::uint16_t>(m | (1U << (6U + i)));
  }
  return m;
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
      sup_(SupervisorConfig{cfg.vehicle.thrusters.size(), cfg.esc_timeout_ns, cfg.require_escs && escs != nullptr}) {}

std::string FirmwareApp::init(std::int64_t now_ns) {
  const auto aerr = rov::config::make_allocator(cfg_.vehicle, cfg_.controller.dof_mask, 0U, alloc_);
  if (aerr != rov::core::AllocationError::kOk) return std::string("thruster allocation: ") + rov::core::to_string(aerr);
  const auto cerr = ctrl_.configure(rov::config::make_controller_config(cfg_.controller, 1.0 / cfg_.rate_hz));
  if (cerr != rov::core::ConfigError::kOk) return std::string("controller: ") + rov::core::to_string(cerr);
  sup_.start(now_ns);
  return {};
}

SupervisorInputs FirmwareApp::inputs(std::int64_t now_ns) const {
  SupervisorInputs in;
  in.now_ns = now_ns;
  in.motion_stale = last_stale_;
  in.nonfinite = last_nonfinite_;
  in.bus_off = bus_ != nullptr && bus_->bus_off();
  if (escs_ != nullptr) {
    for (std::size_t j = 0; j < escs_->esc_count() && j < 8; ++j) {
      const auto t = escs_->esc(j);
      in.esc_ever_seen[j] = t.ever_seen;
      in.esc_last_seen_ns[j] = t.last_seen_ns;
    }
  }
  return in;
}

void FirmwareApp::rebuild_allocation() {
  const auto err = rov::config::make_allocator(cfg_.vehicle, cfg_.controller.dof_mask, sup_.failed_mask(), alloc_);
  sup_.set_allocation_ok(err == rov::core::AllocationError::kOk);
}

void FirmwareApp::cycle(std::int64_t now_ns, double dt_s, bool overran, std::int64_t wake_latency_ns) {
  SupervisorInputs in = inputs(now_ns);
  in.overrun = overran;
  const SupervisorOutput s = sup_.update(in);
  if (s.failed_changed) {
    rebuild_allocation();
  }
  last_ = cycle_.run_once(ref_, dt_s, s.control && sup_.state() == ArmState::kArmed);
  last_stale_ = last_.stale;
  last_nonfinite_ = last_.nonfinite;
  if (last_.stale && sup_.state() == ArmState::kArmed) {
    // Zero was sent this cycle; disarm now rather than at the next update.
    (void)sup_.update(inputs(now_ns));
  }
  if (log_ != nullptr) {
    TelemetryRecord r;
    r.t_ns = now_ns;
    r.state = sup_.state() == ArmState::kArmed ? 1 : 0;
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
      if (sup_.state() == ArmState::kArmed) {
        std::snprintf(reply, n, "ok armed");
        return;
      }
      const char* why = sup_.request_arm(inputs(now_ns));
      if (why != nullptr) {
        std::snprintf(reply, n, "error %s", why);
        return;
      }
      // Hold the current heading, level in roll and pitch.
      ref_.r.setZero();
      ref_.r(5) = io_.heading_rad();
      ctrl_.restart_reference();
      std::snprintf(reply, n, "ok armed");
      return;
    }
    case CommandKind::kDisarm:
      sup_.request_disarm();
      std::snprintf(reply, n, "ok disarmed");
      return;
    case CommandKind::kHeading: {
      const double target = c.value / kDeg;
      ref_.r(5) += rov::core::wrap_pi(target - ref_.r(5));
      std::snprintf(reply, n, "ok heading %.2f", c.value);
      return;
    }
    case CommandKind::kClear: {
      const std::uint32_t before = sup_.failed_mask();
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
          "pitch_deg=%.2f yaw_rate_deg_s=%.2f stale_cycles=%llu refused=%llu%s%s",
          sup_.state() == ArmState::kArmed ? "armed" : "disarmed", alarm_names(sup_.active(), active, sizeof active),
          alarm_names(sup_.latched(), latched, sizeof latched), sup_.failed_mask(), io_.heading_rad() * kDeg,
          ref_.r(5) * kDeg, smp.eta[3] * kDeg, smp.eta[4] * kDeg, smp.nu[5] * kDeg,
          static_cast<unsigned long long>(cycle_.counters().stale_cycles),
          static_cast<unsigned long long>(cycle_.counters().refused_steps), *extra_ != '\0' ? " " : "", extra_);
      if (escs_ != nullptr) {
        const SupervisorInputs in = inputs(now_ns);
        for (std::size_t j = 0; j < escs_->esc_count() && used > 0 && static_cast<std::size_t>(used) < n; ++j) {
          const auto t = escs_->esc(j);
          used += std::snprintf(reply + used, n - static_cast<std::size_t>(used),
                                " esc%zu=%s,rpm=%d,V=%.2f,A=%.2f,K=%.1f,err=%u", j + 1,
                                sup_.esc_alive(in, j) ? "alive" : "silent", static_cast<int>(t.rpm),
                                static_cast<double>(t.voltage_v), static_cast<double>(t.current_a),
                                static_cast<double>(t.temperature_k), static_cast<unsigned>(t.error_count));
        }
      }
      return;
    }
    case CommandKind::kInvalid:
      std::snprintf(reply, n, "error %s", c.error);
      return;
  }
}

}  // namespace rov::fw
