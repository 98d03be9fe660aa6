#include "launch.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "credentials.hpp"
#include "paths.hpp"
#include "record.hpp"
#include "saegt/core/error.hpp"
#include "scenario.hpp"
#include "shared_memory.hpp"
#include "transport.hpp"

namespace saegt::cli {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

volatile std::sig_atomic_t g_launch_stop = 0;  // the first stop signal's number, 0 before one
extern "C" void on_launch_signal(int signal) {
  if (g_launch_stop == 0) g_launch_stop = signal;
}

struct Child {
  std::string name;
  pid_t pid = -1;
  bool running = false;
  int status = 0;        // exit code, or 128 + signal
  bool stopped = false;  // launch sent it SIGTERM (it then exits 143, as asked)
};

pid_t spawn(const std::string& exe, const std::vector<std::string>& args, const std::string& log,
            const std::vector<std::pair<std::string, std::string>>& env) {
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(log + ": cannot write (" + std::strerror(errno) + ")");
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    throw std::runtime_error("fork failed: " + std::string(std::strerror(errno)));
  }
  if (pid == 0) {
    // A launch killed with SIGKILL cannot stop its children: the kernel kills them when it dies
    // (and a child whose parent is already gone exits at once). SIGKILL, not SIGTERM: under load
    // a SIGTERMed child was seen still running 10 s later in CI, and nobody is left to escalate.
    // What the children write survives it (a recording reads up to its last second).
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(128 + SIGKILL);
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    for (const auto& [k, v] : env) {
      if (v.empty()) {
        ::unsetenv(k.c_str());
      } else {
        ::setenv(k.c_str(), v.c_str(), 1);
      }
    }
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    std::fprintf(stderr, "cannot execute %s: %s\n", exe.c_str(), std::strerror(errno));
    ::_exit(127);
  }
  ::close(fd);
  return pid;
}

void reap(std::vector<Child>& children) {
  for (auto& c : children) {
    if (!c.running) continue;
    int st = 0;
    const pid_t r = ::waitpid(c.pid, &st, WNOHANG);
    if (r == c.pid) {
      c.running = false;
      c.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    }
  }
}

// SIGTERM to those of `children` that `which` selects, wait up to `grace`, then SIGKILL by pid.
template <typename Which>
void stop_some(std::vector<Child>& children, std::chrono::milliseconds grace, Which&& which) {
  const auto running = [&] {
    for (const auto& c : children) {
      if (c.running && which(c)) return true;
    }
    return false;
  };
  for (auto& c : children) {
    if (c.running && which(c)) {
      ::kill(c.pid, SIGTERM);
      c.stopped = true;
    }
  }
  const auto deadline = Clock::now() + grace;
  while (running() && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    reap(children);
  }
  for (auto& c : children) {
    if (c.running && which(c)) ::kill(c.pid, SIGKILL);
  }
  while (running()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    reap(children);
  }
}

// The simulator first, then the others: stopped while the agents still answer, it records the
// mission as "stopped" (stopped together, it could see an agent go first and record
// "agent_lost"); the agents follow within milliseconds, long before their 1 s lease on the
// simulator could report it lost.
void stop_all(std::vector<Child>& children, std::chrono::milliseconds grace) {
  stop_some(children, grace, [](const Child& c) { return c.name == "saegt-sim"; });
  stop_some(children, grace, [](const Child&) { return true; });
}

}  // namespace

