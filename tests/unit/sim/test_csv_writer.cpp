// rov_sim's CSV writer: every number reads back as the value written (shortest round trip),
// rows survive the buffer boundary, and a failed write is reported.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "csv_writer.hpp"

namespace {

using rov::sim::CsvWriter;

/// Everything written to a temporary file, as text.
template <class Fill>
std::string written(Fill fill) {
  std::FILE* f = std::tmpfile();
  EXPECT_NE(f, nullptr);
  if (f == nullptr) return {};
  {
    CsvWriter w(f);
    fill(w);
    EXPECT_TRUE(w.flush());
  }
  std::string s;
  std::rewind(f);
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  std::fclose(f);
  return s;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

TEST(CsvWriter, DoublesReadBackBitForBit) {
  const std::vector<double> values{0.0,
                                   -0.0,
                                   0.1,
                                   1.0 / 3.0,
                                   0.02 * 57.0,  // 1.1400000000000001
                                   -4.983364541732982e-05,
                                   std::numeric_limits<double>::denorm_min(),
                                   std::numeric_limits<double>::min(),
                                   -std::numeric_limits<double>::min(),
                                   std::numeric_limits<double>::max(),
                                   std::numeric_limits<double>::lowest(),
                                   9007199254740993.0,
                                   123456789.123456789};
  const std::string text = written([&](CsvWriter& w) {
    for (double v : values) w.num(v);
    w.end_row();
  });
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  const auto cells = split(text.substr(0, text.size() - 1));
  ASSERT_EQ(cells.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double back = std::strtod(cells[i].c_str(), nullptr);
    std::uint64_t a = 0, b = 0;
    std::memcpy(&a, &values[i], sizeof a);
    std::memcpy(&b, &back, sizeof b);
    EXPECT_EQ(a, b) << "field " << i << " \"" << cells[i] << "\"";
  }
}

TEST(CsvWriter, ShortestFormAndSpecialValues) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(written([&](CsvWriter& w) { w.num(4.0).num(0.02).num(200.0).num(1e-05).num(0.1F).end_row(); }),
            "4,0.02,200,1e-05,0.1\n");
  EXPECT_EQ(written([&](CsvWriter& w) { w.num(nan).num(inf).num(-inf).end_row(); }), "nan,inf,-inf\n");
}

TEST(CsvWriter, IntegersTextAndRows) {
  const std::string text = written([](CsvWriter& w) {
    w.text("a,b,c,d").end_row();
    w.num(std::numeric_limits<std::int64_t>::min()).num(std::numeric_limits<std::uint64_t>::max());
    w.field("\"x,y\"").num(std::uint8_t{7}).end_row();
    w.field("only").end_row();
  });
  EXPECT_EQ(text, "a,b,c,d\n-9223372036854775808,18446744073709551615,\"x,y\",7\nonly\n");
}

TEST(CsvWriter, RowsAcrossTheBufferBoundaryAreComplete) {
  constexpr int kRows = 20000;  // about 1 MB: many buffer flushes
  const std::string text = written([](CsvWriter& w) {
    for (int k = 0; k < kRows; ++k) w.num(k).num(static_cast<double>(k) * 0.02).num(std::sin(k)).end_row();
  });
  std::stringstream ss(text);
  std::string line;
  int k = 0;
  while (std::getline(ss, line)) {
    const auto cells = split(line);
    ASSERT_EQ(cells.size(), 3U) << "row " << k << ": " << line;
    EXPECT_EQ(std::strtol(cells[0].c_str(), nullptr, 10), k);
    EXPECT_EQ(std::strtod(cells[1].c_str(), nullptr), static_cast<double>(k) * 0.02) << line;
    EXPECT_EQ(std::strtod(cells[2].c_str(), nullptr), std::sin(k)) << line;
    ++k;
  }
  EXPECT_EQ(k, kRows);
}

TEST(CsvWriter, FailedWriteIsReported) {
  std::FILE* f = std::fopen("/dev/full", "w");  // every write fails with ENOSPC
  if (f == nullptr) GTEST_SKIP() << "no /dev/full";
  std::setvbuf(f, nullptr, _IONBF, 0);
  {
    CsvWriter w(f);
    w.num(1.5).end_row();
    EXPECT_FALSE(w.flush());
  }
  EXPECT_NE(std::ferror(f), 0) << "left in ferror() for AtomicFile::commit()";
  std::fclose(f);
}

}  // namespace
