// Prints the simulated MRU's telegrams for a few plant states, for the independent check
// with pynmea2 (tests/hil/psxn_pynmea2.py): per state one line
//   STATE x y z phi theta psi u v w p q r z0
// (SI units, angles rad) followed by the $PSXN,24 / $PSXN,23 pair exactly as rov_sim hil
// writes it to the pty.
#include <cstdio>

#include "mru_out.hpp"

int main() {
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  struct State {
    double eta[6], nu[6], z0;
  };
  const State states[] = {
      {{0.0, 0.0, 2.0, 0.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}, 2.0},
      {{1.0, -2.0, 2.5, 0.1, -0.05, 1.2}, {0.3, -0.1, 0.05, 0.02, -0.03, 0.25}, 2.0},
      {{0.0, 0.0, 1.5, -0.2, 0.15, -0.5}, {-0.2, 0.4, -0.1, -0.1, 0.05, -0.4}, 2.0},
      {{0.0, 0.0, 2.0, 0.0, 0.0, 4.0}, {0.0, 0.0, 0.0, 0.0, 0.0, 0.5}, 2.0},
      {{0.0, 0.0, 2.0, 0.0, 0.0, -4.0}, {0.0, 0.0, 0.0, 0.0, 0.0, -0.5}, 2.0},
  };
  for (const auto& s : states) {
    Vec6 eta;
    Vec6 nu;
    for (int i = 0; i < 6; ++i) {
      eta(i) = s.eta[i];
      nu(i) = s.nu[i];
    }
    std::printf("STATE");
    for (double v : s.eta) std::printf(" %.17g", v);
    for (double v : s.nu) std::printf(" %.17g", v);
    std::printf(" %.17g\n", s.z0);
    char buf[256];
    const std::size_t n = rov::sim::hil::format_psxn_pair(rov::sim::hil::mru_values(eta, nu, s.z0), buf, sizeof buf);
    if (n == 0) return 1;
    std::fwrite(buf, 1, n, stdout);
  }
  return 0;
}
