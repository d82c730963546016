// Binary EM Attitude 3000 telegram (hal/mru/PROTOCOL.md): decoding, units and signs,
// status byte, ranges, synchronisation and resynchronisation.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "mru_test_util.hpp"
#include "rov/mru/mru_parser.hpp"

namespace rov::mru {
namespace {

using test::concat;
using test::deg;
using test::em3000;
using test::push_all;

// hal/mru/PROTOCOL.md, "Example telegram (derived)".
const std::vector<std::uint8_t> kExample = {0x90, 0x90, 0x7B, 0x00, 0xD3, 0xFF, 0x0C, 0x00, 0x39, 0x30};

std::vector<std::uint8_t> repeat(const std::vector<std::uint8_t>& t, int n) {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < n; ++i) {
    out.insert(out.end(), t.begin(), t.end());
  }
  return out;
}

TEST(MruEm3000, DerivedExampleBytesAreWhatTheFieldRulesSay) {
  // Independent check of the spec's hand-derived example: 0x007B = 123 -> +1.23 deg,
  // 0xFFD3 = -45 -> -0.45 deg, 0x000C = 12 cm up, 0x3039 = 12345 -> 123.45 deg.
  EXPECT_EQ(em3000(0x90, 123, -45, 12, 12345), kExample);
}

TEST(MruEm3000, DecodesTheSpecExample) {
  MruParser p(Protocol::kEm3000);
  // Out of lock a telegram is accepted only with a second header 10 bytes later.
  const auto out = push_all(p, repeat(kExample, 2), 55);
  ASSERT_EQ(out.size(), 2U);
  const MruSample& s = out[0];
  EXPECT_EQ(s.source, Source::kEm3000);
  EXPECT_EQ(s.stamp_ns, 55);
  EXPECT_EQ(s.raw_status, 0x90);
  EXPECT_EQ(s.valid_mask, 0x0F);
  EXPECT_NEAR(s.roll_rad, 1.23 * kPi / 180.0, 1e-15);    // port side up == starboard down
  EXPECT_NEAR(s.pitch_rad, -0.45 * kPi / 180.0, 1e-15);  // bow down
  EXPECT_DOUBLE_EQ(s.heave_m, -0.12);                    // 0.12 m UP is -0.12 m down
  EXPECT_NEAR(s.yaw_rad, 123.45 * kPi / 180.0, 1e-15);
  for (const Field f : {Field::kRoll, Field::kPitch, Field::kYaw, Field::kHeave}) {
    EXPECT_EQ(s.quality_of(f), Quality::kNormal);
  }
  EXPECT_FALSE(s.valid(Field::kYawRate)) << "EM3000 carries no rates";
  EXPECT_EQ(p.counters().frames_ok, 2U);
  EXPECT_EQ(p.counters().garbage_bytes, 0U);
  EXPECT_TRUE(p.em3000_locked());
}

TEST(MruEm3000, SingleTelegramWaitsForTheNextHeader) {
  MruParser p(Protocol::kEm3000);
  EXPECT_TRUE(push_all(p, kExample, 1).empty());
  EXPECT_FALSE(p.em3000_locked());
  const auto out = push_all(p, std::vector<std::uint8_t>{0x00, 0x90}, 2);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].stamp_ns, 1) << "stamped when its own last byte arrived";
  // Locked: the next telegram is decoded as soon as its 10th byte arrives.
  const auto next = push_all(p, std::vector<std::uint8_t>(kExample.begin() + 2, kExample.end()), 3);
  ASSERT_EQ(next.size(), 1U);
  EXPECT_EQ(next[0].raw_status, 0x00);
  EXPECT_EQ(next[0].stamp_ns, 3);
}

