// The parsers and the estimator allocate nothing: counted by the global operator new /
// malloc hook of tests/support/alloc_counter.cpp.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "mru_test_util.hpp"
#include "rov/mru/mru_parser.hpp"
#include "rov/mru/yaw_rate_estimator.hpp"

namespace rov::mru {
namespace {

TEST(MruNoAlloc, StreamingParsesWithoutAllocating) {
  // Build the input first: the test's own containers allocate.
  std::string text;
  for (int i = 0; i < 200; ++i) {
    text += test::with_checksum("PSXN,20,0,1,0,1") + "\r\n" + test::with_checksum("PSXN,23,-2.82,1.00,235.18,-1.66") +
            "\r\nxx$PSXN,2" + test::with_checksum("PSXN,24,1,2,3,4") + "\r\n$PSXN,23,1,2,3,4*00\r\n";
  }
  const auto nmea = test::bytes(text);
  std::vector<std::uint8_t> binary;
  for (int i = 0; i < 500; ++i) {
    const auto t = test::em3000(i % 3 == 0 ? 0x90 : 0x95, 100, -45, 12, static_cast<std::uint16_t>((i * 37) % 36000));
    binary.insert(binary.end(), t.begin(), t.end());
    if (i % 17 == 0) {
      binary.push_back(0x55);
    }
  }
  MruParser a(Protocol::kNmea);
  MruParser b(Protocol::kEm3000);
  YawRateEstimator est;
  std::uint64_t samples = 0;

  const std::uint64_t before = rov::test::allocation_count();
  for (int round = 0; round < 2; ++round) {
    MruParser& p = round == 0 ? a : b;
    const auto& data = round == 0 ? nmea : binary;
    std::size_t done = 0;
    std::int64_t t_ns = 0;
    while (done < data.size()) {
      const std::size_t chunk = (data.size() - done) < 37 ? data.size() - done : 37;
      std::size_t used = 0;
      while (used < chunk) {
        used += p.push(data.data() + done + used, chunk - used, t_ns);
        MruSample s;
        while (p.pop(&s)) {
          ++samples;
          (void)est.update(s);
        }
      }
      done += chunk;
      t_ns += 20'000'000;
    }
  }
  const std::uint64_t after = rov::test::allocation_count();
  EXPECT_EQ(after - before, 0U);
  EXPECT_GT(samples, 850U);
}

}  // namespace
}  // namespace rov::mru
