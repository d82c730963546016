// One control cycle, read -> update -> write (the ros2_control shape), shared by the
// simulator and the firmware. It owns no loop and no timing: the caller (rov_sim's
// simulated-time loop, rov_firmware's real-time loop) calls run_once() once per period.
//
// Safety rules applied here, whatever the controller:
//  - no usable motion sample yet, or none for `stale_limit` cycles: zero thrust. A sample
//    the Io cannot use (a required field not valid) is dropped and counted; it does not
//    replace the last usable one, which ages as if nothing had arrived;
//  - a step the controller refuses (bad dt, non-finite input or output): zero thrust;
//  - the output's setpoints are checked finite before they are written.
#pragma once

#include <cmath>
#include <cstdint>

#include "rov/core/faults.hpp"
#include "rov/hal/hal.hpp"

namespace rov::hal {

struct CycleReport {
  Status sensor = Status::kNoData;  ///< what the motion sensor said this cycle
  Status output = Status::kOk;      ///< what the thruster output said
  bool controlled = false;          ///< false: zero thrust was sent (see the counters)
  bool stale = false;               ///< motion data missing or older than the stale limit
  bool unusable_sample = false;     ///< the sensor gave a sample the Io could not use (dropped)
  bool nonfinite = false;           ///< the controller or the setpoints produced a non-finite value
  core::FaultSet faults{};          ///< controller faults of this cycle
};

struct CycleCounters {
  std::uint64_t cycles = 0;
  std::uint64_t stale_cycles = 0;      ///< cycles sent as zero because motion data was stale
  std::uint64_t refused_steps = 0;     ///< cycles the controller refused
  std::uint64_t output_errors = 0;     ///< writes that did not return kOk
  std::uint64_t unusable_samples = 0;  ///< kOk samples dropped: a required field not valid
};

/// Io maps between the HAL and the controller:
///   bool Io::measurement(const MotionSample&, typename Controller::Measurement&)
///     (false: the sample lacks what the controller needs; the Io's own state is then unchanged)
///   void Io::setpoints(const typename Controller::Command&, ThrusterSetpoints&)
template <class Controller, class Io>
class ControlCycle {
 public:
  using Reference = typename Controller::Reference;

  ControlCycle(Controller& controller, Io& io, MotionSensor& sensor, ThrusterOutput& output,
               std::uint32_t stale_limit_cycles)
      : controller_(controller), io_(io), sensor_(sensor), output_(output), stale_limit_(stale_limit_cycles) {}

  /// One cycle. enabled = false (disarmed, failsafe) still reads the sensor, so staleness is
  /// tracked, but sends zero thrust without stepping the controller.
  CycleReport run_once(const Reference& ref, double dt_s, bool enabled = true) {
    CycleReport rep;
    read_sensor(rep);
    ThrusterSetpoints sp;
    sp.count = output_.thruster_count();
    typename Controller::Measurement meas;
    if (usable(meas, rep) && enabled) {
      const auto cmd = controller_.step(meas, ref, static_cast<typename Controller::S>(dt_s));
      rep.faults = cmd.faults;
      if (cmd.valid) {
        io_.setpoints(cmd, sp);
        check_finite(sp, rep);
      } else {
        ++counters_.refused_steps;
        rep.nonfinite = cmd.faults.has(core::Fault::kMeasurementNonFinite) ||
                        cmd.faults.has(core::Fault::kReferenceNonFinite) ||
                        cmd.faults.has(core::Fault::kCommandNonFinite);
      }
    }
    write(sp, rep);
    return rep;
  }

  /// One open-loop cycle (MANUAL): the same sensor and staleness rules, but the controller
  /// does not step (its estimates stay frozen) and the setpoints are Io::open_loop()'s.
  CycleReport run_open_loop(bool enabled) {
    CycleReport rep;
    read_sensor(rep);
    ThrusterSetpoints sp;
    sp.count = output_.thruster_count();
    typename Controller::Measurement meas;
    if (usable(meas, rep) && enabled) {
      io_.open_loop(sp);
      check_finite(sp, rep);
    }
    write(sp, rep);
    return rep;
  }

  /// One cycle that writes given setpoints (a disarmed motor test): the sensor is read so
  /// staleness stays tracked; non-finite setpoints are replaced by zero.
  CycleReport run_with_setpoints(const ThrusterSetpoints& given) {
    CycleReport rep;
    read_sensor(rep);
    rep.stale = !have_sample_ || age_cycles_ >= stale_limit_;
    if (rep.stale) ++counters_.stale_cycles;
    ThrusterSetpoints sp = given;
    sp.count = output_.thruster_count();
    if (!all_finite(sp)) {
      sp.thrust.fill(0.0);
      rep.nonfinite = true;
    }
    write(sp, rep);
    return rep;
  }

  [[nodiscard]] const CycleCounters& counters() const { return counters_; }
  [[nodiscard]] const MotionSample& last_sample() const { return last_; }
  /// Setpoints of the last write.
  [[nodiscard]] const ThrusterSetpoints& last_setpoints() const { return last_sp_; }
  /// Cycles since the last usable sample (0: fresh this cycle).
  [[nodiscard]] std::uint32_t sample_age_cycles() const { return have_sample_ ? age_cycles_ : UINT32_MAX; }

 private:
  void read_sensor(CycleReport& rep) {
    ++counters_.cycles;
    MotionSample sample;
    rep.sensor = sensor_.read(sample);
    if (rep.sensor == Status::kOk) {
      // Only a sample the Io can use replaces the last one (Io::measurement() leaves its own
      // state alone when it refuses a sample).
      typename Controller::Measurement probe;
      if (io_.measurement(sample, probe)) {
        last_ = sample;
        have_sample_ = true;
        age_cycles_ = 0;
        return;
      }
      ++counters_.unusable_samples;
      rep.unusable_sample = true;
    }
    if (age_cycles_ < UINT32_MAX) {
      ++age_cycles_;
    }
  }

  /// A fresh, usable sample for the controller; else counted and reported stale.
  bool usable(typename Controller::Measurement& meas, CycleReport& rep) {
    if (!have_sample_ || age_cycles_ >= stale_limit_ || !io_.measurement(last_, meas)) {
      ++counters_.stale_cycles;
      rep.stale = true;
      return false;
    }
    return true;
  }

  /// Setpoints to be written are finite, or all zero and reported non-finite.
  static void check_finite(ThrusterSetpoints& sp, CycleReport& rep) {
    rep.controlled = all_finite(sp);
    if (!rep.controlled) {
      sp.thrust.fill(0.0);
      rep.nonfinite = true;
    }
  }

  void write(const ThrusterSetpoints& sp, CycleReport& rep) {
    last_sp_ = sp;
    rep.output = output_.write(sp);
    if (rep.output != Status::kOk) {
      ++counters_.output_errors;
    }
  }

  static bool all_finite(const ThrusterSetpoints& sp) {
    for (std::size_t i = 0; i < sp.count && i < sp.thrust.size(); ++i) {
      if (!std::isfinite(sp.thrust[i])) {
        return false;
      }
    }
    return true;
  }

  Controller& controller_;
  Io& io_;
  MotionSensor& sensor_;
  ThrusterOutput& output_;
  std::uint32_t stale_limit_;
  std::uint32_t age_cycles_ = 0;
  bool have_sample_ = false;
  MotionSample last_{};
  ThrusterSetpoints last_sp_{};
  CycleCounters counters_{};
};

}  // namespace rov::hal
