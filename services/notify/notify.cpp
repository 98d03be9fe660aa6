#include "notify.hpp"

#include <systemd/sd-daemon.h>

namespace saegt::notify {

void ready(const std::string& status) {
  sd_notifyf(0, "READY=1\nSTATUS=%s", status.c_str());
}

void status(const std::string& status) {
  sd_notifyf(0, "STATUS=%s", status.c_str());
}

void stopping(const std::string& status) {
  sd_notifyf(0, "STOPPING=1\nSTATUS=%s", status.c_str());
}

Watchdog::Watchdog() {
  uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) period_ = std::chrono::microseconds(usec);
}

void Watchdog::kick() {
  if (!enabled()) return;
  const auto now = std::chrono::steady_clock::now();
  if (last_ != std::chrono::steady_clock::time_point{} && now - last_ < period_ / 2) return;
  last_ = now;
  sd_notify(0, "WATCHDOG=1");
}

}  // namespace saegt::notify
