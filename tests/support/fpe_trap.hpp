// Traps floating-point exceptions (invalid, divide-by-zero, overflow) for the whole test
// program: a NaN or inf produced anywhere raises SIGFPE and fails the test run.
#pragma once

#include <cfenv>

#include <gtest/gtest.h>

namespace rov::test {

class FpeTrapEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW); }
  void TearDown() override { fedisableexcept(FE_ALL_EXCEPT); }
};

}  // namespace rov::test
