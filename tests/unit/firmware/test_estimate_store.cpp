// Learned estimates across restarts (firmware/src/estimate_store.hpp): the file format, the
// hash of what they were learned with, loading (discarded on a mismatch, clamped to the
// bounds), the atomic write under kill -9, and the app's save points and reset.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "app_fakes.hpp"
#include "estimate_store.hpp"
#include "firmware_config.hpp"

namespace {

using rov::fw::EstimateVec;
using rov::fw::testing::kConfig;
using rov::fw::testing::Rig;

struct TempDir {
  std::filesystem::path p;
  TempDir() {
    char t[] = "/tmp/rov_est_XXXXXX";
    p = ::mkdtemp(t);
  }
  ~TempDir() { std::filesystem::remove_all(p); }
  [[nodiscard]] std::string file(const char* n) const { return (p / n).string(); }
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

EstimateVec sample_theta(double k) {
  EstimateVec t{};
  for (std::size_t j = 0; j < t.size(); ++j) t[j] = k * (1.0 + 0.1 * static_cast<double>(j)) + 1e-7 * k;
  return t;
}

rov::fw::FirmwareConfig shipped() {
  rov::fw::FirmwareConfig cfg;
  std::string err;
  EXPECT_TRUE(rov::fw::load_firmware_config(kConfig, cfg, err)) << err;
  return cfg;
}

TEST(EstimateFile, RoundTripsBitForBit) {
  const EstimateVec t = sample_theta(3.14159);
  const std::string text = rov::fw::format_estimates(0x0123456789abcdefULL, t);
  EXPECT_EQ(text.rfind("rov_firmware estimates 1\nhash 0123456789abcdef\ntheta ", 0), 0U) << text;
  std::uint64_t h = 0;
  EstimateVec back{};
  ASSERT_EQ(rov::fw::parse_estimates(text, h, back), "");
  EXPECT_EQ(h, 0x0123456789abcdefULL);
  EXPECT_EQ(back, t);
}

TEST(EstimateFile, BrokenFilesSayWhy) {
  const std::string good = rov::fw::format_estimates(42, sample_theta(1.0));
  std::uint64_t h = 0;
  EstimateVec t{};
  EXPECT_NE(rov::fw::parse_estimates("", h, t).find("version 1"), std::string::npos);
  EXPECT_NE(rov::fw::parse_estimates(good.substr(0, good.size() - 4), h, t).find("truncated"), std::string::npos);
  std::string short_theta = good;
  short_theta.replace(short_theta.find("theta ") + 6,
                      short_theta.find(' ', short_theta.find("theta ") + 6) - (short_theta.find("theta ") + 6) + 1, "");
  EXPECT_NE(rov::fw::parse_estimates(short_theta, h, t).find("21 numbers"), std::string::npos)
      << rov::fw::parse_estimates(short_theta, h, t);
  std::string nan_theta = good;
  nan_theta.replace(nan_theta.find("theta ") + 6, 1, "nan ");
  EXPECT_FALSE(rov::fw::parse_estimates(nan_theta, h, t).empty());
  std::string bad_hash = good;
  bad_hash.replace(bad_hash.find("hash ") + 5, 1, "x");
  EXPECT_EQ(rov::fw::parse_estimates(bad_hash, h, t), "bad hash");
}

TEST(EstimateHash, ChangesWithWhatTheEstimatesAreLearnedWith) {
  const auto cfg = shipped();
  const auto c0 = rov::config::make_controller_config(cfg.controller, 0.02);
  const std::uint64_t h0 = rov::fw::estimate_hash(cfg.vehicle, c0);
  EXPECT_EQ(h0, rov::fw::estimate_hash(cfg.vehicle, c0)) << "deterministic";
  auto c1 = c0;
  c1.gamma_inv(5) *= 1.01;
  EXPECT_NE(rov::fw::estimate_hash(cfg.vehicle, c1), h0) << "an adaptation gain";
  auto c2 = c0;
  c2.rmd_enabled = !c2.rmd_enabled;
  EXPECT_NE(rov::fw::estimate_hash(cfg.vehicle, c2), h0) << "a flag";
  auto v = cfg.vehicle;
  v.params.mass_kg += 0.1;
  EXPECT_NE(rov::fw::estimate_hash(v, c0), h0) << "the vehicle's mass";
  auto v2 = cfg.vehicle;
  v2.thrusters[3].position_m[1] += 0.01;
  EXPECT_NE(rov::fw::estimate_hash(v2, c0), h0) << "a thruster's position";
  auto v3 = cfg.vehicle;
  v3.name = "renamed";
  EXPECT_EQ(rov::fw::estimate_hash(v3, c0), h0) << "a name is not what the estimates depend on";
}

TEST(EstimateLoad, DiscardsAMismatchAndClampsToTheBounds) {
  TempDir d;
  const auto cfg = shipped();
  const auto c = rov::config::make_controller_config(cfg.controller, 0.02);
  const std::uint64_t h = rov::fw::estimate_hash(cfg.vehicle, c);
  const std::string path = d.file("est.txt");
  auto none = rov::fw::load_estimates(path, h, c);
  EXPECT_FALSE(none.ok);
  EXPECT_NE(none.message.find("no learned estimates"), std::string::npos) << none.message;
  EstimateVec t{};
  for (std::size_t j = 0; j < t.size(); ++j) t[j] = c.theta0(static_cast<Eigen::Index>(j));
  t[5] = c.theta_max(5) * 2.0;  // beyond the projection bound
  ASSERT_EQ(rov::fw::write_file_atomically(path, rov::fw::format_estimates(h, t)), "");
  const auto got = rov::fw::load_estimates(path, h, c);
  ASSERT_TRUE(got.ok) << got.message;
  EXPECT_EQ(got.clamped, 1);
  EXPECT_DOUBLE_EQ(got.theta[5], c.theta_max(5));
  EXPECT_NE(got.message.find("1 clamped"), std::string::npos) << got.message;
  const auto other = rov::fw::load_estimates(path, h ^ 1U, c);
  EXPECT_FALSE(other.ok);
  EXPECT_NE(other.message.find("another vehicle or controller configuration"), std::string::npos) << other.message;
  EXPECT_EQ(other.message.find('\n'), std::string::npos);
  std::ofstream(path) << "rov_firmware estimates 1\nhash 00000000";  // torn by hand
  const auto torn = rov::fw::load_estimates(path, h, c);
  EXPECT_FALSE(torn.ok);
  EXPECT_NE(torn.message.find("discarded"), std::string::npos) << torn.message;
}

// kill -9 at random instants of a child that rewrites the file as fast as it can, alternating
// two contents: whatever instant the kill hits, the file is one of the two, whole.
TEST(EstimateWrite, KillNineMidWriteLeavesTheOldOrTheNewFile) {
  TempDir d;
  const std::string path = d.file("est.txt");
  const std::string a = rov::fw::format_estimates(1, sample_theta(1.0));
  const std::string b = rov::fw::format_estimates(2, sample_theta(2.0));
  ASSERT_EQ(rov::fw::write_file_atomically(path, a), "");
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> delay_us(0, 3000);
  int saw_a = 0, saw_b = 0;
  for (int round = 0; round < 40; ++round) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      for (std::uint64_t k = 0;; ++k) (void)rov::fw::write_file_atomically(path, (k & 1U) != 0U ? a : b);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200 + delay_us(rng)));
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status));
    const std::string now = slurp(path);
    ASSERT_TRUE(now == a || now == b) << "round " << round << ": a torn file (" << now.size() << " bytes)";
    (now == a ? saw_a : saw_b)++;
    std::uint64_t h = 0;
    EstimateVec t{};
    ASSERT_EQ(rov::fw::parse_estimates(now, h, t), "");
  }
  EXPECT_GT(saw_a + saw_b, 0);
}

