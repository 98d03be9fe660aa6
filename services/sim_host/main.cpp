// saegt-sim: hosts the World (terrain, agents, sensor) over DDS and records the mission.
//
// It runs the one mission harness (services/harness) with DDS endpoints (dds_agents.hpp) instead
// of in-process agents, so a DDS mission makes the same decisions as `saegt mission` for a seed.
// Lockstep (default): tick k publishes the scout's AgentState (seq k) and the readings taken at
// that position, waits for its VelocityCommand with seq k (and for the certificate it names, which
// it trusts only once mission::CertificateAcceptor accepted it), then does the same with the rover
// (its tick names the scout's certificate in force), and applies both for one control period.
// Real-time mode (--realtime) steps every control period of wall time with the latest command.
// At the end it writes metrics.json, trace.csv and final.png like `saegt mission`, publishes its
// DONE status and exits 0 (passed), 1 (failed, including a mission that left its certificate or
// lost an agent) or 2 (bad input).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include "dds_agents.hpp"
#include "exit_codes.hpp"
#include "fatal_signal.hpp"
#include "harness.hpp"
#include "log_option.hpp"
#include "notify.hpp"
#include "parse.hpp"
#include "protocol.hpp"
#include "saegt/core/error.hpp"
#include "saegt/mission/scout_agent.hpp"
#include "scenario.hpp"
#include "security_option.hpp"
#include "service.hpp"
#include "setup.hpp"
#include "topics.hpp"
#include "version.hpp"

