// The simulated Water Linked DVL A50 of `rov_sim hil --dvl ADDR:PORT`: the DVL model
// (sim_host/plant/nav_sensor_models.hpp, the scenario's [sensors.dvl] table) behind a TCP
// server like the DVL's own (hal/dvl/PROTOCOL.md, "Network" and "TCP JSON protocol", [WLJ]
// dvl-json-protocol.md: TCP port 16171, one JSON report per line).
//
// Reports, each one line ended by CR LF (Water Linked's own dvl-python tcp parser [WLPY]
// splits the stream on "\r\n"; a reader that splits on LF sees the CR as JSON whitespace):
//   velocity report at the model's rate (2-15 Hz by altitude, "Velocity-and-transducer report"):
//     {"time":ms since the previous report,"vx","vy","vz" [m/s, DVL axes],"fom" [m/s],
//      "covariance":[[..3],[..3],[..3]] [(m/s)^2],"altitude" [m],
//      "transducers":[{"id":0..3,"velocity","distance","rssi","nsd","beam_valid"} x 4],
//      "velocity_valid","status":0,"tracking_mode":"bottom" (json_v3.2 and later),
//      "format":"json_v3.3","type":"velocity",
//      "time_of_validity" [Unix us, the ping],"time_of_transmission" [Unix us, before sending]}
//   dead-reckoning report at 5 Hz ([WLJ] "expected update rate is 5 Hz"):
//     {"ts" [Unix s],"x","y","z" [m],"std" [m],"roll","pitch","yaw" [deg],
//      "type":"position_local","status":0,"format":"json_v3.3"}
// Numbers are written with std::to_chars (shortest round trip) into a fixed buffer by our own
// small writer; a report with a non-finite value is not sent (counted). Unix times are the
// simulator's CLOCK_REALTIME (CLOCK_MONOTONIC + the offset at start). Input from clients
// (commands) is read and discarded (counted).
//
// Sockets: non-blocking, serviced from the simulator's loop like its other endpoints
// (service() returns at once). Up to max_clients connections (more are accepted and closed);
// a client whose pending output would pass 64 KiB (it does not read) is dropped (counted).
//
// Faults ([[fault]], faults.hpp; scenario time, from the arm): dvl_lost_lock (pings report
// velocity_valid false, the model searches at its search rate), dvl_disconnect (every
// connection closed and the listening socket with it: connect() is refused; at the window's
// end the server listens again on the same address and port). The DVL keeps pinging through
// both (its reports go nowhere while disconnected).
#pragma once

#include <netinet/in.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "faults.hpp"
#include "nav_sensor_models.hpp"

namespace rov::sim::hil {

inline constexpr std::uint16_t kDvlTcpPort = 16171;  ///< hal/dvl/PROTOCOL.md [WLJ]
inline constexpr std::size_t kDvlJsonMax = 2048;     ///< longest report line (~1.1 kB with 17-digit numbers)

/// "ADDR:PORT" (an IPv4 address or a host name; port 0..65535, 0 = any free port) into `out`.
/// Empty string, or what is wrong.
std::string parse_tcp_endpoint(const std::string& text, sockaddr_in& out);

/// One velocity report line (with CR LF) into buf. 0 when it does not fit or a value is not
/// finite: nothing is to be sent then.
std::size_t format_velocity_json(const nav::DvlMeasurement& m, std::int64_t time_of_validity_us,
                                 std::int64_t time_of_transmission_us, char* buf, std::size_t cap);
/// One position_local line (with CR LF); ts_s [Unix s]. 0 as above.
std::size_t format_position_json(const nav::DvlPositionReport& p, double ts_s, char* buf, std::size_t cap);

struct DvlServerCounters {
  std::uint64_t accepted = 0;      ///< connections taken
  std::uint64_t refused_full = 0;  ///< accepted and closed at once: max_clients reached
  std::uint64_t peer_closed = 0;   ///< the client closed (or reset) its connection
  std::uint64_t dropped_slow = 0;  ///< closed by us: its pending output passed the limit
  std::uint64_t send_errors = 0;   ///< send() failed other than EAGAIN
  std::uint64_t rx_bytes = 0;      ///< client input, discarded
  std::uint64_t lines = 0;         ///< lines handed to broadcast()
  std::uint64_t bytes_sent = 0;
  std::uint64_t listen_errors = 0;  ///< re-listening after a disconnect failed (retried)
  std::uint64_t offline_periods = 0;
};

/// The TCP side.
class DvlServer {
 public:
  static constexpr std::size_t kMaxPending = 65536;  ///< per client [bytes]

