// hal/mavlink: receiver acceptance rules and counters, encoder golden packets, stream scheduler.
#include <gtest/gtest.h>

#include <vector>

#include "mav_test_util.hpp"
#include "rov/mavlink/encoder.hpp"
#include "rov/mavlink/receiver.hpp"
#include "rov/mavlink/streams.hpp"

namespace {

using mavtest::Bytes;
using mavtest::hex;
using rov::mavlink::Message;
using rov::mavlink::MsgKind;
using rov::mavlink::Receiver;

// Golden packets of hal/mavlink/README.md ("Golden packets"), pymavlink 2.4.49, seq 0.
const char* kGcsHeartbeat = "fd 09 00 00 00 ff be 00 00 00 00 00 00 00 06 08 00 00 03 5c 2b";
const char* kVehicleHeartbeat = "fd 09 00 00 00 01 01 00 00 00 13 00 00 00 0c 03 51 03 03 7b 0d";
const char* kManualNeutral = "fd 0b 00 00 00 ff be 45 00 00 00 00 00 00 f4 01 00 00 00 00 01 a5 b3";
const std::string kArm = std::string("fd 20 00 00 00 ff be 4c 00 00 00 00 80 3f") +
                         " 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00" +
                         " 90 01 01 01 9e 4e";
const char* kAck = "fd 02 00 00 00 01 01 4d 00 00 90 01 a0 58";

struct Sink : rov::mavlink::MessageSink {
  std::vector<Message> got;
  void on_message(const Message& m) override { got.push_back(m); }
};

std::size_t feed(Receiver& r, Sink& s, const Bytes& b) { return r.feed(b.data(), b.size(), s); }

void expect_consistent(const rov::mavlink::RxCounters& c) {
  EXPECT_EQ(c.frames, c.accepted + c.unhandled + c.dropped_frames());
}

TEST(MavlinkReceiver, GoldenPacketsDecode) {
  Receiver r;
  Sink s;
  EXPECT_EQ(feed(r, s, hex(kGcsHeartbeat)), 1U);
  EXPECT_EQ(feed(r, s, hex(kManualNeutral)), 1U);
  EXPECT_EQ(feed(r, s, hex(kArm)), 1U);
  ASSERT_EQ(s.got.size(), 3U);
  EXPECT_EQ(s.got[0].kind, MsgKind::kHeartbeat);
  EXPECT_EQ(s.got[0].sysid, 255);
  EXPECT_EQ(s.got[0].compid, 190);
  EXPECT_EQ(s.got[0].heartbeat.type, MAV_TYPE_GCS);
  EXPECT_EQ(s.got[0].heartbeat.autopilot, MAV_AUTOPILOT_INVALID);
  EXPECT_EQ(s.got[1].kind, MsgKind::kManualControl);
  EXPECT_EQ(s.got[1].manual.z, 500);
  EXPECT_EQ(s.got[1].manual.x, 0);
  EXPECT_EQ(s.got[1].manual.buttons, 0U);
  // COMMAND_LONG truncated to 32 of 33 bytes: confirmation zero-filled.
  EXPECT_EQ(s.got[2].kind, MsgKind::kCommandLong);
  EXPECT_EQ(s.got[2].command.command, 400);
  EXPECT_EQ(s.got[2].command.param[0], 1.0F);
  EXPECT_EQ(s.got[2].command.param[1], 0.0F);
  EXPECT_EQ(s.got[2].command.confirmation, 0);
  EXPECT_EQ(r.counters().accepted, 3U);
  EXPECT_EQ(r.counters().crc_errors, 0U);
  // The doc's packets all carry seq 0 from the same sender: 1 -> 0 wraps, counted as lost.
  expect_consistent(r.counters());
}

TEST(MavlinkReceiver, SeveralPacketsInOneDatagramAndTruncatedPayloads) {
  mavtest::Packer p;
  Receiver r;
  Sink s;
  // Trailing zeros of MANUAL_CONTROL (target, buttons, extensions) are stripped by the
  // library's sender; buttons2 makes the extension survive.
  const Bytes d =
      mavtest::cat({p.heartbeat(), p.manual(1, 300, 0, 0, 0), p.manual(1, -1000, 1000, 1000, -5, 0x8001, 0x0003)});
  EXPECT_LT(p.manual(1, 300, 0, 0, 0).size(), 12U + 30U);
  EXPECT_EQ(feed(r, s, d), 3U);
  ASSERT_EQ(s.got.size(), 3U);
  EXPECT_EQ(s.got[1].manual.x, 300);
  EXPECT_EQ(s.got[1].manual.z, 0);
  EXPECT_EQ(s.got[2].manual.x, -1000);
  EXPECT_EQ(s.got[2].manual.y, 1000);
  EXPECT_EQ(s.got[2].manual.z, 1000);
  EXPECT_EQ(s.got[2].manual.r, -5);
  EXPECT_EQ(s.got[2].manual.buttons, 0x00038001U);
  EXPECT_EQ(r.counters().seq_lost, 0U);
}

TEST(MavlinkReceiver, DropsV1SignedWrongSysidAndBadCrc) {
  Receiver r;
  Sink s;
  mavtest::Packer v1;
  v1.v1 = true;
  mavtest::Packer sig;
  sig.sign = true;
  mavtest::Packer other;
  other.sysid = 254;
  mavtest::Packer good;
  Bytes bad = good.heartbeat();
  bad.back() ^= 0x55;
  const Bytes v1hb = v1.heartbeat();
  ASSERT_EQ(v1hb[0], 0xFE);
  const Bytes signed_hb = sig.heartbeat();
  ASSERT_EQ(signed_hb[2] & 1, 1);
  EXPECT_EQ(feed(r, s, v1hb), 0U);
  EXPECT_EQ(feed(r, s, signed_hb), 0U);
  EXPECT_EQ(feed(r, s, other.heartbeat()), 0U);
  EXPECT_EQ(feed(r, s, other.manual(1, 0, 0, 500, 0)), 0U);
  EXPECT_EQ(feed(r, s, bad), 0U);
  EXPECT_TRUE(s.got.empty());
  const auto& c = r.counters();
  EXPECT_EQ(c.v1_dropped, 1U);
  EXPECT_EQ(c.signed_dropped, 1U);
  EXPECT_EQ(c.wrong_sysid, 2U);
  EXPECT_EQ(c.crc_errors, 1U);
  EXPECT_EQ(c.dropped(), 5U);
  expect_consistent(c);
}

TEST(MavlinkReceiver, UnknownIncompatFlagUnknownIdLengthAndGarbage) {
  Receiver r;
  Sink s;
  mavtest::Packer p;
  Bytes incompat = p.heartbeat();
  incompat[2] = 0x02;
  EXPECT_EQ(feed(r, s, incompat), 0U);
  EXPECT_EQ(r.counters().bad_incompat, 1U);
  Bytes unknown = p.heartbeat();
  unknown[7] = 0xFF;  // msgid 0x0000FF? -> set all three bytes to an id no dialect has
  unknown[8] = 0xFF;
  unknown[9] = 0xFF;
  EXPECT_EQ(feed(r, s, unknown), 0U);
  EXPECT_EQ(r.counters().unknown_msgid, 1U);
  // A HEARTBEAT with 10 payload bytes (1 more than defined) and a valid CRC.
  mavlink_message_t m{};
  const std::uint8_t payload[10] = {0, 0, 0, 0, 6, 8, 0, 0, 3, 7};
  std::memcpy(_MAV_PAYLOAD_NON_CONST(&m), payload, sizeof payload);
  m.msgid = MAVLINK_MSG_ID_HEARTBEAT;
  mavlink_status_t st{};
  mavlink_finalize_message_buffer(&m, 255, 190, &st, 9, 10, MAVLINK_MSG_ID_HEARTBEAT_CRC);
  Bytes longer(MAVLINK_MAX_PACKET_LEN);
  longer.resize(mavlink_msg_to_send_buffer(longer.data(), &m));
  ASSERT_EQ(longer[1], 10);
  EXPECT_EQ(feed(r, s, longer), 0U);
  EXPECT_EQ(r.counters().bad_length, 1U);
  // Garbage around a good packet: the packet still counts, the garbage too. (The rejected
  // incompat frame above left 18 bytes the parser scanned as garbage.)
  const std::uint64_t garbage_before = r.counters().garbage_bytes;
  EXPECT_EQ(garbage_before, 21U - 3U);
  const Bytes g = mavtest::cat({hex("01 02 03"), p.heartbeat(), hex("aa bb")});
  EXPECT_EQ(feed(r, s, g), 1U);
  EXPECT_EQ(r.counters().garbage_bytes - garbage_before, 5U);
  // A datagram that ends inside a frame.
  Bytes cut = p.heartbeat();
  cut.resize(12);
  EXPECT_EQ(feed(r, s, cut), 0U);
  EXPECT_EQ(r.counters().truncated_frames, 1U);
  // Oversize datagram: dropped whole, even if it is full of good packets.
  Bytes big;
  while (big.size() <= rov::mavlink::kMaxDatagramBytes) {
    const Bytes hb = p.heartbeat();
    big.insert(big.end(), hb.begin(), hb.end());
  }
  EXPECT_EQ(feed(r, s, big), 0U);
  EXPECT_EQ(r.counters().oversize_datagrams, 1U);
  EXPECT_EQ(s.got.size(), 1U);
  expect_consistent(r.counters());
}

TEST(MavlinkReceiver, TargetsMustBeOurs) {
  Receiver r;  // ours: 1/1
  Sink s;
  mavtest::Packer p;
  EXPECT_EQ(feed(r, s, p.manual(2, 0, 0, 500, 0)), 0U);
  EXPECT_EQ(feed(r, s, p.command(400, 1, 0, 0, 0, 0, 0, 0, 2, 1)), 0U);
  EXPECT_EQ(feed(r, s, p.command(400, 1, 0, 0, 0, 0, 0, 0, 1, 5)), 0U);
  EXPECT_EQ(feed(r, s, p.set_mode(19, 1, 3)), 0U);
  EXPECT_EQ(feed(r, s, p.param_list(1, 7)), 0U);
  EXPECT_EQ(feed(r, s, p.param_read("JS_GAIN_MIN", -1, 9, 1)), 0U);
  EXPECT_EQ(feed(r, s, p.param_set("JS_GAIN_MIN", 0.3F, MAV_PARAM_TYPE_REAL32, 0, 1)), 0U);
  EXPECT_EQ(r.counters().wrong_target, 7U);
  // Component 0 is broadcast.
  EXPECT_EQ(feed(r, s, p.command(400, 1, 0, 0, 0, 0, 0, 0, 1, 0)), 1U);
  EXPECT_EQ(feed(r, s, p.param_list(1, 0)), 1U);
  EXPECT_EQ(feed(r, s, p.param_set("FS_GCS_ENABLE", 1.0F, MAV_PARAM_TYPE_INT32)), 1U);
  ASSERT_EQ(s.got.size(), 3U);
  EXPECT_STREQ(s.got[2].param_set.id, "FS_GCS_ENABLE");
  EXPECT_EQ(s.got[2].param_set.value, 1.0F);
  EXPECT_EQ(s.got[2].param_set.type, MAV_PARAM_TYPE_INT32);
  // A 16-character id has no NUL on the wire.
  EXPECT_EQ(feed(r, s, p.param_read("ABCDEFGHIJKLMNOP", -1)), 1U);
  EXPECT_STREQ(s.got[3].param_read.id, "ABCDEFGHIJKLMNOP");
  EXPECT_EQ(s.got[3].param_read.index, -1);
  expect_consistent(r.counters());
}

TEST(MavlinkReceiver, ConfiguredIdsAndUnhandledMessages) {
  Receiver r({7, 3, 200});
  Sink s;
  mavtest::Packer gcs;
  gcs.sysid = 200;
  EXPECT_EQ(feed(r, s, gcs.manual(7, 1, 2, 3, 4)), 1U);
  EXPECT_EQ(feed(r, s, gcs.command(400, 1, 0, 0, 0, 0, 0, 0, 7, 3)), 1U);
  mavtest::Packer qgc;  // 255: not the GCS here
  EXPECT_EQ(feed(r, s, qgc.manual(7, 1, 2, 3, 4)), 0U);
  EXPECT_EQ(r.counters().wrong_sysid, 1U);
  // RC_CHANNELS_OVERRIDE: valid, from the GCS, not acted on.
  mavlink_message_t m{};
  mavlink_status_t st{};
  mavlink_rc_channels_override_t rc{};
  rc.target_system = 7;
  mavlink_msg_rc_channels_override_encode_status(200, 1, &st, &m, &rc);
  Bytes b(MAVLINK_MAX_PACKET_LEN);
  b.resize(mavlink_msg_to_send_buffer(b.data(), &m));
  EXPECT_EQ(feed(r, s, b), 0U);
  EXPECT_EQ(r.counters().unhandled, 1U);
  expect_consistent(r.counters());
}

TEST(MavlinkReceiver, SequenceGapsCountLostPackets) {
  Receiver r;
  Sink s;
  mavtest::Packer p;
  feed(r, s, p.heartbeat());                  // seq 0
  for (int i = 0; i < 4; ++i) p.heartbeat();  // 1..4 never arrive
  feed(r, s, p.heartbeat());                  // seq 5
  EXPECT_EQ(r.counters().seq_lost, 4U);
  // Another component of the GCS has its own sequence.
  mavtest::Packer other;
  other.compid = 230;
  other.heartbeat();
  feed(r, s, other.heartbeat());  // its first packet seen: no loss known
  feed(r, s, p.heartbeat());      // seq 6
  EXPECT_EQ(r.counters().seq_lost, 4U);
}

// ---- encoder ----

TEST(MavlinkEncoder, HeartbeatIsTheDocsGoldenPacket) {
  rov::mavlink::Encoder e(1, 1);
  rov::mavlink::TxBuffer b;
  mavlink_heartbeat_t hb{};
  hb.type = MAV_TYPE_SUBMARINE;
  hb.autopilot = MAV_AUTOPILOT_ARDUPILOTMEGA;
  hb.base_mode = 0x51;
  hb.custom_mode = 19;
  hb.system_status = MAV_STATE_STANDBY;
  hb.mavlink_version = 3;
  ASSERT_TRUE(e.put(b, hb));
  EXPECT_EQ(Bytes(b.data, b.data + b.len), hex(kVehicleHeartbeat));
  EXPECT_EQ(e.next_seq(), 1);
  // The next packet carries seq 1: the sequence is per encoder.
  mavlink_command_ack_t ack{};
  ack.command = 400;
  ack.result = MAV_RESULT_ACCEPTED;
  rov::mavlink::TxBuffer b2;
  ASSERT_TRUE(e.put(b2, ack));
  Bytes want = hex(kAck);
  EXPECT_EQ(b2.data[4], 1);
  rov::mavlink::Encoder fresh(1, 1);
  rov::mavlink::TxBuffer b3;
  ASSERT_TRUE(fresh.put(b3, ack));
  EXPECT_EQ(Bytes(b3.data, b3.data + b3.len), want);  // truncated to 2 payload bytes
}

TEST(MavlinkEncoder, RefusesWhatDoesNotFitWithoutUsingASequenceNumber) {
  rov::mavlink::Encoder e(1, 1);
  rov::mavlink::TxBuffer b;
  const auto st = rov::mavlink::make_statustext(MAV_SEVERITY_INFO, "hello");
  int n = 0;
  while (e.put(b, st)) ++n;
  EXPECT_GT(n, 10);
  EXPECT_LE(b.len, rov::mavlink::kTxDatagramBytes);
  EXPECT_EQ(e.next_seq(), static_cast<std::uint8_t>(n));
  const auto msgs = mavtest::split(b.data, b.len);
  ASSERT_EQ(msgs.size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) EXPECT_EQ(msgs[static_cast<std::size_t>(i)].seq, i);
  char text[51] = {};
  mavlink_msg_statustext_get_text(&msgs[0], text);
  EXPECT_STREQ(text, "hello");
}

TEST(MavlinkEncoder, TextsAreCutToTheirFields) {
  const auto st = rov::mavlink::make_statustext(MAV_SEVERITY_WARNING,
                                                "0123456789012345678901234567890123456789012345678901234567890");
  EXPECT_EQ(std::string(st.text, 50), "01234567890123456789012345678901234567890123456789");
  const auto nv = rov::mavlink::make_named_value_float(5, "M_yaw_and_more", 1.5F);
  EXPECT_EQ(std::string(nv.name, 10), "M_yaw_and_");
  const auto pv = rov::mavlink::make_param_value("JS_GAIN_DEFAULT", 0.5F, MAV_PARAM_TYPE_REAL32, 13, 0);
  EXPECT_EQ(std::string(pv.param_id), "JS_GAIN_DEFAULT");
}

// ---- stream scheduler ----

using rov::mavlink::Stream;
using rov::mavlink::StreamScheduler;
constexpr std::int64_t kCycleNs = 20'000'000;  // 50 Hz

int count_due(StreamScheduler& s, Stream st, std::int64_t from_ns, std::int64_t to_ns) {
  int n = 0;
  for (std::int64_t t = from_ns; t < to_ns; t += kCycleNs) n += s.due(st, t) ? 1 : 0;
  return n;
}

TEST(MavlinkStreams, DefaultRatesAreArduSubs) {
  StreamScheduler s;
  const std::int64_t t0 = 1'000'000'000;
  const std::int64_t t1 = t0 + 10'000'000'000;
  EXPECT_EQ(count_due(s, Stream::kHeartbeat, t0, t1), 10);
  EXPECT_EQ(count_due(s, Stream::kAttitude, t0, t1), 100);
  EXPECT_EQ(count_due(s, Stream::kVfrHud, t0, t1), 100);
  EXPECT_EQ(count_due(s, Stream::kSysStatus, t0, t1), 20);
  EXPECT_EQ(count_due(s, Stream::kServoOutputRaw, t0, t1), 20);
  EXPECT_EQ(count_due(s, Stream::kEscTelemetry1To4, t0, t1), 100);
  EXPECT_EQ(count_due(s, Stream::kNamedValueFloat, t0, t1), 20);
}

TEST(MavlinkStreams, SetMessageIntervalChangesDisablesAndRestores) {
  StreamScheduler s;
  std::int64_t t = 0;
  EXPECT_TRUE(s.due(Stream::kAttitude, t));
  EXPECT_EQ(s.set_interval(MAVLINK_MSG_ID_ATTITUDE, 200000.0F, t), MAV_RESULT_ACCEPTED);
  EXPECT_EQ(s.interval_us(Stream::kAttitude), 200000);
  // The new interval counts from the command: first send 200 ms later, then every 200 ms.
  EXPECT_EQ(count_due(s, Stream::kAttitude, t, t + 10'000'000'000), 49);
  EXPECT_TRUE(s.due(Stream::kAttitude, t + 10'000'000'000));
  t += 10'000'000'000;
  EXPECT_EQ(s.set_interval(MAVLINK_MSG_ID_ATTITUDE, -1.0F, t), MAV_RESULT_ACCEPTED);
  EXPECT_EQ(count_due(s, Stream::kAttitude, t, t + 2'000'000'000), 0);
  t += 2'000'000'000;
  EXPECT_EQ(s.set_interval(MAVLINK_MSG_ID_ATTITUDE, 0.0F, t), MAV_RESULT_ACCEPTED);
  EXPECT_EQ(s.interval_us(Stream::kAttitude), 100000);
  // Re-enabled: goes out at once, then at the default 10 Hz.
  EXPECT_EQ(count_due(s, Stream::kAttitude, t, t + 10'000'000'000), 100);
  // HEARTBEAT is fixed at 1 Hz; not-a-stream and bad intervals are denied.
  EXPECT_EQ(s.set_interval(MAVLINK_MSG_ID_HEARTBEAT, 100000.0F, t), MAV_RESULT_DENIED);
  EXPECT_EQ(s.set_interval(MAVLINK_MSG_ID_HEARTBEAT, 0.0F, t), MAV_RESULT_ACCEPTED);
  EXPECT_EQ(s.set_interval(MAVLINK_MSG_ID_GPS_RAW_INT, 100000.0F, t), MAV_RESULT_DENIED);
  EXPECT_EQ(s.set_interval(MAVLINK_MSG_ID_VFR_HUD, -2.0F, t), MAV_RESULT_DENIED);
  EXPECT_EQ(s.set_interval(MAVLINK_MSG_ID_VFR_HUD, std::numeric_limits<float>::quiet_NaN(), t), MAV_RESULT_DENIED);
  EXPECT_EQ(s.interval_us(Stream::kVfrHud), 100000);
}

TEST(MavlinkStreams, NoBurstAfterAGapAndThePhaseIsKept) {
  StreamScheduler s;
  const std::int64_t t0 = 0;
  EXPECT_TRUE(s.due(Stream::kAttitude, t0));
  EXPECT_FALSE(s.due(Stream::kAttitude, t0 + 60'000'000));
  EXPECT_TRUE(s.due(Stream::kAttitude, t0 + 100'000'000));
  // A 3 s stall: one send, then the 100 ms grid again (not 30 catch-up sends).
  const std::int64_t late = t0 + 3'130'000'000;
  EXPECT_TRUE(s.due(Stream::kAttitude, late));
  EXPECT_FALSE(s.due(Stream::kAttitude, late + kCycleNs));
  EXPECT_FALSE(s.due(Stream::kAttitude, t0 + 3'180'000'000));
  EXPECT_TRUE(s.due(Stream::kAttitude, t0 + 3'200'000'000));
}

TEST(MavlinkStreams, RequestOnceSendsAtTheNextCall) {
  StreamScheduler s;
  EXPECT_TRUE(s.due(Stream::kSysStatus, 0));
  EXPECT_TRUE(s.request_once(MAVLINK_MSG_ID_SYS_STATUS));
  EXPECT_TRUE(s.due(Stream::kSysStatus, kCycleNs));
  EXPECT_FALSE(s.due(Stream::kSysStatus, 2 * kCycleNs));
  EXPECT_FALSE(s.request_once(MAVLINK_MSG_ID_GPS_RAW_INT));
}

}  // namespace
