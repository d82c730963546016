// The shared read -> update -> write cycle and its safety rules, on HAL fakes.
#include <gtest/gtest.h>

#include <limits>

#include "rov/core/decoupled_model.hpp"
#include "rov/core/mrac.hpp"
#include "rov/hal/control_cycle.hpp"
#include "rov/hal/yaw_io.hpp"

namespace {

using Yaw = rov::core::MracController<rov::core::DecoupledModel<double, 1>>;
using rov::hal::MotionSample;
using rov::hal::Status;

class FakeSensor : public rov::hal::MotionSensor {
 public:
  Status next = Status::kOk;
  MotionSample sample{};
  Status read(MotionSample& out) override {
    if (next == Status::kOk) out = sample;
    return next;
  }
};

class FakeOutput : public rov::hal::ThrusterOutput {
 public:
  rov::hal::ThrusterSetpoints last{};
  int writes = 0;
  Status write(const rov::hal::ThrusterSetpoints& sp) override {
    last = sp;
    ++writes;
    return Status::kOk;
  }
  std::size_t thruster_count() const override { return 1; }
};

struct Rig {
  Yaw ctrl;
  rov::hal::YawIo<Yaw> io;
  FakeSensor sensor;
  FakeOutput out;
  rov::hal::ControlCycle<Yaw, rov::hal::YawIo<Yaw>> cycle{ctrl, io, sensor, out, 3};
  Yaw::Reference ref;
  Rig() {
    Yaw::Config c;
    c.gamma_inv << 1000.0, 100.0;
    c.theta0 << 200.0, 50.0;
    EXPECT_EQ(ctrl.configure(c), rov::core::ConfigError::kOk);
    ref.r << 1.0;
    sensor.sample.valid_mask = (1U << 5) | (1U << 11);
  }
  void tick(std::int64_t stamp) {
    sensor.sample.stamp_ns = stamp;
    cycle.run_once(ref, 0.02);
  }
};

TEST(ControlCycle, NoSampleYetSendsZero) {
  Rig rig;
  rig.sensor.next = Status::kNoData;
  rig.cycle.run_once(rig.ref, 0.02);
  EXPECT_EQ(rig.out.writes, 1);
  EXPECT_EQ(rig.out.last.thrust[0], 0.0);
  EXPECT_EQ(rig.cycle.counters().stale_cycles, 1U);
}

TEST(ControlCycle, ControlsWithFreshDataAndZeroesAfterStaleLimit) {
  Rig rig;
  rig.tick(0);
  EXPECT_GT(rig.out.last.thrust[0], 0.0);  // r = 1 ahead: positive yaw torque
  rig.sensor.next = Status::kNoData;
  rig.tick(1);
  EXPECT_NE(rig.out.last.thrust[0], 0.0) << "1 missed sample: still within the limit";
  rig.tick(2);
  EXPECT_NE(rig.out.last.thrust[0], 0.0) << "2 missed samples: still within the limit";
  rig.tick(3);
  EXPECT_EQ(rig.out.last.thrust[0], 0.0) << "3 missed samples: stale, zero thrust";
  EXPECT_EQ(rig.cycle.counters().stale_cycles, 1U);
  rig.sensor.next = Status::kOk;
  rig.tick(4);
  EXPECT_NE(rig.out.last.thrust[0], 0.0);
}

TEST(ControlCycle, InvalidSampleIsNotUsed) {
  Rig rig;
  rig.sensor.next = Status::kInvalid;
  rig.tick(0);
  EXPECT_EQ(rig.out.last.thrust[0], 0.0);
  rig.sensor.next = Status::kOk;
  rig.sensor.sample.valid_mask = 1U << 5;  // heading without yaw rate
  rig.tick(1);
  EXPECT_EQ(rig.out.last.thrust[0], 0.0);
}

TEST(ControlCycle, SampleMissingARequiredFieldIsDroppedAndTheLastUsableOneAges) {
  Rig rig;
  rig.sensor.sample.eta[5] = 0.5;
  rig.tick(0);
  const double good = rig.out.last.thrust[0];
  ASSERT_NE(good, 0.0);
  rig.sensor.sample.valid_mask = 1U << 5;  // heading without yaw rate: not usable
  rig.sensor.sample.eta[5] = -3.0;         // must not reach the controller or the unwrapper
  rig.tick(1);
  EXPECT_NE(rig.out.last.thrust[0], 0.0) << "the last usable sample is 1 cycle old: still controlled";
  EXPECT_EQ(rig.cycle.counters().unusable_samples, 1U);
  EXPECT_EQ(rig.cycle.counters().stale_cycles, 0U);
  EXPECT_EQ(rig.cycle.sample_age_cycles(), 1U);
  EXPECT_EQ(rig.cycle.last_sample().stamp_ns, 0);
  EXPECT_EQ(rig.io.heading_rad(), 0.5);
  rig.sensor.sample.valid_mask = (1U << 5) | (1U << 11);
  rig.sensor.sample.eta[5] = 0.5;
  rig.tick(2);
  EXPECT_NE(rig.out.last.thrust[0], 0.0);
  EXPECT_EQ(rig.cycle.sample_age_cycles(), 0U);
  EXPECT_EQ(rig.cycle.counters().unusable_samples, 1U);
}

TEST(ControlCycle, RunOfUnusableSamplesZeroesAtTheStaleLimit) {
  Rig rig;
  rig.tick(0);
  ASSERT_NE(rig.out.last.thrust[0], 0.0);
  rig.sensor.sample.valid_mask = 1U << 11;  // yaw rate without heading
  rig.tick(1);
  EXPECT_NE(rig.out.last.thrust[0], 0.0);
  rig.tick(2);
  EXPECT_NE(rig.out.last.thrust[0], 0.0);
  rov::hal::CycleReport rep = rig.cycle.run_once(rig.ref, 0.02);
  EXPECT_EQ(rig.out.last.thrust[0], 0.0) << "3 cycles without a usable sample: stale, zero thrust";
  EXPECT_TRUE(rep.stale);
  EXPECT_TRUE(rep.unusable_sample);
  EXPECT_EQ(rig.cycle.counters().unusable_samples, 3U);
  EXPECT_EQ(rig.cycle.counters().stale_cycles, 1U);
  // Open-loop and given-setpoint cycles follow the same rule.
  EXPECT_TRUE(rig.cycle.run_with_setpoints(rov::hal::ThrusterSetpoints{}).stale);
  EXPECT_EQ(rig.cycle.counters().unusable_samples, 4U);
}

TEST(ControlCycle, RefusedStepSendsZero) {
  Rig rig;
  rig.tick(0);
  rig.cycle.run_once(rig.ref, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(rig.out.last.thrust[0], 0.0);
  EXPECT_EQ(rig.cycle.counters().refused_steps, 1U);
  rig.sensor.sample.eta[5] = std::numeric_limits<double>::quiet_NaN();
  rig.tick(1);
  EXPECT_EQ(rig.out.last.thrust[0], 0.0);
  EXPECT_EQ(rig.cycle.counters().refused_steps, 2U);
}

TEST(ControlCycle, HeadingIsUnwrappedAcrossPlusMinusPi) {
  Rig rig;
  rig.sensor.sample.eta[5] = 3.1;
  rig.tick(0);
  rig.sensor.sample.eta[5] = -3.1;  // crossed +pi going up: continuous heading 2 pi - 3.1
  rig.tick(1);
  EXPECT_NEAR(rig.io.heading_rad(), 2.0 * 3.14159265358979323846 - 3.1, 1e-12);
}

}  // namespace