  DvlServer() = default;
  ~DvlServer();
  DvlServer(const DvlServer&) = delete;
  DvlServer& operator=(const DvlServer&) = delete;

  /// Listens on addr (port 0: any free port, then kept for re-listening). Empty or an error.
  std::string open(const sockaddr_in& addr, std::size_t max_clients = 4);
  void close();
  /// true: every client and the listening socket closed (connect() is refused); false: listens
  /// again (retried by service() while the address is not free).
  void set_offline(bool offline);
  [[nodiscard]] bool offline() const { return offline_; }
  /// Non-blocking: accepts, reads and discards client input, sends pending output.
  void service();
  /// Queues one line for every client and sends what the sockets take now.
  void broadcast(const char* data, std::size_t n);

  [[nodiscard]] std::uint16_t port() const { return ntohs(addr_.sin_port); }
  [[nodiscard]] std::size_t clients() const { return clients_.size(); }
  [[nodiscard]] bool listening() const { return listen_fd_ >= 0; }
  [[nodiscard]] const DvlServerCounters& counters() const { return counters_; }

 private:
  struct Client {
    int fd = -1;
    std::string pending;
  };
  std::string listen_now();
  void drop(std::size_t i);
  bool flush(Client& c);  ///< false: the client is gone

  sockaddr_in addr_{};
  bool is_open_ = false;
  std::size_t max_clients_ = 4;
  int listen_fd_ = -1;
  bool offline_ = false;
  std::vector<Client> clients_;
  DvlServerCounters counters_;
};

/// One velocity report as the endpoint produced it.
struct DvlReportRow {
  std::int64_t ping_ns = 0;  ///< CLOCK_MONOTONIC of the ping (time of validity)
  std::int64_t tx_ns = 0;    ///< CLOCK_MONOTONIC when it was handed to the server
  double t_s = 0.0;          ///< scenario time of the ping (< 0 before scenario time 0)
  std::size_t clients = 0;   ///< connections it went to
  nav::DvlMeasurement m;
};

/// The DVL as `rov_sim hil` runs it: model, server, faults, 5 Hz dead-reckoning reports.
class DvlEndpoint {
 public:
  DvlEndpoint(const nav::DvlModelConfig& config, std::uint64_t seed);

  /// Opens the server; start_ns is the DVL's time 0 (CLOCK_MONOTONIC, its first ping).
  std::string open(const sockaddr_in& addr, std::int64_t start_ns, std::size_t max_clients = 4);
  /// The next instant [CLOCK_MONOTONIC ns] with work for service(): a ping, a transmission, a
  /// position report.
  [[nodiscard]] std::int64_t next_deadline_ns() const;
  /// Does what is due at now_ns with the plant state at now (eta, nu). scenario_t_s: the
  /// scenario time of now (faults apply from 0 on). realtime = monotonic + real_offset_ns.
  void service(std::int64_t now_ns, double scenario_t_s, const nav::Vec6& eta, const nav::Vec6& nu,
               const std::vector<Fault>& faults, std::int64_t real_offset_ns);

  /// Velocity reports produced (kept up to reserve_log()'s capacity).
  void reserve_log(std::size_t rows) { log_.reserve(rows); }
  [[nodiscard]] const std::vector<DvlReportRow>& log() const { return log_; }
  [[nodiscard]] const DvlServer& server() const { return server_; }
  [[nodiscard]] DvlServer& server() { return server_; }
  [[nodiscard]] const nav::DvlModel& model() const { return model_; }
  [[nodiscard]] std::uint64_t velocity_reports() const { return velocity_reports_; }
  [[nodiscard]] std::uint64_t position_reports() const { return position_reports_; }
  [[nodiscard]] std::uint64_t not_sent_non_finite() const { return non_finite_; }

  static constexpr std::int64_t kPositionPeriodNs = 200'000'000;  ///< 5 Hz ([WLJ])

 private:
  nav::DvlModel model_;
  DvlServer server_;
  std::int64_t start_ns_ = 0;
  std::int64_t next_position_ns_ = 0;
  std::deque<DvlReportRow> pending_;  ///< pinged, waiting for latency_s
  std::vector<DvlReportRow> log_;
  std::uint64_t velocity_reports_ = 0;
  std::uint64_t position_reports_ = 0;
  std::uint64_t non_finite_ = 0;
};

}  // namespace rov::sim::hil