TEST(MruEm3000, LittleEndianSignsAndExtremes) {
  struct Case {
    std::int16_t roll, pitch, heave;
    std::uint16_t heading;
  };
  const Case cases[] = {{0, 0, 0, 0},   {18000, 9000, 10000, 35999}, {-18000, -9000, -10000, 18000},
                        {-1, 1, -1, 1}, {256, -256, 255, 17999},     {12345, -4321, -9999, 27000}};
  for (const Case& c : cases) {
    MruParser p(Protocol::kEm3000);
    const auto t = em3000(0x00, c.roll, c.pitch, c.heave, c.heading);
    const auto out = push_all(p, repeat(t, 2));
    ASSERT_EQ(out.size(), 2U);
    const MruSample& s = out[0];
    EXPECT_NEAR(s.roll_rad, deg(c.roll / 100.0), 1e-12);
    EXPECT_NEAR(s.pitch_rad, deg(c.pitch / 100.0), 1e-12);
    EXPECT_NEAR(s.heave_m, -c.heave / 100.0, 1e-12);
    EXPECT_NEAR(s.yaw_rad, test::expected_yaw(c.heading / 100.0), 1e-12);
    EXPECT_GE(s.yaw_rad, -kPi);
    EXPECT_LT(s.yaw_rad, kPi);
  }
}

TEST(MruEm3000, StatusByteSetsQualityAndValidity) {
  for (int status = 0; status <= 0xFF; ++status) {
    const auto st = static_cast<std::uint8_t>(status);
    const bool is_status = status == 0x00 || (status >= 0x90 && status <= 0xAF);
    MruParser p(Protocol::kEm3000);
    // Locked on good telegrams before and after the one under test.
    const auto good = em3000(0x90, 100, 200, 300, 400);
    const auto out = push_all(p, concat({good, good, em3000(st, 100, 200, 300, 400), good, good}));
    if (!is_status) {
      // Not a header: the lock is lost there, its 10 bytes are garbage, the next is found.
      ASSERT_EQ(out.size(), 4U) << status;
      for (const auto& s : out) {
        EXPECT_EQ(s.raw_status, 0x90) << status;
      }
      EXPECT_EQ(p.counters().sync_losses, 1U) << status;
      EXPECT_EQ(p.counters().garbage_bytes, 10U) << status;
      continue;
    }
    ASSERT_EQ(out.size(), 5U) << status;
    const MruSample& s = out[2];
    EXPECT_EQ(s.raw_status, st);
    Quality q = Quality::kNormal;
    if (status >= 0x91 && status <= 0x99) {
      q = Quality::kReduced;
    } else if (status >= 0x9A && status <= 0x9F) {
      q = Quality::kInvalid;
    } else if (status >= 0xA0) {
      q = Quality::kSensorError;
    }
    EXPECT_EQ(s.quality_of(Field::kRoll), q) << status;
    EXPECT_EQ(s.quality_of(Field::kHeave), q) << status;
    const bool usable = q == Quality::kNormal || q == Quality::kReduced;
    EXPECT_EQ(s.valid_mask, usable ? 0x0F : 0x00) << status;
    if (usable) {
      EXPECT_NEAR(s.roll_rad, deg(1.0), 1e-15);
    } else {
      EXPECT_EQ(s.roll_rad, 0.0);
      EXPECT_EQ(s.yaw_rad, 0.0);
    }
    EXPECT_EQ(p.counters().invalid_status, usable ? 0U : 1U) << status;
    EXPECT_EQ(p.counters().sensor_errors, q == Quality::kSensorError ? 1U : 0U) << status;
    EXPECT_EQ(p.counters().sync_losses, 0U) << status;
    EXPECT_EQ(p.last_error(), FrameError::kNone);
  }
}