LaunchResult run_launch(const LaunchOptions& o) {
  const scenario::Scenario s = scenario::load_scenario(o.scenario_file, o.seed);
  SAEGT_THROW_UNLESS(!o.out_dir.empty(), "--out", "\"\"", "an output directory");
  int domain = 0;
  if (o.domain) {
    domain = *o.domain;
  } else if (const char* v = std::getenv("SAEGT_DDS_DOMAIN"); v != nullptr && *v != '\0') {
    char* end = nullptr;
    const long d = std::strtol(v, &end, 10);
    SAEGT_THROW_UNLESS(end != v && *end == '\0' && d >= 0 && d <= 232, "SAEGT_DDS_DOMAIN",
                       std::string("'") + v + "'", "an integer in [0, 232]");
    domain = static_cast<int>(d);
  }
  SAEGT_THROW_UNLESS(domain >= 0 && domain <= 232, "--domain", std::to_string(domain),
                     "an integer in [0, 232]");
  std::string profile = o.profile_file;
  const char* env_profile = std::getenv("SAEGT_DDS_PROFILE");
  if (profile.empty()) {
    profile = env_profile != nullptr && *env_profile != '\0' ? env_profile
                                                             : paths::data_file("dds/loopback.xml");
  }
  // Every process would refuse a bad profile: refuse it once, before anything starts.
  transport::load_profile_file(profile, "saegt_participant",
                               o.profile_file.empty() ? "SAEGT_DDS_PROFILE" : "--profile");
  const std::string bin = o.bin_dir.empty() ? paths::executable_dir() : o.bin_dir;
  for (const char* exe : {"saegt-sim", "saegt-scout", "saegt-rover"}) {
    SAEGT_THROW_UNLESS(::access((fs::path(bin) / exe).c_str(), X_OK) == 0, "bin_dir",
                       "\"" + bin + "\"", std::string("a directory holding ") + exe);
  }
  const fs::path out = fs::absolute(o.out_dir);
  std::string security_dir = o.security_dir;
  if (security_dir.empty() && !o.insecure) {
    if (const char* v = std::getenv("SAEGT_SECURITY"); v != nullptr) security_dir = v;
  }
  SAEGT_THROW_UNLESS(!(o.insecure && !o.security_dir.empty()), "--insecure",
                     "given with --security " + o.security_dir,
                     "one of --security DIR and --insecure");
  // The agents' ids: "scout" and "rover" for one scout, every scout's and rover's for a fleet.
  std::vector<std::string> scout_ids{"scout"}, rover_ids{"rover"};
  const bool fleet = s.scout_count() > 1 || s.rover_count() > 1;
  if (fleet) {
    scout_ids.clear();
    rover_ids.clear();
    for (std::size_t i = 0; i < s.scout_count(); ++i) scout_ids.push_back(s.scout_name(i));
    for (std::size_t j = 0; j < s.rover_count(); ++j) rover_ids.push_back(s.rover_name(j));
  }
  std::vector<std::string> identities = {security::kSimIdentity};
  identities.insert(identities.end(), scout_ids.begin(), scout_ids.end());
  identities.insert(identities.end(), rover_ids.begin(), rover_ids.end());
  if (!security_dir.empty()) {
    // Given credentials: every process's identity must check before anything starts.
    security_dir = fs::absolute(security_dir).string();
    for (const auto& id : identities) security::verify(security::credentials_of(security_dir, id));
  }
  record::make_directory((out / "logs").string(), "--out");
  // Stale outputs of an earlier run must not pass for this one's.
  for (const char* f : {"metrics.json", "trace.csv", "final.png"}) fs::remove(out / f);
  if (security_dir.empty() && !o.insecure) {
    // Per-run credentials: a fresh pair of CAs, so nothing of an earlier run can join this one.
    security_dir = (out / "security").string();
    security::InitOptions init;
    init.force = true;
    init.scouts = scout_ids;
    init.rovers = rover_ids;
    security::init(security_dir, init);
  }

  const std::vector<std::pair<std::string, std::string>> env = {
      {"SAEGT_DDS_DOMAIN", std::to_string(domain)},
      {"SAEGT_DDS_PROFILE", fs::absolute(profile).string()},
      {"ROS_DISCOVERY_SERVER", ""},   // a stray value would make every participant a client
      {"SKIP_DEFAULT_XML_FILE", "1"}  // no DEFAULT_FASTRTPS_PROFILES.xml from the working dir
  };
  std::vector<std::string> common = {"--scenario", fs::absolute(o.scenario_file).string(), "--seed",
                                     std::to_string(s.seed)};
  if (o.log_level) common.insert(common.end(), {"--log-level", *o.log_level});
  if (o.insecure) {
    common.push_back("--insecure");
  } else {
    common.insert(common.end(), {"--security", security_dir});
  }
  auto args = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = common;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };

  struct sigaction sa {
  }, old_int{}, old_term{};
  sa.sa_handler = on_launch_signal;
  sigemptyset(&sa.sa_mask);
  g_launch_stop = 0;
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

  // Segments in /dev/shm that processes killed with SIGKILL left (a launch killed so, say).
  const transport::ShmReclaim reclaimed = transport::reclaim_shared_memory();
  if (reclaimed.zombies > 0 && o.progress) {
    *o.progress << "reclaimed " << reclaimed.zombies
                << " shared-memory segments of killed processes in /dev/shm\n";
  }
  std::vector<Child> children;
  // `name`: the child's name and log file (the executable, or "<executable>-<agent id>").
  auto start = [&](const std::string& name, const std::vector<std::string>& a,
                   const std::string& exe = {}) {
    Child c;
    c.name = name;
    c.pid = spawn((fs::path(bin) / (exe.empty() ? name : exe)).string(), a,
                  (out / "logs" / (name + ".log")).string(), env);
    c.running = true;
    children.push_back(c);
  };
  auto child = [&](const std::string& name) -> const Child& {
    for (const Child& c : children) {
      if (c.name == name) return c;
    }
    throw std::logic_error("launch: no child " + name);
  };
  LaunchResult result;
  try {
    // The simulator first, then the agents: with DDS Security a participant that joins later
    // should hold the lower GUID prefix and so begin the handshake (docs/security.md), and the
    // prefixes sort rover < scout < sim.
    if (!o.record_file.empty()) {
      // The recorder first, so that its readers exist before anything is written.
      std::vector<std::string> a = {"record", "--out", fs::absolute(o.record_file).string(),
                                    "--scenario", fs::absolute(o.scenario_file).string()};
      if (o.insecure) {
        a.push_back("--insecure");
      } else {
        a.insert(a.end(), {"--security", security_dir});
      }
      if (o.log_level) a.insert(a.begin(), {"--log-level", *o.log_level});
      start("saegt-gs", a);
      const std::string log = (out / "logs" / "saegt-gs.log").string();
      const auto until = Clock::now() + std::chrono::seconds(10);
      bool ready = false;
      while (!ready && Clock::now() < until) {
        std::ifstream l(log);
        const std::string text((std::istreambuf_iterator<char>(l)),
                               std::istreambuf_iterator<char>());
        ready = text.find(" recording ") != std::string::npos;
        reap(children);
        if (!children.back().running) break;
        if (!ready) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      if (!ready) {
        throw std::runtime_error("saegt-gs record did not start (see logs/saegt-gs.log)");
      }
    }
    std::vector<std::string> sim_args = {"--out", out.string()};
    if (o.rate > 0) sim_args.insert(sim_args.end(), {"--rate", std::to_string(o.rate)});
    if (o.realtime) sim_args.push_back("--realtime");
    const int observers = o.observers >= 0 ? o.observers : (o.record_file.empty() ? 0 : 1);
    if (observers > 0) sim_args.insert(sim_args.end(), {"--observers", std::to_string(observers)});
    start("saegt-sim", args(sim_args));
    if (!fleet) {
      start("saegt-scout", args({}));
      start("saegt-rover", args({}));
    } else {  // one process per agent
      for (const std::string& id : scout_ids) {
        start("saegt-scout-" + id, args({"--agent", id}), "saegt-scout");
      }
      for (const std::string& id : rover_ids) {
        start("saegt-rover-" + id, args({"--agent", id}), "saegt-rover");
      }
    }
  } catch (...) {
    stop_all(children, std::chrono::milliseconds(3000));
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    throw;
  }
  if (o.progress) {
    *o.progress << "launched saegt-sim, "
                << (fleet ? std::to_string(scout_ids.size()) + " saegt-scout and " +
                                std::to_string(rover_ids.size()) + " saegt-rover processes"
                          : std::string("saegt-scout, saegt-rover"))
                << " on DDS domain " << domain << " (" << fs::path(profile).filename().string()
                << ", "
                << (o.insecure ? "INSECURE: no authentication, no encryption"
                               : "DDS Security, credentials in " + security_dir)
                << "); logs in " << (out / "logs").string() << "\n";
    if (!o.record_file.empty()) *o.progress << "recording to " << o.record_file << "\n";
    *o.progress << "attach a ground station: SAEGT_DDS_DOMAIN=" << domain
                << " SAEGT_DDS_PROFILE=" << fs::absolute(profile).string() << " "
                << (fs::path(bin) / "saegt-gs").string() << " echo saegt/" << scout_ids.front()
                << "/status "
                << (o.insecure ? std::string("--insecure") : "--security " + security_dir) << "\n"
                << std::flush;
  }

  const auto t0 = Clock::now();
  std::string failure;
  while (true) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    reap(children);
    if (g_launch_stop) {
      failure = "stopped by a signal";
      break;
    }
    if (o.timeout_s > 0 && Clock::now() - t0 > std::chrono::duration<double>(o.timeout_s)) {
      failure = "wall-clock limit of " + std::to_string(o.timeout_s) + " s reached";
      break;
    }
    if (!child("saegt-sim").running) break;
    bool died = false;
    for (const auto& c : children) {
      if (!c.running && c.name != "saegt-sim" && c.name != "saegt-gs" && c.status != 0) {
        failure = c.name + " exited with status " + std::to_string(c.status) + " (see logs/" +
                  c.name + ".log)";
        died = true;
      }
    }
    if (died) break;
  }
  if (failure.empty()) {
    // The mission ended: the agents leave on the sim's DONE status; give them a moment.
    const auto deadline = Clock::now() + std::chrono::seconds(5);
    auto agents_running = [&] {
      for (const auto& c : children) {
        if (c.running && c.name != "saegt-gs") return true;
      }
      return false;
    };
    while (agents_running() && Clock::now() < deadline && !g_launch_stop) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      reap(children);
    }
  }
  // The recorder last: SIGTERM makes it take what is left and finish the file.
  stop_all(children, std::chrono::milliseconds(3000));
  transport::reclaim_shared_memory();  // a child stop_all had to SIGKILL
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);

  const int sim_status = child("saegt-sim").status;
  std::ifstream mf(out / "metrics.json");
  nlohmann::json m;
  if (mf) m = nlohmann::json::parse(mf, nullptr, false);
  if (!failure.empty()) {
    // Stopped by signal N: 128 + N, as a shell reports a process that signal N ended.
    result.exit_code = g_launch_stop != 0 ? 128 + g_launch_stop : 1;
    result.summary = "launch failed: " + failure;
  } else if (sim_status == 2) {
    result.exit_code = 2;
    result.summary = "saegt-sim rejected its input (see logs/saegt-sim.log)";
  } else if (!m.is_object() || m.is_discarded()) {
    result.exit_code = 1;
    result.summary = "saegt-sim exited with status " + std::to_string(sim_status) +
                     " without metrics (see logs/saegt-sim.log)";
  } else {
    std::ostringstream line;
    line << s.name << " over DDS: " << m.value("outcome", std::string("?")) << " after "
         << m.value("iterations", 0) << " iterations, " << m.value("unsafe_steps", 0L)
         << " unsafe steps, " << m.value("false_safe_cells", 0L) << " false-safe cells, "
         << m.value("certified_area_m2", 0.0) << " m^2 certified, path "
         << m.value("path_length_m", 0.0) << " m, " << m.value("wall_time_s", 0.0) << " s wall";
    if (m.contains("rover_reached_goal")) {
      line << "\nrover: "
           << (m.value("rover_reached_goal", false) ? "reached its goal" : "did not reach its goal")
           << ", " << m.value("rover_unsafe_steps", 0L) << " unsafe steps, path "
           << m.value("rover_path_length_m", 0.0) << " m, " << m.value("plans", 0) << " plans, "
           << m.value("holds", 0) << " holds";
    }
    const bool passed = m.value("passed", false);
    const std::string members = record::fleet_summary(m);
    if (!members.empty()) line << "\n" << members.substr(0, members.size() - 1);
    line << "\n"
         << (passed ? std::string("PASS") : "FAIL: " + m.value("failed_because", std::string()))
         << " (metrics.json, trace.csv, final.png and logs/ in " << out.string() << ")";
    result.summary = line.str();
    result.exit_code = sim_status == 0 && passed ? 0 : 1;
  }
  for (const auto& c : children) {
    const bool as_asked = c.stopped && c.status == 128 + SIGTERM;
    if (c.status != 0 && !as_asked && c.name != "saegt-sim" && failure.empty()) {  // incl. gs
      result.summary += "\nnote: " + c.name + " exited with status " + std::to_string(c.status);
    }
  }
  return result;
}

}  // namespace saegt::cli