namespace {

using namespace saegt;
using transport::Role;
namespace topics = transport::topics;
namespace fs = std::filesystem;

struct Options {
  std::string scenario_file, out_dir, agent = "scout";
  std::optional<std::uint64_t> seed;
  double agent_timeout_s = 30.0;
  bool realtime = false;
  double rate = 0.0;  // lockstep pacing, sim seconds per wall second (0: as fast as possible)
  int observers = 0;  // readers besides the agent to wait for on each state topic
};

msg::MissionGoal goal_message(const scenario::Scenario& s, std::size_t scout,
                              const std::string& agent, const std::string& mission_id) {
  const mission::ScoutParams& p = s.scout_params(scout);
  msg::MissionGoal g;
  g.agent_id(agent);
  g.header(transport::make_header(mission_id, 1 + scout, 0));
  g.has_goal(p.explorer.goal.has_value());
  if (p.explorer.goal) {
    msg::Point2 q;
    q.x(p.explorer.goal->x);
    q.y(p.explorer.goal->y);
    g.goal(q);
  }
  g.tolerance_m(p.goal_tolerance);
  return g;
}

int run(const scenario::Scenario& s, const Options& o,
        const std::optional<security::Credentials>& security) {
  const std::string mission_id = scenario::mission_id(s);
  transport::Participant participant(transport::Node::options("saegt-sim", security));
  transport::Writer<msg::MissionGoal> goal_out(participant, topics::kGoal, Role::kCertificate);
  transport::Writer<msg::MissionStatus> status_out(participant, topics::status("sim"),
                                                   Role::kStream);
  transport::EventPublisher events(participant, "sim", mission_id);

  harness::HarnessOptions ho;
  ho.out_dir = o.out_dir;
  ho.picture_label = "final over DDS";
  harness::MissionHarness h(s, ho);
  sim_host::Link link{s, mission_id, participant, events};
  link.agent_timeout_s = o.agent_timeout_s;
  link.realtime = o.realtime;
  link.ack_first_state = o.observers > 0;
  link.world = &h.world();
  // One proxy per agent: the scouts, then the rovers (fleet order; a one-scout scenario's scout
  // answers to --agent, its rover to "rover").
  std::vector<std::unique_ptr<sim_host::DdsScout>> scouts;
  for (std::size_t i = 0; i < s.scout_count(); ++i) {
    scouts.push_back(std::make_unique<sim_host::DdsScout>(
        link, s.scout_count() == 1 ? o.agent : s.scout_name(i), i));
  }
  std::vector<std::unique_ptr<sim_host::DdsRover>> rovers;
  for (std::size_t j = 0; j < s.rover_count(); ++j) {
    rovers.push_back(
        std::make_unique<sim_host::DdsRover>(link, s.rover_name(j), s.scout_count() + j));
  }
  sim_host::DdsScout& scout = *scouts.front();
  if (o.observers > 0) {
    // Recorders and gateways started before the mission see it from its first tick: wait until
    // each agent's state topic has them as well as the agent.
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    auto ready = [&] {
      for (const auto& sc : scouts) {
        if (sc->state_readers() < 1 + o.observers) return false;
      }
      for (const auto& r : rovers) {
        if (r->state_readers() < 1 + o.observers) return false;
      }
      return true;
    };
    while (!ready() && std::chrono::steady_clock::now() < until && !transport::stop_requested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      link.watchdog.kick();
    }
    if (!ready()) {
      events.publish(
          msg::SEVERITY_WARN, msg::EVENT_STARTED,
          "started without all " + std::to_string(o.observers) + " observer(s) matched after 10 s",
          0);
    }
  }
  const auto wall0 = std::chrono::steady_clock::now();
  // The first completed tick (discovery, handshakes and the agents' first replies are before it).
  std::optional<std::chrono::steady_clock::time_point> first_tick;
  // Where the lockstep's wall time goes (metrics' lockstep_profile): each tick's wall time from
  // the end of the one before (pacing excluded), apart for the ticks that ran a time step.
  std::vector<double> tick_ms, time_step_tick_ms;
  std::optional<std::chrono::steady_clock::time_point> last_tick;
  bool time_step = false;
  h.on_time_step = [&](const harness::MissionHarness&) { time_step = true; };
  h.on_tick = [&](const harness::MissionHarness& hh) {
    const auto tick_end = std::chrono::steady_clock::now();
    if (!first_tick) first_tick = tick_end;
    if (last_tick) {
      (time_step ? time_step_tick_ms : tick_ms)
          .push_back(std::chrono::duration<double, std::milli>(tick_end - *last_tick).count());
    }
    time_step = false;
    for (const std::string& r : participant.take_security_refusals()) {
      events.publish(msg::SEVERITY_ERROR, msg::EVENT_SECURITY_DENIED, r, hh.world().now());
    }
    if (o.rate > 0.0) {
      // Paced lockstep: at most `rate` sim seconds per wall second.
      std::this_thread::sleep_until(
          wall0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                      std::chrono::duration<double>(hh.world().now_seconds() / o.rate)));
    }
    last_tick = std::chrono::steady_clock::now();
  };
  h.annotate = [&](nlohmann::json& m) {
    m["transport"] = "dds";
    m["lockstep"] = !o.realtime;
    m["ticks"] = h.ticks();
    // Lockstep wall time after the first tick, and the wait for the agents before it.
    const auto now = std::chrono::steady_clock::now();
    m["lockstep_wall_s"] = std::chrono::duration<double>(now - first_tick.value_or(now)).count();
    m["startup_wall_s"] = std::chrono::duration<double>(first_tick.value_or(now) - wall0).count();
    m["rejected_messages"] = link.rejected;
    double time_step_wall_ms = 0.0;
    for (double t : time_step_tick_ms) time_step_wall_ms += t;
    m["lockstep_profile"] = {
        {"ticks", tick_ms.size()},
        {"tick_ms_median", mission::quantile(tick_ms, 0.5)},
        {"tick_ms_p95", mission::quantile(tick_ms, 0.95)},
        {"time_step_ticks", time_step_tick_ms.size()},
        {"time_step_tick_ms_median", mission::quantile(time_step_tick_ms, 0.5)},
        {"time_step_tick_ms_p95", mission::quantile(time_step_tick_ms, 0.95)},
        {"time_step_wall_s", time_step_wall_ms / 1000.0}};
  };
  std::uint64_t status_seq = 0;
  auto publish_status = [&](msg::AgentMode state, const std::string& outcome) {
    msg::MissionStatus st;
    st.agent_id("sim");
    st.header(transport::make_header(mission_id, ++status_seq, h.world().now()));
    st.state(state);
    st.outcome(transport::outcome_from_string(outcome).value_or(msg::OUTCOME_RUNNING));
    st.x(h.world().state(0).position.x);
    st.y(h.world().state(0).position.y);
    st.iteration(scout.iteration());
    st.rejected_messages(link.rejected);
    status_out.write(st);
  };
  for (std::size_t i = 0; i < s.scout_count(); ++i) {
    goal_out.write(
        goal_message(s, i, s.scout_count() == 1 ? o.agent : s.scout_name(i), mission_id));
  }
  publish_status(msg::MODE_RUNNING, "running");
  notify::ready("simulating mission " + mission_id);
  std::vector<harness::ScoutEndpoint*> scout_eps;
  for (const auto& sc : scouts) scout_eps.push_back(sc.get());
  std::vector<harness::RoverEndpoint*> rover_eps;
  for (const auto& r : rovers) rover_eps.push_back(r.get());
  const record::MissionResult r = h.run(scout_eps, rover_eps);
  const std::string outcome = r.metrics.value("outcome", std::string());
  publish_status(msg::MODE_DONE, outcome);
  events.publish(
      msg::SEVERITY_INFO, msg::EVENT_MISSION_END,
      "mission ended (" + outcome + "), " + (r.passed ? "passed" : "failed: " + r.failed_because),
      h.world().now());
  std::cout << s.name << ": " << outcome << " after " << r.metrics.value("iterations", 0)
            << " iterations, " << r.metrics.value("unsafe_steps", 0L) << " unsafe steps, "
            << r.metrics.value("certified_area_m2", 0.0) << " m^2 certified\n"
            << (r.passed ? "PASS" : "FAIL: " + r.failed_because) << "\n";
  // Let late samples (DONE status) reach the others before the writers go away.
  status_out.wait_for_acknowledgments(std::chrono::milliseconds(1000));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  notify::stopping("mission ended (" + outcome + ")");
  if (h.end() == "agent_lost") return service_cli::exit_code::kFailed;
  if (h.end() == "stopped") return transport::exit_status(service_cli::exit_code::kFailed);
  return r.passed ? service_cli::exit_code::kOk : service_cli::exit_code::kFailed;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"saegt-sim: the shared simulator over DDS (lockstep by default)", "saegt-sim"};
  app.set_version_flag("--version", saegt::version::line("saegt-sim"));
  app.option_defaults()->always_capture_default();  // help shows every default
  app.footer(
      "Example:\n"
      "  saegt-sim --scenario /etc/saegt/scenario.yaml --out /var/lib/saegt/mission --security "
      "/etc/saegt/security\n"
      "Exit status: 0 passed, 1 criteria failed or an agent was lost, 2 bad input, 3 internal "
      "error,\n"
      "128+N stopped by signal N. Environment: SAEGT_LOG_LEVEL, SAEGT_DDS_DOMAIN, "
      "SAEGT_DDS_PROFILE,\n"
      "SAEGT_SECURITY. Under systemd: Type=notify and WatchdogSec= (sd_notify).");
  Options o;
  app.add_option("--scenario", o.scenario_file, "scenario YAML")->required();
  app.add_option("--seed", o.seed, "override the scenario's seed");
  app.add_option("--out", o.out_dir, "write metrics.json, trace.csv, final.png here");
  app.add_option("--agent-timeout", o.agent_timeout_s,
                 "seconds to wait for an agent's answer before ending the mission")
      ->check(CLI::PositiveNumber);
  app.add_option("--rate", o.rate,
                 "lockstep pacing: at most this many sim seconds per wall second (default 0: as "
                 "fast as the agents answer)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--observers", o.observers,
                 "before the first tick, wait (10 s at most) until this many readers besides the "
                 "agent match each agent's state topic (recorders started first; default 0)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--realtime", o.realtime,
               "step every control period of wall time instead of in lockstep");
  service_cli::SecurityOption security;
  security.add_to(app);
  service_cli::LogOption log_option;
  log_option.add_to(app);
  if (const auto code = service_cli::parse(app, argc, argv, "saegt-sim")) return *code;
  transport::install_stop_handlers();
  transport::install_fatal_signal_report("saegt-sim");
  return service_cli::guarded("saegt-sim", [&] {
    log_option.start("saegt-sim");
    const scenario::Scenario s = scenario::load_scenario(o.scenario_file, o.seed);
    const auto credentials = security.resolve(security::kSimIdentity);
    if (!o.out_dir.empty()) record::make_directory(o.out_dir, "--out");
    return run(s, o, credentials);
  });
}