TEST(MruEm3000, InvalidAndReducedStatusExplicitly) {
  MruParser p(Protocol::kEm3000);
  const auto out = push_all(p, concat({em3000(0x95, 1, 2, 3, 4), em3000(0x9A, 1, 2, 3, 4)}));
  ASSERT_EQ(out.size(), 2U) << "the first is confirmed by the second header, then locked";
  EXPECT_EQ(out[0].valid_mask, 0x0F);
  EXPECT_EQ(out[0].quality_of(Field::kYaw), Quality::kReduced);
  EXPECT_NEAR(out[0].yaw_rad, deg(0.04), 1e-15) << "reduced accuracy: still used";
  EXPECT_EQ(out[1].valid_mask, 0x00);
  EXPECT_EQ(out[1].quality_of(Field::kYaw), Quality::kInvalid);
  EXPECT_EQ(p.last_error(), FrameError::kInvalidStatus);
  const auto more = push_all(p, concat({em3000(0xA3, 1, 2, 3, 4), em3000(0x00, 1, 2, 3, 4)}));
  ASSERT_EQ(more.size(), 2U);
  EXPECT_EQ(more[0].valid_mask, 0x00);
  EXPECT_EQ(more[0].quality_of(Field::kYaw), Quality::kSensorError);
  EXPECT_EQ(more[1].valid_mask, 0x0F);
  EXPECT_EQ(more[1].quality_of(Field::kYaw), Quality::kNormal);
  EXPECT_EQ(p.counters().invalid_status, 2U);
  EXPECT_EQ(p.counters().sensor_errors, 1U);
  EXPECT_EQ(p.counters().frames_ok, 4U);
  EXPECT_EQ(p.last_error(), FrameError::kNone);
}