TEST(EstimateStore, WritesOnItsOwnThreadAndStopsWithTheLastSnapshot) {
  TempDir d;
  const std::string path = d.file("est.txt");
  {
    rov::fw::EstimateStore s(path, 77);
    // post() is a try-lock: it is refused while the writer holds the lock (here: the thread's
    // start, before it waits), and the loop posts again a cycle later. Under qemu that window
    // once refused the first post (CI, aarch64); so post as the loop does, once per "cycle".
    bool posted = false;
    for (int cycle = 0; cycle < 500 && !posted; ++cycle) {
      posted = s.post(sample_theta(1.0));
      if (!posted) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    EXPECT_TRUE(posted) << "refused for 500 cycles: the writer kept its lock";
    s.save_and_stop(sample_theta(5.0));
    EXPECT_GE(s.writes(), 1U);
    EXPECT_EQ(s.failures(), 0U);
  }
  std::uint64_t h = 0;
  EstimateVec t{};
  ASSERT_EQ(rov::fw::parse_estimates(slurp(path), h, t), "");
  EXPECT_EQ(h, 77U);
  EXPECT_EQ(t, sample_theta(5.0)) << "the shutdown snapshot is the last one written";
  rov::fw::EstimateStore bad(d.file("no/such/dir/est.txt"), 1);
  bad.save_and_stop(sample_theta(1.0));
  EXPECT_EQ(bad.failures(), 1U);
  EXPECT_NE(bad.last_error().find("cannot create"), std::string::npos) << bad.last_error();
}

// The app's save points: at disarm (and not while disarmed), periodic while armed; what one
// firmware learned, the next one starts from; reset-estimates and EST_RESET go back to theta0.
TEST(EstimateApp, SavedAtDisarmAndLoadedByTheNextStart) {
  TempDir d;
  const std::string path = d.file("est.txt");
  EstimateVec learned{};
  {
    Rig r;
    rov::fw::EstimateStore store(path, r.app->estimate_hash());
    r.app->set_estimate_store(&store, 1.0);  // every second while armed
    for (int k = 0; k < 3; ++k) r.tick();
    EXPECT_EQ(r.app->estimate_saves_posted(), 0U) << "nothing learned while disarmed: nothing saved";
    ASSERT_EQ(r.cmd("arm"), "ok armed");
    r.cmd("heading 90");
    for (int k = 0; k < 120; ++k) r.tick();  // 2.4 s armed
    EXPECT_EQ(r.app->estimate_saves_posted(), 2U) << "periodic saves while armed";
    ASSERT_EQ(r.cmd("disarm"), "ok disarmed");
    r.tick();
    EXPECT_EQ(r.app->estimate_saves_posted(), 3U) << "one at the disarm";
    learned = r.app->estimates();
    store.stop();
  }
  Rig next;
  const auto le = rov::fw::load_estimates(path, next.app->estimate_hash(), next.app->controller_config());
  ASSERT_TRUE(le.ok) << le.message;
  EXPECT_EQ(le.theta, learned);
  ASSERT_TRUE(next.app->set_estimates(le.theta));
  EXPECT_EQ(next.app->estimates(), learned);
  EstimateVec theta0{};
  for (std::size_t j = 0; j < theta0.size(); ++j)
    theta0[j] = next.app->controller_config().theta0(static_cast<Eigen::Index>(j));
  EXPECT_NE(learned, theta0) << "the first firmware learned something";
  // reset-estimates: disarmed only.
  for (int k = 0; k < 3; ++k) next.tick();
  ASSERT_EQ(next.cmd("arm"), "ok armed");
  EXPECT_EQ(next.cmd("reset-estimates"), "error disarm first");
  ASSERT_EQ(next.cmd("disarm"), "ok disarmed");
  EXPECT_EQ(next.cmd("reset-estimates"), "ok estimates reset");
  EXPECT_EQ(next.app->estimates(), theta0);
  // EST_RESET over the link: an action parameter that reads back 0.
  ASSERT_TRUE(next.app->set_estimates(learned));
  next.app->params().estimate_reset = 1;
  next.tick();
  EXPECT_EQ(next.app->estimates(), theta0);
  EXPECT_EQ(next.app->params().estimate_reset, 0);
}

}  // namespace
