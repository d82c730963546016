#include "dvl_server.hpp"
#include "endpoint.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <system_error>

namespace rov::sim::hil {

namespace {

/// A JSON text into a fixed buffer. Any failure (no room, a non-finite number) makes size() 0.
class JsonOut {
 public:
  JsonOut(char* buf, std::size_t cap) : begin_(buf), p_(buf), end_(buf + cap) {}

  JsonOut& raw(const char* s) {
    const std::size_t n = std::strlen(s);
    if (!ok_ || n > static_cast<std::size_t>(end_ - p_)) {
      ok_ = false;
      return *this;
    }
    std::memcpy(p_, s, n);
    p_ += n;
    return *this;
  }
  /// "key": (keys are our own constants: nothing to escape)
  JsonOut& key(const char* k) { return raw("\"").raw(k).raw("\":"); }
  JsonOut& num(double v) {
    if (!ok_ || !std::isfinite(v)) {
      ok_ = false;
      return *this;
    }
    const auto r = std::to_chars(p_, end_, v);  // shortest round trip: parses back to v exactly
    if (r.ec != std::errc{}) {
      ok_ = false;
    } else {
      p_ = r.ptr;
    }
    return *this;
  }
  JsonOut& integer(std::int64_t v) {
    if (!ok_) return *this;
    const auto r = std::to_chars(p_, end_, v);
    if (r.ec != std::errc{}) {
      ok_ = false;
    } else {
      p_ = r.ptr;
    }
    return *this;
  }
  JsonOut& boolean(bool b) { return raw(b ? "true" : "false"); }
  [[nodiscard]] std::size_t size() const { return ok_ ? static_cast<std::size_t>(p_ - begin_) : 0U; }

 private:
  char* begin_;
  char* p_;
  char* end_;
  bool ok_ = true;
};

constexpr const char* kFormat = "json_v3.3";  // hal/dvl/PROTOCOL.md (current docs)
constexpr const char* kLineEnd = "\r\n";      // [WLPY] splits on CR LF

}  // namespace

std::string parse_tcp_endpoint(const std::string& text, sockaddr_in& out) {
  return parse_ipv4_endpoint(text, "ADDR:PORT", SOCK_STREAM, 0, out);
}

std::size_t format_velocity_json(const nav::DvlMeasurement& m, std::int64_t time_of_validity_us,
                                 std::int64_t time_of_transmission_us, char* buf, std::size_t cap) {
  JsonOut j(buf, cap);
  j.raw("{").key("time").num(m.time_ms);
  j.raw(",").key("vx").num(m.v_m_s(0)).raw(",").key("vy").num(m.v_m_s(1)).raw(",").key("vz").num(m.v_m_s(2));
  j.raw(",").key("fom").num(m.fom_m_s);
  j.raw(",").key("covariance").raw("[");
  for (std::size_t r = 0; r < 3; ++r) {
    j.raw(r == 0 ? "[" : ",[");
    for (std::size_t c = 0; c < 3; ++c) {
      if (c > 0) j.raw(",");
      j.num(m.cov_m2_s2[3 * r + c]);
    }
    j.raw("]");
  }
  j.raw("]");
  j.raw(",").key("altitude").num(m.altitude_m);
  j.raw(",").key("transducers").raw("[");
  for (std::size_t i = 0; i < m.beams.size(); ++i) {
    const auto& b = m.beams[i];
    j.raw(i == 0 ? "{" : ",{").key("id").integer(static_cast<std::int64_t>(i));
    j.raw(",").key("velocity").num(b.velocity_m_s).raw(",").key("distance").num(b.distance_m);
    j.raw(",").key("rssi").num(b.rssi_dbm).raw(",").key("nsd").num(b.nsd_dbm);
    j.raw(",").key("beam_valid").boolean(b.valid).raw("}");
  }
  j.raw("]");
  j.raw(",").key("velocity_valid").boolean(m.valid);
  j.raw(",").key("status").integer(m.status);
  j.raw(",").key("tracking_mode").raw("\"bottom\"");
  j.raw(",").key("format").raw("\"").raw(kFormat).raw("\"");
  j.raw(",").key("type").raw("\"velocity\"");
  j.raw(",").key("time_of_validity").integer(time_of_validity_us);
  j.raw(",").key("time_of_transmission").integer(time_of_transmission_us);
  j.raw("}").raw(kLineEnd);
  return j.size();
}

std::size_t format_position_json(const nav::DvlPositionReport& p, double ts_s, char* buf, std::size_t cap) {
  JsonOut j(buf, cap);
  j.raw("{").key("ts").num(ts_s);
  j.raw(",").key("x").num(p.position_m(0)).raw(",").key("y").num(p.position_m(1));
  j.raw(",").key("z").num(p.position_m(2));
  j.raw(",").key("std").num(p.std_m);
  j.raw(",").key("roll").num(p.rpy_deg(0)).raw(",").key("pitch").num(p.rpy_deg(1));
  j.raw(",").key("yaw").num(p.rpy_deg(2));
  j.raw(",").key("type").raw("\"position_local\"");
  j.raw(",").key("status").integer(p.status);
  j.raw(",").key("format").raw("\"").raw(kFormat).raw("\"");
  j.raw("}").raw(kLineEnd);
  return j.size();
}

// ---------------------------------------------------------------------------------------------

DvlServer::~DvlServer() { close(); }

std::string DvlServer::listen_now() {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return std::string("socket: ") + std::strerror(errno);
  const int one = 1;
  (void)::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr_), sizeof addr_) != 0 || ::listen(fd, 8) != 0) {
    const std::string e = std::strerror(errno);
    ::close(fd);
    return e;
  }
  sockaddr_in bound{};
  socklen_t len = sizeof bound;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&bound), &len) == 0) addr_.sin_port = bound.sin_port;
  listen_fd_ = fd;
  return {};
}