TEST(MruEm3000, OutOfRangeTelegramsAreRejectedWhole) {
  struct Case {
    std::int16_t roll, pitch, heave;
    std::uint16_t heading;
  };
  const Case bad[] = {{18001, 0, 0, 0},  {-18001, 0, 0, 0}, {0, 9001, 0, 0},  {0, -9001, 0, 0}, {0, 0, 10001, 0},
                      {0, 0, -10001, 0}, {0, 0, 0, 36000},  {0, 0, 0, 65535}, {32767, 0, 0, 0}, {-32768, 0, 0, 0}};
  for (const Case& c : bad) {
    MruParser p(Protocol::kEm3000);
    const auto good = em3000(0x90, 1, 1, 1, 1);
    const auto out = push_all(p, concat({good, em3000(0x90, c.roll, c.pitch, c.heave, c.heading), good, good}));
    EXPECT_EQ(p.counters().out_of_range, 1U);
    EXPECT_EQ(p.last_error(), FrameError::kNone);
    ASSERT_EQ(out.size(), 3U) << "all three good telegrams, nothing of the bad one";
    for (const auto& s : out) {
      EXPECT_NEAR(s.roll_rad, deg(0.01), 1e-15);
      EXPECT_NEAR(s.heave_m, -0.01, 1e-15);
    }
    EXPECT_TRUE(p.em3000_locked());
  }
  // Edges that are in range.
  MruParser p(Protocol::kEm3000);
  const auto edge = em3000(0x90, -18000, 9000, -10000, 35999);
  const auto out = push_all(p, concat({edge, edge}));
  ASSERT_EQ(out.size(), 2U);
  EXPECT_NEAR(out[0].roll_rad, -kPi, 1e-12);
  EXPECT_NEAR(out[0].pitch_rad, kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(out[0].heave_m, 100.0);
  EXPECT_NEAR(out[0].yaw_rad, deg(-0.01), 1e-12);
}

TEST(MruEm3000, ResynchronisesAfterRandomGarbage) {
  std::mt19937 rng(7);
  for (const bool confirm : {false, true}) {
    MruParserConfig cfg;
    cfg.protocol = Protocol::kEm3000;
    cfg.em3000.confirm_every_frame = confirm;
    int total_fakes = 0;
    for (int trial = 0; trial < 300; ++trial) {
      const auto t = em3000(0x90, static_cast<std::int16_t>(trial), -200, 50, static_cast<std::uint16_t>(trial * 100));
      std::vector<std::uint8_t> garbage(rng() % 40U);
      for (auto& b : garbage) {
        b = static_cast<std::uint8_t>(rng() & 0xFFU);
      }
      MruParser p(cfg);
      const auto out = push_all(p, concat({repeat(t, 3), garbage, repeat(t, 4)}));
      int real = 0;
      for (const auto& s : out) {
        const bool is_real = s.raw_status == 0x90 && std::fabs(s.pitch_rad - deg(-2.0)) < 1e-15 &&
                             std::fabs(s.roll_rad - deg(trial / 100.0)) < 1e-15;
        real += is_real ? 1 : 0;
        // Whatever was emitted satisfies the documented ranges.
        EXPECT_LE(std::fabs(s.roll_rad), kPi + 1e-12);
        EXPECT_LE(std::fabs(s.pitch_rad), kPi / 2 + 1e-12);
        EXPECT_LE(std::fabs(s.heave_m), 100.0);
      }
      const int fakes = static_cast<int>(out.size()) - real;
      total_fakes += fakes;
      // Garbage may swallow the telegram after it (and yield one look-alike), never more.
      EXPECT_GE(real, confirm ? 5 : 6) << "trial " << trial;
      EXPECT_LE(fakes, 1) << "trial " << trial;
      // Afterwards locked on the real boundaries: the next telegram comes out (confirm
      // mode: the one held back).
      const auto more = push_all(p, t);
      ASSERT_EQ(more.size(), 1U) << trial;
      EXPECT_NEAR(more[0].heave_m, -0.5, 1e-15);
    }
    EXPECT_LE(total_fakes, 6) << "look-alikes in garbage must stay rare (confirm=" << confirm << ")";
  }
}

TEST(MruEm3000, GarbageBeforeTheFirstTelegramIsCounted) {
  // Garbage free of header-like bytes: every byte of it is counted.
  const std::vector<std::uint8_t> garbage = {0x01, 0x02, 0x90, 0x33, 0xFF, 0x00, 0x11, 0x90};
  MruParser p(Protocol::kEm3000);
  const auto out = push_all(p, concat({garbage, repeat(kExample, 3)}));
  ASSERT_EQ(out.size(), 3U);
  EXPECT_EQ(p.counters().garbage_bytes, garbage.size());
}

TEST(MruEm3000, FalseHeaderPairIsNotTakenForATelegram) {
  // 90 90 in the garbage is a candidate header, but no header follows it 10 bytes later.
  const std::vector<std::uint8_t> garbage = {0x90, 0x90, 0x01, 0x02, 0x03};
  MruParser p(Protocol::kEm3000);
  const auto out = push_all(p, concat({garbage, repeat(kExample, 3)}));
  ASSERT_EQ(out.size(), 3U);
  for (const auto& s : out) {
    EXPECT_NEAR(s.yaw_rad, deg(123.45), 1e-12);
  }
  EXPECT_EQ(p.counters().garbage_bytes, garbage.size());
  EXPECT_EQ(p.counters().out_of_range, 0U);
}

TEST(MruEm3000, AmbiguousFramingIsResolvedByRange) {
  // Status 0x00 and roll low byte 0x90 make "00 90 90": a "90 90" header one byte later is
  // confirmed too, but that framing gives pitch 0x9009 (out of range): the real one wins.
  const auto tricky = em3000(0x00, 0x0090, 0x0900, 0x0090, 0x0090);
  MruParser p(Protocol::kEm3000);
  const auto out = push_all(p, repeat(tricky, 6));
  ASSERT_EQ(out.size(), 6U);
  for (const auto& s : out) {
    EXPECT_EQ(s.raw_status, 0x00);
    EXPECT_NEAR(s.roll_rad, deg(1.44), 1e-15);
  }
  EXPECT_EQ(p.counters().garbage_bytes, 0U);
  EXPECT_EQ(p.counters().out_of_range, 0U);
  EXPECT_EQ(p.counters().sync_losses, 0U);
}

TEST(MruEm3000, HeadingHighByteZeroDoesNotFoolTheSync) {
  // Heading 1.23 deg (high byte 0x00) before the next "90 90" header forms a "00 90"
  // candidate one byte early in every telegram, and with these values that framing is in
  // range too. Joining mid-telegram must still lock on the real boundaries.
  const auto t = em3000(0x90, 16, -30, 20, 123);
  const auto stream = repeat(t, 6);
  for (std::size_t cut = 0; cut < 10; ++cut) {
    MruParser p(Protocol::kEm3000);
    const auto out = push_all(p, std::vector<std::uint8_t>(stream.begin() + static_cast<long>(cut), stream.end()));
    ASSERT_EQ(out.size(), cut == 0 ? 6U : 5U) << cut;
    for (const auto& s : out) {
      EXPECT_EQ(s.raw_status, 0x90) << cut;
      EXPECT_NEAR(s.roll_rad, deg(0.16), 1e-15) << cut;
      EXPECT_NEAR(s.yaw_rad, deg(1.23), 1e-15) << cut;
    }
    EXPECT_EQ(p.counters().garbage_bytes, cut == 0 ? 0U : 10U - cut) << cut;
  }
}

TEST(MruEm3000, LosesLockOnAMissingHeaderAndRecovers) {
  MruParser p(Protocol::kEm3000);
  auto stream = repeat(kExample, 3);
  stream.push_back(0x42);  // one inserted byte between telegrams
  const auto rest = repeat(kExample, 3);
  stream.insert(stream.end(), rest.begin(), rest.end());
  const auto out = push_all(p, stream);
  EXPECT_EQ(p.counters().sync_losses, 1U);
  EXPECT_EQ(p.counters().garbage_bytes, 1U);
  ASSERT_EQ(out.size(), 6U);
  for (const auto& s : out) {
    EXPECT_NEAR(s.yaw_rad, deg(123.45), 1e-12);
  }
  EXPECT_TRUE(p.em3000_locked());
}

TEST(MruEm3000, ByteInsertedInsideATelegramCostsAtMostOneSample) {
  for (std::size_t at = 1; at < 10; ++at) {
    for (const std::uint8_t extra : {std::uint8_t{0x00}, std::uint8_t{0x42}, std::uint8_t{0x90}, std::uint8_t{0xFF}}) {
      auto stream = repeat(kExample, 3);
      stream.insert(stream.begin() + static_cast<long>(20 + at), extra);
      const auto rest = repeat(kExample, 3);
      stream.insert(stream.end(), rest.begin(), rest.end());
      MruParser p(Protocol::kEm3000);
      const auto out = push_all(p, stream);
      int real = 0;
      for (const auto& s : out) {
        real += (std::fabs(s.yaw_rad - deg(123.45)) < 1e-12 && std::fabs(s.roll_rad - deg(1.23)) < 1e-15) ? 1 : 0;
      }
      EXPECT_GE(real, 5) << at << " " << int{extra};
      EXPECT_LE(static_cast<int>(out.size()) - real, 1) << "locked mode may decode the slipped telegram once";
      EXPECT_TRUE(p.em3000_locked());
    }
  }
}

TEST(MruEm3000, ConfirmEveryFrameNeverDecodesASlippedTelegram) {
  MruParserConfig cfg;
  cfg.protocol = Protocol::kEm3000;
  cfg.em3000.confirm_every_frame = true;
  MruParser p(cfg);
  std::vector<std::uint8_t> stream = repeat(kExample, 3);
  // Replace the 3rd telegram's last byte by two bytes: a slip inside a telegram.
  stream.back() = 0x31;
  stream.push_back(0x30);
  const auto rest = repeat(kExample, 4);
  stream.insert(stream.end(), rest.begin(), rest.end());
  const auto out = push_all(p, stream);
  for (const auto& s : out) {
    EXPECT_NEAR(s.yaw_rad, deg(123.45), 1e-12) << "only intact telegrams";
  }
  EXPECT_EQ(out.size(), 5U);  // 2 + 3 (the last waits for a next header)
  // Latency: a telegram is released only by the next header.
  MruParser q(cfg);
  EXPECT_EQ(push_all(q, repeat(kExample, 3)).size(), 2U);
  EXPECT_EQ(push_all(q, std::vector<std::uint8_t>{0x90, 0x90}).size(), 1U);
}

std::vector<std::uint8_t> mixed_stream() {
  return concat({{0x12, 0x90},
                 em3000(0x90, 1, 2, 3, 4),
                 em3000(0x00, -5, 6, -7, 8),
                 em3000(0x9B, 0, 0, 0, 0),
                 {0x90, 0x90, 0x90},
                 em3000(0x93, 9, 10, 11, 35999),
                 em3000(0x90, 0, 0, 0, 36000),
                 em3000(0xA1, 0, 0, 0, 0),
                 em3000(0x00, 100, 100, 100, 100),
                 em3000(0x00, 0, 0, 0, 0)});
}

TEST(MruEm3000, EverySplitPointGivesTheSameResult) {
  for (const bool confirm : {false, true}) {
    MruParserConfig cfg;
    cfg.protocol = Protocol::kEm3000;
    cfg.em3000.confirm_every_frame = confirm;
    const auto stream = mixed_stream();
    MruParser ref(cfg);
    const auto want = push_all(ref, stream);
    ASSERT_GE(want.size(), 5U);
    for (std::size_t k = 0; k <= stream.size(); ++k) {
      MruParser p(cfg);
      auto got = push_all(p, stream.data(), k, 0);
      const auto rest = push_all(p, stream.data() + k, stream.size() - k, 0);
      got.insert(got.end(), rest.begin(), rest.end());
      ASSERT_EQ(got.size(), want.size()) << k;
      for (std::size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].raw_status, want[i].raw_status) << k;
        EXPECT_EQ(got[i].valid_mask, want[i].valid_mask) << k;
        EXPECT_EQ(got[i].roll_rad, want[i].roll_rad) << k;
        EXPECT_EQ(got[i].yaw_rad, want[i].yaw_rad) << k;
        EXPECT_EQ(got[i].heave_m, want[i].heave_m) << k;
      }
      EXPECT_EQ(p.counters().garbage_bytes, ref.counters().garbage_bytes) << k;
      EXPECT_EQ(p.counters().out_of_range, ref.counters().out_of_range) << k;
      EXPECT_EQ(p.counters().invalid_status, ref.counters().invalid_status) << k;
    }
  }
}

