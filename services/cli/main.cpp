// The `saegt` tool set (installed as libexec/saegt/saegt; `saegt` itself, front.cpp, runs replay
// and hands it everything else). Thin: parses arguments, calls the library, maps errors to exit
// codes (service_cli/exit_codes.hpp: 0 success, 1 ran but failed, 2 bad command line or input,
// 3 internal error, 128 + N stopped by signal N).
#include <CLI/CLI.hpp>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include <unistd.h>

#include "bench_safety.hpp"
#include "credentials.hpp"
#include "json_input.hpp"
#include "launch.hpp"
#include "log_option.hpp"
#include "mission_run.hpp"
#include "parse.hpp"
#include "render_record.hpp"
#include "replay_command.hpp"
#include "saegt/core/error.hpp"
#include "scenario.hpp"
#include "version.hpp"

namespace {

// Parses "YYYY-MM-DDTHH:MM:SS" (UTC) for --not-before.
saegt::security::TimePoint parse_utc(const std::string& text) {
  std::tm tm{};
  std::istringstream in(text);
  in >> std::get_time(&tm, "%Y-%m-%dT%H:%M:%S");
  SAEGT_THROW_UNLESS(!in.fail() && in.peek() == std::char_traits<char>::eof(), "--not-before",
                     "'" + text + "'", "a UTC time YYYY-MM-DDTHH:MM:SS");
  return std::chrono::system_clock::from_time_t(timegm(&tm));
}

int run_security_command(const std::string& what, const std::string& dir, const std::string& name,
                         const std::string& not_before, int days,
                         saegt::security::InitOptions init) {
  using namespace saegt;
  const auto from = not_before.empty() ? std::chrono::system_clock::now() - std::chrono::hours(1)
                                       : parse_utc(not_before);
  if (what == "init") {
    init.not_before = from;
    init.days = days;
    security::init(dir, init);
    std::cout << "credentials for";
    for (const auto& id : security::identities(dir)) {
      std::cout << " " << id.name << " (" << security::to_string(id.role) << ")";
    }
    std::cout << " in " << dir << "; keep " << dir
              << "/private/ (the CA keys) off the mission hosts\n";
    return 0;
  }
  security::issue(dir, name, from, from + std::chrono::hours(24) * days);
  std::cout << "re-issued " << name << " in " << dir << "\n";
  return 0;
}

int run_security_check(const std::string& dir, std::vector<std::string> names) {
  using namespace saegt;
  if (names.empty()) {
    for (const auto& id : security::identities(dir)) names.push_back(id.name);
  }
  for (const auto& n : names) {
    security::verify(security::credentials_of(dir, n));
    const std::string cert = security::credentials_of(dir, n).certificate;
    std::cout << n << ": ok (" << security::subject_of(cert) << "; GUID prefix "
              << security::guid_prefix_of(cert) << ".*)\n";
  }
  return 0;
}

int run_mission_command(const std::string& scenario_path, const std::string& out_dir,
                        std::optional<std::uint64_t> seed, bool frames, int dump_certificates,
                        bool quiet, const std::string& controller, const std::string& record_file) {
  using namespace saegt;
  scenario::Scenario s = scenario::load_scenario(scenario_path, seed);
  if (controller == "grid") s.scout.controller = mission::Controller::kGrid;
  if (controller == "fallback") s.scout.controller = mission::Controller::kFallback;
  if (controller == "diffeomorphic") s.scout.controller = mission::Controller::kDiffeomorphic;
  cli::MissionOptions opt;
  opt.out_dir = out_dir;
  opt.frames = frames;
  opt.dump_certificates = dump_certificates;
  opt.progress = quiet ? nullptr : &std::cout;
  opt.progress_in_place = ::isatty(STDOUT_FILENO) != 0;
  if (!record_file.empty()) {
    opt.record_file = record_file;
    std::ifstream in(scenario_path);
    opt.scenario_text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const cli::MissionResult r = cli::run_mission(s, opt);
  const auto& m = r.metrics;
  std::cout << s.name << ": " << m["outcome"].get<std::string>() << " after "
            << m["iterations"].get<int>() << " iterations, " << m["unsafe_steps"].get<long>()
            << " unsafe steps, " << m["false_safe_cells"].get<long>() << " false-safe cells, "
            << m["certified_area_m2"].get<double>() << " m^2 certified of "
            << m["true_reachable_safe_area_m2"].get<double>() << " m^2 reachable, path "
            << m["path_length_m"].get<double>() << " m, " << m["wall_time_s"].get<double>()
            << " s wall\n";
  if (m.contains("rover_reached_goal")) {
    std::cout << "rover: "
              << (m["rover_reached_goal"].get<bool>() ? "reached its goal"
                                                      : "did not reach its goal")
              << ", " << m["rover_unsafe_steps"].get<long>() << " unsafe steps, path "
              << m["rover_path_length_m"].get<double>() << " m, " << m["plans"].get<int>()
              << " plans, " << m["holds"].get<int>() << " holds\n";
  }
  std::cout << saegt::record::fleet_summary(m);
  std::cout << (r.passed ? "PASS" : "FAIL: " + r.failed_because) << " (metrics, trace.csv and "
            << "final.png in " << out_dir << ")\n";
  return r.passed ? 0 : 1;
}

int run_launch_command(const saegt::cli::LaunchOptions& options) {
  const saegt::cli::LaunchResult r = saegt::cli::run_launch(options);
  (r.exit_code == 0 ? std::cout : std::cerr) << r.summary << "\n";
  return r.exit_code;
}

int run_bench_safety_command(int trials, std::uint64_t seed, double scale, int scouts,
                             const std::string& keep, bool as_json) {
  saegt::cli::SafetyBenchOptions o;
  o.keep_dir = keep;
  o.trials = trials;
  o.scouts = scouts;
  o.seed = seed;
  o.lipschitz_scale = scale;
  nlohmann::json r = saegt::cli::run_safety_bench(o);
  if (as_json) {
    std::cout << r.dump(2) << "\n";
  } else {
    r.erase("runs");
    std::cout << "safety over " << r["trials"] << " random missions (" << scouts
              << (scouts == 1 ? " scout" : " scouts sharing measurements")
              << ", beta 9, L = " << scale << " x the true Lipschitz bound): reached "
              << r["reached"] << "/" << r["trials_with_goal"] << " missions ("
              << r["scout_goals_reached"] << "/" << r["scout_goals"]
              << " scout goals), runs with unsafe steps " << r["runs_with_unsafe"]
              << ", unsafe steps " << r["unsafe_steps_total"] << ", uncertified steps "
              << r["uncertified_steps_total"] << ", contacts " << r["contacts_total"]
              << ", false-safe cells " << r["false_safe_cells_total"] << ", iterations median "
              << r["iterations"]["median"] << " max " << r["iterations"]["max"] << ", "
              << r["wall_time_s"].get<double>() << " s\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app;
  saegt::service_cli::LogOption log_option;
  saegt::cli::configure_app(app, log_option);
  saegt::cli::ReplayArgs replay_args;
  CLI::App* replay = saegt::cli::add_replay_command(app, replay_args);

  std::string scenario_path, mission_out;
  std::optional<std::uint64_t> mission_seed;
  bool frames = false, quiet = false;
  int dump_certificates = 0;
  CLI::App* mission = app.add_subcommand(
      "mission", "Run a whole scout mission in one process (simulator + SAEGT, no DDS)");
  mission->add_option("--scenario", scenario_path, "scenario YAML (config/scenarios/*.yaml)")
      ->required();
  mission->add_option("--out", mission_out, "output directory (created)")->required();
  mission->add_option("--seed", mission_seed, "override the scenario's seed");
  mission->add_flag("--frames", frames, "write DIR/frames/NNNN.png every iteration");
  mission
      ->add_option("--dump-certificates", dump_certificates,
                   "write DIR/certificates/iter_NNNN.json every K iterations and at the end")
      ->check(CLI::NonNegativeNumber);
  mission->add_flag("--quiet", quiet, "no progress lines");
  std::string mission_record;
  saegt::cli::RenderRecordOptions render_opt;
  auto* render_cmd = app.add_subcommand("render", "pictures of a recorded mission (MCAP)");
  render_cmd->add_option("--record", render_opt.record_file, "an MCAP recording")
      ->required()
      ->check(CLI::ExistingFile);
  render_cmd->add_option("--out", render_opt.out_dir, "output directory (created)")->required();
  render_cmd
      ->add_option("--every", render_opt.every,
                   "a frame every N certificates (default 1; 0: final.png only)")
      ->check(CLI::NonNegativeNumber);
  render_cmd->add_option("--scout", render_opt.scout, "scout agent id (default scout)");
  mission->add_option("--record", mission_record,
                      "also write the mission as an MCAP recording (the channels saegt-gs record "
                      "writes over DDS; log times are sim time)");
  std::string controller;
  mission
      ->add_option("--controller", controller,
                   "diffeomorphic (the paper's reactive controller), fallback (reactive local "
                   "free space) or grid (certified grid path); "
                   "default: the scenario's mission.controller")
      ->check(CLI::IsMember({"grid", "fallback", "diffeomorphic"}));

  saegt::cli::LaunchOptions launch_opt;
  int launch_domain = -1;
  CLI::App* launch = app.add_subcommand(
      "launch",
      "Run the mission as separate processes over DDS on loopback (saegt-sim in lockstep, "
      "saegt-scout, saegt-rover)");
  launch->add_option("--scenario", launch_opt.scenario_file, "scenario YAML")->required();
  launch->add_option("--out", launch_opt.out_dir, "output directory (created)")->required();
  launch->add_option("--seed", launch_opt.seed, "override the scenario's seed");
  launch->add_option("--domain", launch_domain, "DDS domain id (default: SAEGT_DDS_DOMAIN, else 0)")
      ->check(CLI::Range(0, 232));
  launch->add_option("--profile", launch_opt.profile_file,
                     "Fast DDS XML profile file (default: SAEGT_DDS_PROFILE, else the installed "
                     "dds/loopback.xml)");
  launch->add_option("--timeout", launch_opt.timeout_s, "wall-clock limit in seconds (0: none)")
      ->check(CLI::NonNegativeNumber);
  bool launch_quiet = false;
  launch->add_flag("--quiet", launch_quiet, "no progress line");
  launch
      ->add_option("--rate", launch_opt.rate,
                   "pace the lockstep simulator: sim seconds per wall second (1: real time, "
                   "to watch it in Foxglove; default 0: as fast as the agents answer)")
      ->check(CLI::NonNegativeNumber);
  launch->add_flag("--realtime", launch_opt.realtime,
                   "the simulator steps every control period of wall time (not lockstep)");
  launch->add_option("--record", launch_opt.record_file,
                     "record the mission to FILE.mcap (saegt-gs record, ground-station identity)");
  launch
      ->add_option("--observers", launch_opt.observers,
                   "ground-station readers the simulator waits for before its first tick, so "
                   "they see the mission from the start (default: 1 with --record, else 0)")
      ->check(CLI::Range(0, 64));
  launch->add_option("--security", launch_opt.security_dir,
                     "DDS Security credentials (saegt security init; default: SAEGT_SECURITY, "
                     "else fresh ones in OUT/security/)");
  launch->add_flag("--insecure", launch_opt.insecure,
                   "plain DDS without authentication or encryption (for third-party DDS tools)");

  CLI::App* sec = app.add_subcommand("security", "DDS Security credentials of a mission");
  sec->require_subcommand(1);
  std::string sec_dir, sec_name, sec_not_before;
  saegt::security::InitOptions sec_init;
  bool sec_custom_agents = false;
  std::vector<std::string> sec_scouts, sec_rovers;
  CLI::App* sec_init_cmd = sec->add_subcommand(
      "init", "make CAs, identities, governance and permissions (ECDSA P-256, S/MIME-signed)");
  sec_init_cmd->add_option("DIR", sec_dir, "credentials directory (created)")->required();
  sec_init_cmd->add_option("--scout", sec_scouts, "scout agent ids (default: scout)");
  sec_init_cmd->add_option("--rover", sec_rovers, "rover agent ids (default: rover)");
  sec_init_cmd->add_option("--days", sec_init.days, "validity in days (default 365)");
  sec_init_cmd->add_option("--not-before", sec_not_before,
                           "start of validity, UTC YYYY-MM-DDTHH:MM:SS (default: an hour ago)");
  sec_init_cmd->add_flag("--force", sec_init.force, "replace an existing directory");
  int sec_days = 365;
  CLI::App* sec_issue = sec->add_subcommand(
      "issue", "re-issue one identity's certificate, key and permissions (renewal)");
  sec_issue->add_option("DIR", sec_dir, "credentials directory")->required();
  sec_issue->add_option("NAME", sec_name, "identity (sim, gs or an agent id)")->required();
  sec_issue->add_option("--days", sec_days, "validity in days (default 365)")
      ->check(CLI::Range(1, 36500));
  sec_issue->add_option("--not-before", sec_not_before,
                        "start of validity, UTC YYYY-MM-DDTHH:MM:SS (default: an hour ago)");
  std::vector<std::string> sec_check_ids;
  CLI::App* sec_check = sec->add_subcommand(
      "check", "verify a credentials directory as every process does before it starts");
  sec_check->add_option("DIR", sec_dir, "credentials directory")->required();
  sec_check->add_option("--identity", sec_check_ids, "identities to check (default: all)");

  CLI::App* bench = app.add_subcommand("bench", "Statistical benchmarks");
  bench->require_subcommand(1);
  int trials = 100;
  std::uint64_t bench_seed = 1;
  double lipschitz_scale = 1.0;
  bool bench_json = false;
  CLI::App* bench_safety = bench->add_subcommand(
      "safety", "Full missions on random terrains: unsafe steps and false-safe cells");
  bench_safety->add_option("--trials", trials, "number of random missions")
      ->check(CLI::Range(1, 1000000));
  bench_safety->add_option("--seed", bench_seed, "seed of the first trial");
  bench_safety
      ->add_option("--lipschitz-scale", lipschitz_scale,
                   "tell the scout k x the true Lipschitz bound (k < 1: a wrong model)")
      ->check(CLI::PositiveNumber);
  int bench_scouts = 1;
  bench_safety
      ->add_option("--scouts", bench_scouts,
                   "scouts per mission (> 1: a fleet sharing its measurements, docs/fleets.md)")
      ->check(CLI::Range(1, 8));
  std::string bench_keep;
  bench_safety->add_option("--keep", bench_keep,
                           "write every trial's mission output to DIR/seed_N (metrics, pictures)");
  bench_safety->add_flag("--json", bench_json, "print the JSON summary (with every run)");

  if (const auto code = saegt::service_cli::parse(app, argc, argv, "saegt")) return *code;

  return saegt::cli::guarded([&]() -> int {
    log_option.start("saegt");
    launch_opt.log_level = log_option.level;
    if (*replay) return saegt::cli::run_replay_command(replay_args);
    if (*render_cmd) return saegt::cli::render_record(render_opt);
    if (*mission) {
      return run_mission_command(scenario_path, mission_out, mission_seed, frames,
                                 dump_certificates, quiet, controller, mission_record);
    }
    if (*sec_init_cmd || *sec_issue) {
      sec_custom_agents = !sec_scouts.empty() || !sec_rovers.empty();
      if (sec_custom_agents) {
        sec_init.scouts = sec_scouts;
        sec_init.rovers = sec_rovers;
      }
      return run_security_command(*sec_init_cmd ? "init" : "issue", sec_dir, sec_name,
                                  sec_not_before, *sec_init_cmd ? sec_init.days : sec_days,
                                  sec_init);
    }
    if (*sec_check) return run_security_check(sec_dir, sec_check_ids);
    if (*launch) {
      if (launch_domain >= 0) launch_opt.domain = launch_domain;
      if (!launch_quiet) launch_opt.progress = &std::cout;
      return run_launch_command(launch_opt);
    }
    if (*bench_safety)
      return run_bench_safety_command(trials, bench_seed, lipschitz_scale, bench_scouts, bench_keep,
                                      bench_json);
    return saegt::service_cli::exit_code::kBadInput;
  });
}
