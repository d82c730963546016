// firmware/src/operator_link: MAVLink <-> OperatorPort against a fake port and transport.
#include "operator_link.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <set>
#include <string>

#include "fake_port.hpp"
#include "mav_test_util.hpp"

namespace {

using mavtest::Bytes;
constexpr std::int64_t kCycle = 20'000'000;

struct Rig {
  rov::fw::MavlinkConfig cfg;
  fake::Port port;
  fake::Transport tr;
  rov::fw::OperatorLink link{cfg, port, tr, "1.2.3", "abcdef0123"};
  mavtest::Packer gcs;
  std::int64_t now = 1'000'000'000;

  Rig() { port.st = fake::sample_state(); }
  void deliver(const Bytes& b) { tr.inbox.push_back(b); }
  /// Runs one loop cycle: service, then send_due.
  void cycle() {
    link.service(now);
    link.send_due(now);
    now += kCycle;
  }
  /// Everything sent so far, decoded, then forgotten.
  std::vector<mavlink_message_t> take() {
    std::vector<mavlink_message_t> out;
    for (const auto& d : tr.sent) {
      auto m = mavtest::split(d.data(), d.size());
      out.insert(out.end(), m.begin(), m.end());
    }
    tr.sent.clear();
    return out;
  }
  static std::vector<mavlink_message_t> of(const std::vector<mavlink_message_t>& all, std::uint32_t id) {
    std::vector<mavlink_message_t> out;
    for (const auto& m : all)
      if (m.msgid == id) out.push_back(m);
    return out;
  }
  std::vector<mavlink_command_ack_t> acks() {
    std::vector<mavlink_command_ack_t> out;
    for (const auto& m : of(take(), MAVLINK_MSG_ID_COMMAND_ACK)) {
      mavlink_command_ack_t a;
      mavlink_msg_command_ack_decode(&m, &a);
      out.push_back(a);
    }
    return out;
  }
};

std::vector<std::string> texts_of(const std::vector<mavlink_message_t>& all) {
  std::vector<std::string> out;
  for (const auto& m : Rig::of(all, MAVLINK_MSG_ID_STATUSTEXT)) {
    char t[51] = {};
    mavlink_msg_statustext_get_text(&m, t);
    out.emplace_back(t);
  }
  return out;
}

TEST(OperatorLink, GcsHeartbeatFeedsThePortAndSetsThePeer) {
  Rig r;
  r.cycle();
  EXPECT_TRUE(r.tr.sent.empty());  // nobody to send to yet
  r.deliver(r.gcs.heartbeat());
  r.cycle();
  EXPECT_EQ(r.port.heartbeats, 1);
  EXPECT_EQ(r.tr.peer_sets, 1);
  EXPECT_TRUE(r.link.gcs_seen());
  const auto sent = r.take();
  const auto hb = Rig::of(sent, MAVLINK_MSG_ID_HEARTBEAT);
  ASSERT_EQ(hb.size(), 1U);
  EXPECT_EQ(hb[0].sysid, 1);
  EXPECT_EQ(hb[0].compid, 1);
  EXPECT_EQ(mavlink_msg_heartbeat_get_type(&hb[0]), MAV_TYPE_SUBMARINE);
  EXPECT_EQ(mavlink_msg_heartbeat_get_autopilot(&hb[0]), MAV_AUTOPILOT_ARDUPILOTMEGA);
  EXPECT_EQ(mavlink_msg_heartbeat_get_custom_mode(&hb[0]), 0U);  // STABILIZE
  EXPECT_EQ(mavlink_msg_heartbeat_get_base_mode(&hb[0]), 0x51);
  // A HEARTBEAT of another type from the GCS sysid is not a ground station.
  r.deliver(r.gcs.heartbeat(MAV_TYPE_ONBOARD_CONTROLLER));
  r.cycle();
  EXPECT_EQ(r.port.heartbeats, 1);
  EXPECT_EQ(r.link.counters().heartbeats_not_gcs, 1U);
}

TEST(OperatorLink, ManualControlFromTheGcsOnly) {
  Rig r;
  r.deliver(r.gcs.manual(1, 100, -200, 700, 300, 0x0041, 0x0002));
  r.cycle();
  ASSERT_EQ(r.port.sticks, 1);
  EXPECT_EQ(r.port.last_sticks.x, 100);
  EXPECT_EQ(r.port.last_sticks.y, -200);
  EXPECT_EQ(r.port.last_sticks.z, 700);
  EXPECT_EQ(r.port.last_sticks.r, 300);
  EXPECT_EQ(r.port.last_sticks.buttons, 0x00020041U);
  mavtest::Packer intruder;
  intruder.sysid = 254;
  r.deliver(intruder.manual(1, 1000, 0, 1000, 0));
  r.deliver(intruder.heartbeat());
  r.deliver(r.gcs.manual(2, 1000, 0, 1000, 0));  // for another vehicle
  r.cycle();
  EXPECT_EQ(r.port.sticks, 1);
  EXPECT_EQ(r.port.heartbeats, 0);
  EXPECT_EQ(r.link.rx_counters().wrong_sysid, 2U);
  EXPECT_EQ(r.link.rx_counters().wrong_target, 1U);
}

TEST(OperatorLink, ArmAcceptedAndRefused) {
  Rig r;
  r.deliver(r.gcs.heartbeat());
  r.cycle();
  r.take();
  r.deliver(r.gcs.command(MAV_CMD_COMPONENT_ARM_DISARM, 1.0F));
  r.link.service(r.now);
  auto acks = r.acks();  // the ACK goes out in service, the same cycle
  ASSERT_EQ(acks.size(), 1U);
  EXPECT_EQ(acks[0].command, MAV_CMD_COMPONENT_ARM_DISARM);
  EXPECT_EQ(acks[0].result, MAV_RESULT_ACCEPTED);
  EXPECT_EQ(acks[0].target_system, 255);
  EXPECT_EQ(acks[0].target_component, 190);
  EXPECT_TRUE(r.port.last_arm);
  EXPECT_FALSE(r.port.last_force);
  EXPECT_TRUE(r.port.last_from_link);
  r.link.send_due(r.now);
  r.now += kCycle;
  // Refused by the port: DENIED, and the port's reason goes out as STATUSTEXT.
  r.port.arm_reply = {rov::fw::OpResult::kDenied, "Arm: MRU not valid"};
  r.deliver(r.gcs.command(MAV_CMD_COMPONENT_ARM_DISARM, 1.0F, 21196.0F));
  r.cycle();
  const auto sent = r.take();
  const auto ack = Rig::of(sent, MAVLINK_MSG_ID_COMMAND_ACK);
  ASSERT_EQ(ack.size(), 1U);
  EXPECT_EQ(mavlink_msg_command_ack_get_result(&ack[0]), MAV_RESULT_DENIED);
  EXPECT_TRUE(r.port.last_force);
  const auto t = texts_of(sent);
  ASSERT_EQ(t.size(), 1U);
  EXPECT_EQ(t[0], "Arm: MRU not valid");
  r.port.arm_reply = {rov::fw::OpResult::kFailed, "Arm: ESCs missing"};
  r.deliver(r.gcs.command(MAV_CMD_COMPONENT_ARM_DISARM, 1.0F));
  r.cycle();
  acks = r.acks();
  ASSERT_EQ(acks.size(), 1U);
  EXPECT_EQ(acks[0].result, MAV_RESULT_FAILED);
  // param1 neither 0 nor 1: denied by the link, the port never asked.
  const int arms = r.port.arms;
  r.deliver(r.gcs.command(MAV_CMD_COMPONENT_ARM_DISARM, 0.5F));
  r.cycle();
  const auto sent2 = r.take();
  EXPECT_EQ(r.port.arms, arms);
  ASSERT_EQ(Rig::of(sent2, MAVLINK_MSG_ID_COMMAND_ACK).size(), 1U);
  EXPECT_EQ(mavlink_msg_command_ack_get_result(&Rig::of(sent2, MAVLINK_MSG_ID_COMMAND_ACK)[0]), MAV_RESULT_DENIED);
  EXPECT_EQ(texts_of(sent2).size(), 1U);
}

TEST(OperatorLink, ModeChangeByCommandAndBySetMode) {
  Rig r;
  r.deliver(r.gcs.heartbeat());
  r.cycle();
  r.take();
  r.deliver(r.gcs.command(MAV_CMD_DO_SET_MODE, MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 19.0F));
  r.cycle();
  EXPECT_EQ(r.port.last_mode, 19U);
  auto sent = r.take();
  auto ack = Rig::of(sent, MAVLINK_MSG_ID_COMMAND_ACK);
  ASSERT_EQ(ack.size(), 1U);
  EXPECT_EQ(mavlink_msg_command_ack_get_command(&ack[0]), MAV_CMD_DO_SET_MODE);
  EXPECT_EQ(mavlink_msg_command_ack_get_result(&ack[0]), MAV_RESULT_ACCEPTED);
  r.now += 1'000'000'000;  // next heartbeat carries the new mode
  r.cycle();
  sent = r.take();
  const auto hb = Rig::of(sent, MAVLINK_MSG_ID_HEARTBEAT);
  ASSERT_EQ(hb.size(), 1U);
  EXPECT_EQ(mavlink_msg_heartbeat_get_custom_mode(&hb[0]), 19U);
  // SET_MODE: ACK with command = 11.
  r.deliver(r.gcs.set_mode(2));
  r.cycle();
  auto acks = r.acks();
  ASSERT_EQ(acks.size(), 1U);
  EXPECT_EQ(acks[0].command, MAVLINK_MSG_ID_SET_MODE);
  EXPECT_EQ(r.port.last_mode, 2U);
  // Without CUSTOM_MODE_ENABLED: denied, the port not asked.
  const int modes = r.port.modes;
  r.deliver(r.gcs.command(MAV_CMD_DO_SET_MODE, 0.0F, 19.0F));
  r.cycle();
  acks = r.acks();
  ASSERT_EQ(acks.size(), 1U);
  EXPECT_EQ(acks[0].result, MAV_RESULT_DENIED);
  EXPECT_EQ(r.port.modes, modes);
  // Refused by the port.
  r.port.mode_reply = {rov::fw::OpResult::kDenied, "Mode ALT_HOLD needs depth"};
  r.deliver(r.gcs.command(MAV_CMD_DO_SET_MODE, 1.0F, 2.0F));
  r.cycle();
  sent = r.take();
  ASSERT_EQ(Rig::of(sent, MAVLINK_MSG_ID_COMMAND_ACK).size(), 1U);
  EXPECT_EQ(mavlink_msg_command_ack_get_result(&Rig::of(sent, MAVLINK_MSG_ID_COMMAND_ACK)[0]), MAV_RESULT_DENIED);
  EXPECT_EQ(texts_of(sent), std::vector<std::string>{"Mode ALT_HOLD needs depth"});
}

TEST(OperatorLink, DrainsBatchesUpToTheCycleBudget) {
  rov::fw::MavlinkConfig cfg;
  cfg.rx_budget = 10;
  fake::Port port;
  port.st = fake::sample_state();
  fake::Transport tr;
  tr.budget = 4;  // the socket's batch
  rov::fw::OperatorLink link{cfg, port, tr, "1.2.3", "abcdef0123"};
  mavtest::Packer gcs;
  for (int i = 0; i < 20; ++i) tr.inbox.push_back(gcs.heartbeat());
  link.service(1'000'000'000);
  // 4 + 4 + 4: the third batch reaches the budget of 10 (rounded up to whole batches).
  EXPECT_EQ(port.heartbeats, 12);
  EXPECT_EQ(tr.inbox.size(), 8U) << "the rest waits for the next cycle";
  link.service(1'020'000'000);
  EXPECT_EQ(port.heartbeats, 20);
  link.service(1'040'000'000);  // empty queue: one empty batch, nothing else
  EXPECT_EQ(port.heartbeats, 20);
}

TEST(OperatorLink, TheLoopsTimeBudgetEndsReceivingAfterABatch) {
  rov::fw::MavlinkConfig cfg;
  cfg.rx_budget = 100;
  fake::Port port;
  port.st = fake::sample_state();
  fake::Transport tr;
  tr.budget = 4;
  rov::fw::OperatorLink link{cfg, port, tr, "1.2.3", "abcdef0123"};
  mavtest::Packer gcs;
  for (int i = 0; i < 20; ++i) tr.inbox.push_back(gcs.heartbeat());
  // The predicate says the budget is spent after the second batch.
  struct Budget {
    int asked = 0;
    static bool spent(const void* self) { return ++const_cast<Budget*>(static_cast<const Budget*>(self))->asked >= 2; }
  } budget;
  link.service(1'000'000'000, &Budget::spent, &budget);
  EXPECT_EQ(port.heartbeats, 8) << "two batches of 4, then the time budget";
  EXPECT_EQ(budget.asked, 2);
  EXPECT_EQ(link.counters().rx_time_budget, 1U);
  link.service(1'020'000'000);  // no budget: up to rx_budget
  EXPECT_EQ(port.heartbeats, 20);
  EXPECT_EQ(link.counters().rx_time_budget, 1U);
}

TEST(OperatorLink, UnknownCommandIsUnsupported) {
  Rig r;
  r.deliver(r.gcs.heartbeat());
  r.deliver(r.gcs.command(MAV_CMD_NAV_TAKEOFF));
  r.deliver(r.gcs.command(31337));
  r.cycle();
  const auto acks = r.acks();
  ASSERT_EQ(acks.size(), 2U);
  EXPECT_EQ(acks[0].result, MAV_RESULT_UNSUPPORTED);
  EXPECT_EQ(acks[1].command, 31337);
  EXPECT_EQ(acks[1].result, MAV_RESULT_UNSUPPORTED);
  EXPECT_EQ(r.link.counters().commands_unsupported, 2U);
}

TEST(OperatorLink, MotorTestPercentPwmAndRefusals) {
  Rig r;
  r.deliver(r.gcs.heartbeat());
  r.deliver(r.gcs.command(MAV_CMD_DO_MOTOR_TEST, 3, MOTOR_TEST_THROTTLE_PERCENT, -20, 2.5F, 1, 0));
  r.cycle();
  EXPECT_EQ(r.port.motor_tests, 1);
  EXPECT_EQ(r.port.last_motor, 3);
  EXPECT_DOUBLE_EQ(r.port.last_pct, -20.0);
  EXPECT_DOUBLE_EQ(r.port.last_seconds, 2.5);
  r.deliver(r.gcs.command(MAV_CMD_DO_MOTOR_TEST, 1, MOTOR_TEST_THROTTLE_PWM, 1600, 1, 0, 0));
  r.cycle();
  EXPECT_EQ(r.port.motor_tests, 2);
  EXPECT_DOUBLE_EQ(r.port.last_pct, 25.0);
  r.take();
  // Two motors, throttle type PILOT, motor 0: denied by the link.
  r.deliver(r.gcs.command(MAV_CMD_DO_MOTOR_TEST, 1, MOTOR_TEST_THROTTLE_PERCENT, 10, 1, 2, 0));
  r.deliver(r.gcs.command(MAV_CMD_DO_MOTOR_TEST, 1, MOTOR_TEST_THROTTLE_PILOT, 10, 1, 1, 0));
  r.deliver(r.gcs.command(MAV_CMD_DO_MOTOR_TEST, 0, MOTOR_TEST_THROTTLE_PERCENT, 10, 1, 1, 0));
  r.cycle();
  EXPECT_EQ(r.port.motor_tests, 2);
  auto acks = r.acks();
  ASSERT_EQ(acks.size(), 3U);
  for (const auto& a : acks) EXPECT_EQ(a.result, MAV_RESULT_DENIED);
  // Refused by the port (armed, say): its result is the ACK.
  r.port.motor_reply = {rov::fw::OpResult::kTemporarilyRejected, "Motor test: disarm first"};
  r.deliver(r.gcs.command(MAV_CMD_DO_MOTOR_TEST, 2, MOTOR_TEST_THROTTLE_PERCENT, 10, 1, 1, 0));
  r.cycle();
  acks = r.acks();
  ASSERT_EQ(acks.size(), 1U);
  EXPECT_EQ(acks[0].result, MAV_RESULT_TEMPORARILY_REJECTED);
}

TEST(OperatorLink, ParamListIsPacedCompleteAndConsistent) {
  Rig r;
  r.deliver(r.gcs.heartbeat());
  r.deliver(r.gcs.param_list());
  std::vector<mavlink_param_value_t> got;
  for (int c = 0; c < 10; ++c) {
    r.cycle();
    const auto pv = Rig::of(r.take(), MAVLINK_MSG_ID_PARAM_VALUE);
    EXPECT_LE(pv.size(), rov::fw::OperatorLink::kParamsPerCycle);
    for (const auto& m : pv) {
      mavlink_param_value_t p;
      mavlink_msg_param_value_decode(&m, &p);
      got.push_back(p);
    }
  }
  ASSERT_EQ(got.size(), rov::fw::kParamCount);
  std::set<int> idx;
  std::set<std::string> names;
  for (const auto& p : got) {
    EXPECT_EQ(p.param_count, rov::fw::kParamCount);
    idx.insert(p.param_index);
    names.insert(std::string(p.param_id, strnlen(p.param_id, 16)));
  }
  EXPECT_EQ(idx.size(), rov::fw::kParamCount);
  EXPECT_EQ(*idx.rbegin(), static_cast<int>(rov::fw::kParamCount) - 1);
  EXPECT_EQ(names.size(), rov::fw::kParamCount);
  EXPECT_TRUE(names.count("JS_GAIN_DEFAULT"));
  EXPECT_TRUE(names.count("SYSID_MYGCS"));
  EXPECT_FLOAT_EQ(got[0].param_value, 0.5F);
  // Read by name and by index.
  r.deliver(r.gcs.param_read("SYSID_MYGCS", -1));
  r.deliver(r.gcs.param_read("", 3));
  r.deliver(r.gcs.param_read("NO_SUCH_PARAM", -1));
  r.cycle();
  const auto pv = Rig::of(r.take(), MAVLINK_MSG_ID_PARAM_VALUE);
  ASSERT_EQ(pv.size(), 2U);
  EXPECT_FLOAT_EQ(mavlink_msg_param_value_get_param_value(&pv[0]), 255.0F);
  EXPECT_EQ(mavlink_msg_param_value_get_param_type(&pv[0]), MAV_PARAM_TYPE_INT32);
  EXPECT_EQ(mavlink_msg_param_value_get_param_index(&pv[1]), 3);
  EXPECT_EQ(r.link.counters().param_unknown, 1U);
}

TEST(OperatorLink, ParamSetAcceptedEchoedRefusedWithTheOldValueAndAReason) {
  Rig r;
  r.deliver(r.gcs.heartbeat());
  r.deliver(r.gcs.param_set("JS_GAIN_DEFAULT", 0.75F));
  r.cycle();
  EXPECT_DOUBLE_EQ(r.port.prm.pilot_gain, 0.75);
  auto sent = r.take();
  auto pv = Rig::of(sent, MAVLINK_MSG_ID_PARAM_VALUE);
  ASSERT_EQ(pv.size(), 1U);
  EXPECT_FLOAT_EQ(mavlink_msg_param_value_get_param_value(&pv[0]), 0.75F);
  // Armed: the failsafe cannot be switched off; the answer is the unchanged value + why.
  r.port.st.armed = true;
  r.deliver(r.gcs.param_set("FS_GCS_ENABLE", 0.0F, MAV_PARAM_TYPE_INT32));
  r.cycle();
  EXPECT_EQ(r.port.prm.fs_gcs, rov::fw::FailsafeAction::kDisarm);
  sent = r.take();
  pv = Rig::of(sent, MAVLINK_MSG_ID_PARAM_VALUE);
  ASSERT_EQ(pv.size(), 1U);
  EXPECT_FLOAT_EQ(mavlink_msg_param_value_get_param_value(&pv[0]), 2.0F);
  const auto t = texts_of(sent);
  ASSERT_EQ(t.size(), 1U);
  EXPECT_EQ(t[0], "FS_GCS_ENABLE: can only be set while disarmed");
  EXPECT_EQ(r.link.counters().param_sets_refused, 1U);
  // Out of range.
  r.deliver(r.gcs.param_set("PILOT_YAW_RATE", 1000.0F));
  r.cycle();
  EXPECT_DOUBLE_EQ(r.port.prm.max_yaw_rate_deg_s, 45.0);
  EXPECT_EQ(texts_of(r.take()), std::vector<std::string>{"PILOT_YAW_RATE: value out of range"});
}

// Every STATUSTEXT of the link's own (refused command parameters; every refusal of every
// parameter) fits STATUSTEXT.text's 50 characters uncut: the link counts a text it had to cut.
TEST(OperatorLink, EveryRefusalTextFitsUncut) {
  Rig r;
  r.deliver(r.gcs.heartbeat());
  r.cycle();
  std::size_t texts = 0;
  auto send = [&r, &texts](const Bytes& b) {  // one at a time: the link's own queue holds 4
    r.deliver(b);
    r.cycle();
    texts += texts_of(r.take()).size();
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  send(r.gcs.command(MAV_CMD_COMPONENT_ARM_DISARM, 2));
  send(r.gcs.command(MAV_CMD_DO_SET_MODE, 0, 19));
  send(r.gcs.command(MAV_CMD_DO_SET_MODE, MAV_MODE_FLAG_CUSTOM_MODE_ENABLED, 300));
  send(r.gcs.command(MAV_CMD_DO_MOTOR_TEST, 0, MOTOR_TEST_THROTTLE_PERCENT, 10, 1, 1));
  send(r.gcs.command(MAV_CMD_DO_MOTOR_TEST, 1, MOTOR_TEST_THROTTLE_PERCENT, 101, 1, 1));
  send(r.gcs.command(MAV_CMD_DO_MOTOR_TEST, 1, MOTOR_TEST_THROTTLE_PWM, 1000, 1, 1));
  send(r.gcs.command(MAV_CMD_DO_MOTOR_TEST, 1, MOTOR_TEST_THROTTLE_PILOT, 10, 1, 1));
  send(r.gcs.command(MAV_CMD_DO_MOTOR_TEST, 1, MOTOR_TEST_THROTTLE_PERCENT, 10, 0, 1));
  send(r.gcs.command(MAV_CMD_DO_MOTOR_TEST, 1, MOTOR_TEST_THROTTLE_PERCENT, 10, 1, 2));
  send(r.gcs.command(MAV_CMD_SET_MESSAGE_INTERVAL, -1, 1000));
  send(r.gcs.command(MAV_CMD_REQUEST_MESSAGE, nan));
  send(r.gcs.set_mode(19, 0));
  EXPECT_EQ(texts, 12U);
  // Every parameter, each way a set can be refused, disarmed and armed.
  for (std::size_t i = 0; i < rov::fw::kParamCount; ++i) {
    const rov::fw::ParamSpec& s = rov::fw::param_spec(i);
    for (const bool armed : {false, true}) {
      r.port.st.armed = armed;
      send(r.gcs.param_set(s.name, 1.0F, MAV_PARAM_TYPE_UINT8));
      send(r.gcs.param_set(s.name, nan));
      send(r.gcs.param_set(s.name, static_cast<float>(s.min) + 0.5F));
      send(r.gcs.param_set(s.name, static_cast<float>(s.max) * 2.0F + 1.0F));
      send(r.gcs.param_set(s.name, static_cast<float>(s.min)));
      send(r.gcs.param_set(s.name, static_cast<float>(s.max)));
    }
  }
  EXPECT_GT(texts, 12U + 4U * rov::fw::kParamCount);
  EXPECT_EQ(r.link.counters().own_texts_dropped, 0U);
  EXPECT_EQ(r.link.counters().own_texts_truncated, 0U);
}

TEST(OperatorLink, StreamsCarryTheStateAtTheirRates) {
  Rig r;
  r.deliver(r.gcs.heartbeat());
  std::vector<mavlink_message_t> all;
  for (int c = 0; c < 50; ++c) {  // one second
    r.cycle();
    auto s = r.take();
    all.insert(all.end(), s.begin(), s.end());
  }
  EXPECT_EQ(Rig::of(all, MAVLINK_MSG_ID_HEARTBEAT).size(), 1U);
  EXPECT_EQ(Rig::of(all, MAVLINK_MSG_ID_ATTITUDE).size(), 10U);
  EXPECT_EQ(Rig::of(all, MAVLINK_MSG_ID_VFR_HUD).size(), 10U);
  EXPECT_EQ(Rig::of(all, MAVLINK_MSG_ID_SYS_STATUS).size(), 2U);
  EXPECT_EQ(Rig::of(all, MAVLINK_MSG_ID_SERVO_OUTPUT_RAW).size(), 2U);
  EXPECT_EQ(Rig::of(all, MAVLINK_MSG_ID_ESC_TELEMETRY_1_TO_4).size(), 10U);
  EXPECT_EQ(Rig::of(all, MAVLINK_MSG_ID_ESC_TELEMETRY_5_TO_8).size(), 10U);
  EXPECT_EQ(Rig::of(all, MAVLINK_MSG_ID_NAMED_VALUE_FLOAT).size(), 2U * 6U);  // M_ and D_ of roll, pitch, yaw
  // Sequence numbers: one counter for everything we send.
  for (std::size_t i = 1; i < all.size(); ++i) EXPECT_EQ(all[i].seq, static_cast<std::uint8_t>(all[i - 1].seq + 1));
  // SET_MESSAGE_INTERVAL: ATTITUDE to 2 Hz, ACKed.
  r.deliver(r.gcs.command(MAV_CMD_SET_MESSAGE_INTERVAL, MAVLINK_MSG_ID_ATTITUDE, 500000.0F));
  all.clear();
  for (int c = 0; c < 100; ++c) {
    r.cycle();
    auto s = r.take();
    all.insert(all.end(), s.begin(), s.end());
  }
  ASSERT_EQ(Rig::of(all, MAVLINK_MSG_ID_COMMAND_ACK).size(), 1U);
  EXPECT_EQ(mavlink_msg_command_ack_get_result(&Rig::of(all, MAVLINK_MSG_ID_COMMAND_ACK)[0]), MAV_RESULT_ACCEPTED);
  // Set at the start of the 2 s: sent at +0.5, +1.0 and +1.5 s.
  EXPECT_EQ(Rig::of(all, MAVLINK_MSG_ID_ATTITUDE).size(), 3U);
}

TEST(OperatorLink, AutopilotVersionOnRequest) {
  Rig r;
  r.deliver(r.gcs.heartbeat());
  r.deliver(r.gcs.command(MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES, 1));
  r.cycle();
  auto sent = r.take();
  auto av = Rig::of(sent, MAVLINK_MSG_ID_AUTOPILOT_VERSION);
  ASSERT_EQ(av.size(), 1U);
  mavlink_autopilot_version_t v;
  mavlink_msg_autopilot_version_decode(&av[0], &v);
  EXPECT_EQ(v.flight_sw_version, 0x01020300U);
  EXPECT_NE(v.capabilities & MAV_PROTOCOL_CAPABILITY_MAVLINK2, 0U);
  EXPECT_NE(v.capabilities & MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST, 0U);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(v.flight_custom_version), 8), "abcdef01");
  r.deliver(r.gcs.command(MAV_CMD_REQUEST_MESSAGE, MAVLINK_MSG_ID_AUTOPILOT_VERSION));
  r.deliver(r.gcs.command(MAV_CMD_REQUEST_MESSAGE, MAVLINK_MSG_ID_GPS_RAW_INT));
  r.cycle();
  sent = r.take();
  EXPECT_EQ(Rig::of(sent, MAVLINK_MSG_ID_AUTOPILOT_VERSION).size(), 1U);
  const auto acks = Rig::of(sent, MAVLINK_MSG_ID_COMMAND_ACK);
  ASSERT_EQ(acks.size(), 2U);
  EXPECT_EQ(mavlink_msg_command_ack_get_result(&acks[0]), MAV_RESULT_ACCEPTED);
  EXPECT_EQ(mavlink_msg_command_ack_get_result(&acks[1]), MAV_RESULT_DENIED);
}

TEST(OperatorLink, StatusTextsAreBoundedPerCycleAndKeptWithoutPeer) {
  Rig r;
  for (int i = 0; i < 10; ++i) r.port.queue(rov::fw::Severity::kInfo, ("text " + std::to_string(i)).c_str());
  r.cycle();  // no peer: not popped
  EXPECT_EQ(r.port.texts.size(), 10U);
  r.deliver(r.gcs.heartbeat());
  r.cycle();
  EXPECT_EQ(texts_of(r.take()).size(), rov::fw::OperatorLink::kStatusTextsPerCycle);
  r.cycle();
  r.cycle();
  EXPECT_TRUE(r.port.texts.empty());
  EXPECT_EQ(r.link.counters().status_texts, 10U);
}

TEST(OperatorLink, StatusTextFields) {
  Rig r;
  char buf[512];
  r.link.service(r.now);
  r.link.status_text(buf, sizeof buf);
  EXPECT_EQ(std::string(buf).rfind("link=none gcs_hb_age_ms=-1 sticks_age_ms=-1 link_rx=0 link_crc_err=0", 0), 0U)
      << buf;
  r.deliver(r.gcs.heartbeat());
  Bytes bad = r.gcs.manual(1, 0, 0, 500, 0);
  bad[12] ^= 1;
  r.deliver(bad);
  r.link.service(r.now);
  r.link.service(r.now + 250'000'000);
  r.link.status_text(buf, sizeof buf);
  const std::string s(buf);
  EXPECT_NE(s.find("link=gcs_seen gcs_hb_age_ms=250 "), std::string::npos) << s;
  EXPECT_NE(s.find(" link_rx=1 link_crc_err=1 link_dropped=1 "), std::string::npos) << s;
  // Cut, NUL-terminated, at the buffer size.
  char small[16];
  EXPECT_EQ(r.link.status_text(small, sizeof small), 15U);
  EXPECT_EQ(std::string(small), "link=gcs_seen g");
}

TEST(OperatorLink, SendBudgetIsBounded) {
  Rig r;
  r.deliver(r.gcs.heartbeat());
  r.cycle();
  r.take();
  // 300 commands in a cycle: at most kMaxTxDatagramsPerCall datagrams of ACKs, the rest counted.
  for (int d = 0; d < 10; ++d) {
    Bytes many;
    for (int i = 0; i < 30; ++i) {
      const Bytes c = r.gcs.command(31337);
      many.insert(many.end(), c.begin(), c.end());
    }
    r.deliver(many);
  }
  r.link.service(r.now);
  EXPECT_LE(r.tr.sent.size(), rov::fw::OperatorLink::kMaxTxDatagramsPerCall);
  const auto acks = r.acks();
  EXPECT_EQ(r.link.counters().commands, 300U);
  EXPECT_EQ(acks.size() + r.link.counters().tx_dropped_messages, 300U);
  EXPECT_GT(r.link.counters().tx_dropped_messages, 0U);
}

TEST(LinkMessages, StateToPayloads) {
  rov::fw::VehicleState s = fake::sample_state();
  s.armed = true;
  s.mode = rov::fw::FlightMode::kPosHold;
  s.system_status = 4;
  const auto hb = rov::fw::make_heartbeat(s);
  EXPECT_EQ(hb.base_mode, 0x51 | MAV_MODE_FLAG_GUIDED_ENABLED | MAV_MODE_FLAG_SAFETY_ARMED);
  EXPECT_EQ(hb.custom_mode, 16U);
  EXPECT_EQ(hb.system_status, 4);
  rov::mavlink::RxCounters rx;
  auto ss = rov::fw::make_sys_status(s, rx);
  EXPECT_EQ(ss.voltage_battery, 16000);
  EXPECT_EQ(ss.current_battery, 3200);
  EXPECT_EQ(ss.load, 125);
  EXPECT_EQ(ss.errors_count1, 7);
  EXPECT_EQ(ss.errors_count2, 2);
  EXPECT_EQ(ss.onboard_control_sensors_present & MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE, 0U);
  EXPECT_NE(ss.onboard_control_sensors_health & MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS, 0U);
  s.thrusters_failed = 0b100;
  s.motion_valid = false;
  s.battery_voltage_v = -1.0;
  s.battery_current_a = -1.0;
  s.depth_present = true;
  s.depth_healthy = false;
  s.depth_m = 12.5;
  ss = rov::fw::make_sys_status(s, rx);
  EXPECT_EQ(ss.voltage_battery, UINT16_MAX);
  EXPECT_EQ(ss.current_battery, -1);
  EXPECT_EQ(ss.onboard_control_sensors_health & MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS, 0U);
  EXPECT_EQ(ss.onboard_control_sensors_health & MAV_SYS_STATUS_SENSOR_3D_GYRO, 0U);
  EXPECT_NE(ss.onboard_control_sensors_present & MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE, 0U);
  EXPECT_EQ(ss.onboard_control_sensors_health & MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE, 0U);
  const auto vfr = rov::fw::make_vfr_hud(s);
  EXPECT_EQ(vfr.heading, 86);
  EXPECT_FLOAT_EQ(vfr.alt, -12.5F);
  EXPECT_EQ(vfr.throttle, 12);
  std::uint16_t rpm[4], v[4], c[4];
  std::uint8_t t[4];
  rov::fw::make_esc_telemetry(s, 0, rpm, v, c, t);
  EXPECT_EQ(rpm[0], 300);  // |-300|
  EXPECT_EQ(v[1], 1600);
  EXPECT_EQ(c[1], 150);
  EXPECT_EQ(t[2], 27);
  const char* names[13];
  float values[13];
  s.dof_mask = 0b100100U;  // z and yaw
  s.mass_hat[2] = 11.0;
  s.net_weight_hat_n = -3.0;
  const std::size_t n = rov::fw::named_values(s, names, values);
  ASSERT_EQ(n, 5U);
  EXPECT_STREQ(names[0], "M_z");
  EXPECT_FLOAT_EQ(values[0], 11.0F);
  EXPECT_STREQ(names[3], "D_yaw");
  EXPECT_STREQ(names[4], "W_B");
  EXPECT_FLOAT_EQ(values[4], -3.0F);
}

}  // namespace