TEST(MruEm3000, ByteByByteStampsAreThoseOfTheLastByte) {
  const auto stream = repeat(kExample, 4);
  MruParser p(Protocol::kEm3000);
  std::vector<MruSample> out;
  for (std::size_t i = 0; i < stream.size(); ++i) {
    const auto got = push_all(p, stream.data() + i, 1, static_cast<std::int64_t>(i));
    out.insert(out.end(), got.begin(), got.end());
  }
  ASSERT_EQ(out.size(), 4U);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].stamp_ns, static_cast<std::int64_t>(10 * i + 9));
  }
}

TEST(MruEm3000, TextIsGarbageInBinaryMode) {
  MruParser p(Protocol::kEm3000);
  const std::string s = "$PSXN,23,-2.82,1.00,235.18,-1.66*3D\r\n";
  EXPECT_TRUE(push_all(p, s).empty());
  EXPECT_EQ(p.counters().garbage_bytes, s.size());
}

TEST(MruEm3000, ResetForgetsTheLock) {
  MruParser p(Protocol::kEm3000);
  push_all(p, repeat(kExample, 2));
  ASSERT_TRUE(p.em3000_locked());
  p.reset();
  EXPECT_FALSE(p.em3000_locked());
  EXPECT_TRUE(push_all(p, kExample).empty()) << "needs two headers again";
}

}  // namespace
}  // namespace rov::mru
