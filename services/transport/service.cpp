#include "service.hpp"

#include <chrono>
#include <csignal>

#include "log.hpp"
#include "protocol.hpp"
#include "topics.hpp"

namespace saegt::transport {

namespace {
volatile std::sig_atomic_t g_stop = 0;  // the first stop signal's number, 0 before one
extern "C" void on_stop_signal(int signal) {
  if (g_stop == 0) g_stop = signal;
}
}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

bool stop_requested() {
  return g_stop != 0;
}

int stop_signal() {
  return g_stop;
}

msg::MsgHeader make_header(const std::string& mission_id, std::uint64_t seq,
                           std::uint64_t sim_time_ns) {
  msg::MsgHeader h;
  h.mission_id(mission_id);
  h.frame_id(kFrameId);
  h.seq(seq);
  h.sim_time_ns(sim_time_ns);
  h.stamp_ns(monotonic_ns());
  h.stamp_utc_ns(static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                std::chrono::system_clock::now().time_since_epoch())
                                                .count()));
  return h;
}

EventPublisher::EventPublisher(Participant& participant, std::string agent, std::string mission_id)
    : writer_(participant, topics::events(agent), Role::kEvent),
      agent_(std::move(agent)),
      mission_id_(std::move(mission_id)) {}

std::uint64_t EventPublisher::publish(msg::Severity severity, msg::EventCode code,
                                      const std::string& text, std::uint64_t sim_time_ns) {
  const std::uint64_t n = ++counts_[code];
  msg::MissionEvent e;
  e.agent_id(agent_);
  e.header(make_header(mission_id_, ++seq_, sim_time_ns));
  e.severity(severity);
  e.code(code);
  e.text(text);
  e.count(n);
  writer_.write(e);
  const log::Level level = severity == msg::SEVERITY_ERROR  ? log::Level::kError
                           : severity == msg::SEVERITY_WARN ? log::Level::kWarn
                                                            : log::Level::kInfo;
  if (log::enabled(level)) {
    log::write(level, std::string("event ") + to_string(code) + " #" + std::to_string(n) + " (" +
                          agent_ + ", sim " + std::to_string(sim_time_ns / 1000000) +
                          " ms): " + text);
  }
  return n;
}

std::uint64_t EventPublisher::count(msg::EventCode code) const {
  const auto it = counts_.find(code);
  return it == counts_.end() ? 0 : it->second;
}

}  // namespace saegt::transport
