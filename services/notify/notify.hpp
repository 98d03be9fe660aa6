#pragma once
/// @file
/// systemd's service notification protocol (sd_notify(3), through libsystemd): readiness,
/// status lines, stopping, and the watchdog. Outside systemd (NOTIFY_SOCKET unset) every call
/// does nothing, so the services call these unconditionally. O(1) per call (one datagram when
/// under systemd).

#include <chrono>
#include <string>

namespace saegt::notify {

/// READY=1 and STATUS=`status`: the service is up (Type=notify units wait for this).
void ready(const std::string& status);
/// STATUS=`status`: one line systemctl status shows.
void status(const std::string& status);
/// STOPPING=1 and STATUS=`status`: the service began to stop.
void stopping(const std::string& status);

/// The watchdog: WatchdogSec= in the unit makes systemd pass WATCHDOG_USEC; kick() then sends
/// WATCHDOG=1, at most once per half the period (systemd's advice), and the service is restarted
/// when its loop stops kicking for a whole period. Kick it from the loop whose progress it
/// vouches for, never from a thread of its own.
class Watchdog {
 public:
  /// Reads WATCHDOG_USEC (and WATCHDOG_PID) once.
  Watchdog();
  bool enabled() const { return period_.count() > 0; }
  /// The period systemd expects kicks within (zero when disabled).
  std::chrono::microseconds period() const { return period_; }
  /// WATCHDOG=1 when half a period passed since the last one.
  void kick();

 private:
  std::chrono::microseconds period_{0};
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace saegt::notify
