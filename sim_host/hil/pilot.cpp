#include "pilot.hpp"
#include "endpoint.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

// The generated MAVLink 2 C library (pymavlink's mavgen, dialect ardupilotmega), through its
// one wrapper.
#include "rov/mavlink/mavlink_c.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "atomic_file.hpp"
#include "csv_writer.hpp"
#include "rov/config/toml_reader.hpp"

namespace rov::sim::hil {

namespace {

constexpr std::int64_t kTickNs = PilotSchedule::kTickNs;
constexpr std::uint8_t kRxChannel = MAVLINK_COMM_1;

std::int64_t clock_ns(clockid_t c) {
  timespec ts{};
  ::clock_gettime(c, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

const char* msg_name(std::uint8_t kind) {
  switch (kind) {
    case 0:
      return "MANUAL_CONTROL";
    case 1:
      return "HEARTBEAT";
    default:
      return "COMMAND_LONG";
  }
}

const char* rx_name(std::uint32_t id) {
  switch (id) {
    case MAVLINK_MSG_ID_HEARTBEAT:
      return "HEARTBEAT";
    case MAVLINK_MSG_ID_COMMAND_ACK:
      return "COMMAND_ACK";
    case MAVLINK_MSG_ID_STATUSTEXT:
      return "STATUSTEXT";
    case MAVLINK_MSG_ID_NAMED_VALUE_FLOAT:
      return "NAMED_VALUE_FLOAT";
    default:
      return "?";
  }
}

/// CSV field: quoted, inner quotes doubled.
std::string quoted(const char* s) {
  std::string out = "\"";
  for (; *s != '\0'; ++s) {
    if (*s == '"') out += '"';
    out += *s;
  }
  return out + "\"";
}

}  // namespace

std::size_t PilotEncoder::encode(const PilotDatagram& d, std::uint8_t* buf, std::size_t cap) {
  switch (d.kind) {
    case PilotDatagram::kManualControl:
      return manual_control(d.in, buf, cap);
    case PilotDatagram::kHeartbeat:
      return heartbeat(buf, cap);
    case PilotDatagram::kCommandLong:
      return command_long(d.command, d.param1, d.param2, buf, cap);
  }
  return 0;
}

std::size_t PilotEncoder::finish(void* m, std::uint8_t* buf, std::size_t cap) {
  auto* msg = static_cast<mavlink_message_t*>(m);
  if (cap < MAVLINK_MAX_PACKET_LEN) return 0;
  return mavlink_msg_to_send_buffer(buf, msg);
}

std::size_t PilotEncoder::manual_control(const PilotInput& in, std::uint8_t* buf, std::size_t cap) {
  mavlink_status_t st{};
  st.current_tx_seq = seq_;
  mavlink_message_t msg{};
  mavlink_msg_manual_control_pack_status(ids_.gcs_sysid, ids_.gcs_compid, &st, &msg, ids_.target_sysid, in.x, in.y,
                                         in.z, in.r, static_cast<std::uint16_t>(in.buttons & 0xFFFFU),
                                         static_cast<std::uint16_t>(in.buttons >> 16), 0, 0, 0, 0, 0, 0, 0, 0, 0);
  seq_ = st.current_tx_seq;
  return finish(&msg, buf, cap);
}

std::size_t PilotEncoder::heartbeat(std::uint8_t* buf, std::size_t cap) {
  mavlink_status_t st{};
  st.current_tx_seq = seq_;
  mavlink_message_t msg{};
  mavlink_msg_heartbeat_pack_status(ids_.gcs_sysid, ids_.gcs_compid, &st, &msg, MAV_TYPE_GCS, MAV_AUTOPILOT_INVALID,
                                    MAV_MODE_MANUAL_ARMED, 0, MAV_STATE_ACTIVE);
  seq_ = st.current_tx_seq;
  return finish(&msg, buf, cap);
}

std::size_t PilotEncoder::command_long(std::uint16_t command, float param1, float param2, std::uint8_t* buf,
                                       std::size_t cap) {
  mavlink_status_t st{};
  st.current_tx_seq = seq_;
  mavlink_message_t msg{};
  mavlink_msg_command_long_pack_status(ids_.gcs_sysid, ids_.gcs_compid, &st, &msg, ids_.target_sysid,
                                       ids_.target_compid, command, 0, param1, param2, 0.0F, 0.0F, 0.0F, 0.0F, 0.0F);
  seq_ = st.current_tx_seq;
  return finish(&msg, buf, cap);
}

std::string parse_udp_endpoint(const std::string& text, sockaddr_in& out) {
  return parse_ipv4_endpoint(text, "HOST:PORT", SOCK_DGRAM, 1, out);
}

Pilot::Pilot(const PilotSpec& spec, sockaddr_in dest, std::string dest_text)
    : spec_(spec), dest_(dest), dest_text_(std::move(dest_text)), sched_(spec) {}

Pilot::~Pilot() {
  if (fd_ >= 0) ::close(fd_);
}

std::string Pilot::open(double max_run_s) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return std::string("UDP socket: ") + std::strerror(errno);
  const auto ticks = static_cast<std::size_t>(std::max(1.0, max_run_s) * 25.0) + 64;
  tx_.reserve(ticks + ticks / PilotSchedule::kTicksPerHeartbeat + 2 * spec_.rows.size() + 16);
  rx_.reserve(ticks * 2);  // heartbeats 1 Hz, NAMED_VALUE_FLOAT a few names at 2 Hz, acks, texts
  rx_counts_.reserve(64);
  real_offset_ = clock_ns(CLOCK_REALTIME) - clock_ns(CLOCK_MONOTONIC);
  mavlink_reset_channel_status(kRxChannel);
  return {};
}

void Pilot::send(const PilotDatagram& d, std::int64_t now, double t) {
  std::uint8_t buf[MAVLINK_MAX_PACKET_LEN];
  const std::size_t n = enc_.encode(d, buf, sizeof buf);
  if (n == 0) return;
  switch (d.kind) {
    case PilotDatagram::kManualControl:
      ++n_sticks_;
      break;
    case PilotDatagram::kHeartbeat:
      ++n_heartbeats_;
      break;
    case PilotDatagram::kCommandLong:
      ++n_commands_;
      if (d.command == 176) {
        std::printf("rov_sim hil: pilot: t=%.3f sent DO_SET_MODE %s (%u)\n", t, d.row->mode_name.c_str(),
                    static_cast<unsigned>(d.row->mode));
      } else {
        std::printf("rov_sim hil: pilot: t=%.3f sent COMPONENT_ARM_DISARM %s\n", t, d.param1 > 0.5F ? "arm" : "disarm");
      }
      std::fflush(stdout);
      break;
  }
  const ssize_t s = ::sendto(fd_, buf, n, MSG_NOSIGNAL, reinterpret_cast<const sockaddr*>(&dest_), sizeof dest_);
  if (s != static_cast<ssize_t>(n)) {
    ++send_errors_;  // ECONNREFUSED while nobody listens yet, ENOBUFS: a real GCS drops it too
    return;
  }
  if (tx_.size() < tx_.capacity())
    tx_.push_back(TxRow{now, t < 0.0 ? std::nan("") : t, d, static_cast<std::uint16_t>(n)});
}

void Pilot::receive(std::int64_t now, double t) {
  std::uint8_t buf[2048];
  for (;;) {
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n <= 0) return;  // EAGAIN (or ECONNREFUSED from an earlier send: nothing to read)
    ++rx_datagrams_;
    for (ssize_t i = 0; i < n; ++i) {
      mavlink_message_t msg{};
      mavlink_status_t st{};
      if (mavlink_parse_char(kRxChannel, buf[i], &msg, &st) != MAVLINK_FRAMING_OK) continue;
      ++rx_messages_;
      const std::uint32_t id = msg.msgid;
      auto it = std::find_if(rx_counts_.begin(), rx_counts_.end(), [id](const auto& e) { return e.first == id; });
      if (it != rx_counts_.end()) {
        ++it->second;
      } else if (rx_counts_.size() < rx_counts_.capacity()) {
        rx_counts_.emplace_back(id, 1);
      }
      if (msg.sysid != enc_.ids().target_sysid) {
        ++rx_other_sysid_;
        continue;
      }
      RxRow row{now, t, msg.sysid, msg.compid, id, 0.0, 0.0, 0.0, {}};
      switch (msg.msgid) {
        case MAVLINK_MSG_ID_HEARTBEAT: {
          mavlink_heartbeat_t hb;
          mavlink_msg_heartbeat_decode(&msg, &hb);
          row.a = hb.base_mode;
          row.b = hb.custom_mode;
          row.c = hb.system_status;
          const bool armed = (hb.base_mode & MAV_MODE_FLAG_SAFETY_ARMED) != 0;
          if (hb.base_mode != last_base_mode_ || hb.custom_mode != last_custom_mode_) {
            std::printf("rov_sim hil: pilot: t=%.3f vehicle HEARTBEAT mode %u %s (base_mode %u)\n", t,
                        static_cast<unsigned>(hb.custom_mode), armed ? "armed" : "disarmed",
                        static_cast<unsigned>(hb.base_mode));
            std::fflush(stdout);
          }
          last_base_mode_ = hb.base_mode;
          last_custom_mode_ = hb.custom_mode;
          break;
        }
        case MAVLINK_MSG_ID_COMMAND_ACK: {
          mavlink_command_ack_t ack;
          mavlink_msg_command_ack_decode(&msg, &ack);
          row.a = ack.command;
          row.b = ack.result;
          std::printf("rov_sim hil: pilot: t=%.3f COMMAND_ACK command %u result %u\n", t,
                      static_cast<unsigned>(ack.command), static_cast<unsigned>(ack.result));
          std::fflush(stdout);
          break;
        }
        case MAVLINK_MSG_ID_STATUSTEXT: {
          mavlink_statustext_t s;
          mavlink_msg_statustext_decode(&msg, &s);
          row.a = s.severity;
          std::memcpy(row.text, s.text, 50);
          row.text[50] = '\0';
          for (char& ch : row.text)
            if (ch != '\0' && (ch < 32 || ch > 126)) ch = '?';
          std::printf("rov_sim hil: pilot: t=%.3f STATUSTEXT severity %u \"%s\"\n", t,
                      static_cast<unsigned>(s.severity), row.text);
          std::fflush(stdout);
          break;
        }
        case MAVLINK_MSG_ID_NAMED_VALUE_FLOAT: {
          mavlink_named_value_float_t v;
          mavlink_msg_named_value_float_decode(&msg, &v);
          row.a = v.value;
          std::memcpy(row.text, v.name, 10);
          row.text[10] = '\0';
          for (char& ch : row.text)
            if (ch != '\0' && (ch < 32 || ch > 126)) ch = '?';
          break;
        }
        default:
          continue;
      }
      if (rx_.size() < rx_.capacity()) {
        rx_.push_back(row);
      } else {
        ++rx_log_full_;
      }
    }
  }
}

void Pilot::run(std::int64_t start_ns, const std::function<std::int64_t()>& t0_ns) {
  std::int64_t tick = 0;
  std::int64_t next = start_ns;
  PilotDatagram out[PilotSchedule::kMaxPerTick];
  while (!stop_.load()) {
    // Sleep in poll() (taking the vehicle's replies) until the next tick.
    for (;;) {
      const std::int64_t now = clock_ns(CLOCK_MONOTONIC);
      if (now >= next || stop_.load()) break;
      pollfd pfd{fd_, POLLIN, 0};
      const int ms = static_cast<int>((next - now + 999'999) / 1'000'000);
      if (::poll(&pfd, 1, std::min(ms, 50)) > 0 && (pfd.revents & POLLIN) != 0) {
        const std::int64_t z = t0_ns();
        const std::int64_t t_rx = clock_ns(CLOCK_MONOTONIC);
        receive(t_rx, z == 0 ? std::nan("") : static_cast<double>(t_rx - z) * 1e-9);
      }
    }
    if (stop_.load()) break;
    const std::int64_t now = clock_ns(CLOCK_MONOTONIC);
    const std::int64_t z = t0_ns();
    const double t = z == 0 ? -1.0 : static_cast<double>(now - z) * 1e-9;
    const std::size_t n = sched_.tick(tick, t, out, PilotSchedule::kMaxPerTick);
    for (std::size_t i = 0; i < n; ++i) send(out[i], now, t);
    ++tick;
    next += kTickNs;
    const std::int64_t late = clock_ns(CLOCK_MONOTONIC);
    if (next <= late) {  // late by a whole tick: skip, never bunch
      const std::int64_t behind = (late - next) / kTickNs + 1;
      next += behind * kTickNs;
      tick += behind;
    }
  }
}

std::string Pilot::summary() const {
  const mavlink_status_t* st = mavlink_get_channel_status(kRxChannel);
  std::string counts;
  for (const auto& [id, n] : rx_counts_) {
    char b[48];
    std::snprintf(b, sizeof b, "%s%u:%llu", counts.empty() ? "" : ",", static_cast<unsigned>(id),
                  static_cast<unsigned long long>(n));
    counts += b;
  }
  char line[512];
  std::snprintf(line, sizeof line,
                "rov_sim hil: pilot to %s: %llu MANUAL_CONTROL, %llu HEARTBEAT, %llu COMMAND_LONG sent (%llu send "
                "errors); received %llu datagrams, %llu messages (%llu from other systems, %u dropped by the "
                "parser), by msgid %s",
                dest_text_.c_str(), static_cast<unsigned long long>(n_sticks_),
                static_cast<unsigned long long>(n_heartbeats_), static_cast<unsigned long long>(n_commands_),
                static_cast<unsigned long long>(send_errors_), static_cast<unsigned long long>(rx_datagrams_),
                static_cast<unsigned long long>(rx_messages_), static_cast<unsigned long long>(rx_other_sysid_),
                static_cast<unsigned>(st->packet_rx_drop_count), counts.empty() ? "-" : counts.c_str());
  return line;
}

std::string Pilot::write_logs(const std::string& base) const {
  {
    AtomicFile f(base + "_pilot.csv");
    if (!f.ok()) return f.error();
    CsvWriter out(f.get());
    out.text("mono_ns,real_ns,t,msg,x,y,z,r,buttons,command,param1,param2,len").end_row();
    for (const auto& w : tx_) {
      out.num(w.mono_ns).num(w.mono_ns + real_offset_).num(w.t).field(msg_name(w.d.kind));
      out.num(w.d.in.x).num(w.d.in.y).num(w.d.in.z).num(w.d.in.r).num(w.d.in.buttons).num(w.d.command);
      out.num(w.d.param1).num(w.d.param2).num(w.len).end_row();
    }
    (void)out.flush();  // a short write stays in ferror(), which commit() reports
    if (auto e = f.commit(); !e.empty()) return e;
  }
  AtomicFile f(base + "_pilot_rx.csv");
  if (!f.ok()) return f.error();
  CsvWriter out(f.get());
  out.text("mono_ns,real_ns,t,sysid,compid,msg,a,b,c,text").end_row();
  for (const auto& w : rx_) {
    out.num(w.mono_ns).num(w.mono_ns + real_offset_).num(w.t).num(w.sysid).num(w.compid).field(rx_name(w.msgid));
    out.num(w.a).num(w.b).num(w.c).field(quoted(w.text)).end_row();
  }
  (void)out.flush();  // a short write stays in ferror(), which commit() reports
  return f.commit();
}

}  // namespace rov::sim::hil