std::string DvlServer::open(const sockaddr_in& addr, std::size_t max_clients) {
  close();
  addr_ = addr;
  addr_.sin_family = AF_INET;
  max_clients_ = max_clients == 0 ? 1 : max_clients;
  if (auto e = listen_now(); !e.empty()) {
    char a[INET_ADDRSTRLEN] = "?";
    (void)::inet_ntop(AF_INET, &addr_.sin_addr, a, sizeof a);
    return std::string("listen on ") + a + ":" + std::to_string(ntohs(addr_.sin_port)) + ": " + e;
  }
  is_open_ = true;
  offline_ = false;
  return {};
}

void DvlServer::close() {
  for (auto& c : clients_) ::close(c.fd);
  clients_.clear();
  if (listen_fd_ >= 0) ::close(listen_fd_);
  listen_fd_ = -1;
  is_open_ = false;
}

void DvlServer::set_offline(bool offline) {
  if (!is_open_ || offline == offline_) return;
  offline_ = offline;
  if (offline) {
    ++counters_.offline_periods;
    for (auto& c : clients_) ::close(c.fd);
    clients_.clear();
    if (listen_fd_ >= 0) ::close(listen_fd_);
    listen_fd_ = -1;
  } else if (!listen_now().empty()) {
    ++counters_.listen_errors;  // service() tries again
  }
}

void DvlServer::drop(std::size_t i) {
  ::close(clients_[i].fd);
  clients_.erase(clients_.begin() + static_cast<std::ptrdiff_t>(i));
}

bool DvlServer::flush(Client& c) {
  while (!c.pending.empty()) {
    const ssize_t n = ::send(c.fd, c.pending.data(), c.pending.size(), MSG_NOSIGNAL);
    if (n > 0) {
      counters_.bytes_sent += static_cast<std::uint64_t>(n);
      c.pending.erase(0, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EPIPE || errno == ECONNRESET)) {
      ++counters_.peer_closed;
    } else {
      ++counters_.send_errors;
    }
    return false;
  }
  return true;
}

void DvlServer::service() {
  if (!is_open_) return;
  if (!offline_ && listen_fd_ < 0 && !listen_now().empty()) ++counters_.listen_errors;
  if (listen_fd_ >= 0) {
    for (int k = 0; k < 16; ++k) {  // bounded per call
      const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
      if (fd < 0) break;
      if (clients_.size() >= max_clients_) {
        ::close(fd);
        ++counters_.refused_full;
        continue;
      }
      const int one = 1;
      (void)::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      clients_.push_back(Client{fd, {}});
      ++counters_.accepted;
    }
  }
  char buf[1024];
  for (std::size_t i = 0; i < clients_.size();) {
    bool gone = false;
    for (int k = 0; k < 16; ++k) {  // bounded per call
      const ssize_t n = ::recv(clients_[i].fd, buf, sizeof buf, 0);
      if (n > 0) {
        counters_.rx_bytes += static_cast<std::uint64_t>(n);
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) break;
      ++counters_.peer_closed;  // 0: orderly close; < 0: reset
      gone = true;
      break;
    }
    if (!gone && !flush(clients_[i])) gone = true;
    if (gone) {
      drop(i);
    } else {
      ++i;
    }
  }
}

void DvlServer::broadcast(const char* data, std::size_t n) {
  ++counters_.lines;
  for (std::size_t i = 0; i < clients_.size();) {
    Client& c = clients_[i];
    if (c.pending.size() + n > kMaxPending) {
      ++counters_.dropped_slow;
      drop(i);
      continue;
    }
    c.pending.append(data, n);
    if (!flush(c)) {
      drop(i);
      continue;
    }
    ++i;
  }
}

// ---------------------------------------------------------------------------------------------

DvlEndpoint::DvlEndpoint(const nav::DvlModelConfig& config, std::uint64_t seed) : model_(config, seed) {}

std::string DvlEndpoint::open(const sockaddr_in& addr, std::int64_t start_ns, std::size_t max_clients) {
  start_ns_ = start_ns;
  next_position_ns_ = start_ns;
  return server_.open(addr, max_clients);
}

std::int64_t DvlEndpoint::next_deadline_ns() const {
  std::int64_t d = start_ns_ + static_cast<std::int64_t>(std::llround(model_.next_time_s() * 1e9));
  d = std::min(d, next_position_ns_);
  if (!pending_.empty()) d = std::min(d, pending_.front().tx_ns);
  return d;
}

void DvlEndpoint::service(std::int64_t now_ns, double scenario_t_s, const nav::Vec6& eta, const nav::Vec6& nu,
                          const std::vector<Fault>& faults, std::int64_t real_offset_ns) {
  auto active = [&](FaultKind k) {
    if (scenario_t_s < 0.0) return false;
    for (const auto& f : faults)
      if (f.kind == k && f.active(scenario_t_s)) return true;
    return false;
  };
  server_.set_offline(active(FaultKind::kDvlDisconnect));
  server_.service();
  const double t_model = static_cast<double>(now_ns - start_ns_) * 1e-9;
  const auto ping_ns = start_ns_ + static_cast<std::int64_t>(std::llround(model_.next_time_s() * 1e9));
  if (now_ns >= ping_ns) {
    DvlReportRow row;
    row.ping_ns = now_ns;
    row.t_s = scenario_t_s;
    row.m = model_.ping(t_model, eta, nu, active(FaultKind::kDvlLostLock));
    row.tx_ns = now_ns + static_cast<std::int64_t>(std::llround(model_.config().latency_s * 1e9));
    pending_.push_back(row);
    ++velocity_reports_;
  }
  while (!pending_.empty() && pending_.front().tx_ns <= now_ns) {
    DvlReportRow row = pending_.front();
    pending_.pop_front();
    char buf[kDvlJsonMax];
    const std::int64_t tov_us = (row.ping_ns + real_offset_ns) / 1000;
    const std::int64_t tot_us = (now_ns + real_offset_ns) / 1000;
    const std::size_t n = format_velocity_json(row.m, tov_us, tot_us, buf, sizeof buf);
    row.tx_ns = now_ns;
    if (n == 0) {
      ++non_finite_;
    } else {
      row.clients = server_.clients();
      server_.broadcast(buf, n);
    }
    if (log_.size() < log_.capacity()) log_.push_back(row);
  }
  if (now_ns >= next_position_ns_) {
    next_position_ns_ += kPositionPeriodNs;
    if (next_position_ns_ <= now_ns) next_position_ns_ = now_ns + kPositionPeriodNs;  // late: skip, never bunch
    const nav::DvlPositionReport p = model_.position(t_model, eta);
    char buf[kDvlJsonMax];
    const std::size_t n = format_position_json(p, static_cast<double>(now_ns + real_offset_ns) * 1e-9, buf, sizeof buf);
    if (n == 0) {
      ++non_finite_;
    } else {
      server_.broadcast(buf, n);
      ++position_reports_;
    }
  }
}

}  // namespace rov::sim::hil
