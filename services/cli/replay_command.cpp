#include "replay_command.hpp"

#include <cstring>
#include <iostream>

#include "json_input.hpp"
#include "replay.hpp"
#include "version.hpp"

namespace saegt::cli {

void configure_app(CLI::App& app, service_cli::LogOption& log_option) {
  app.description(
      "saegt: SAEGT rover-scout mission tools (missions in one process or over DDS, replay, "
      "credentials, pictures)");
  app.name("saegt");
  app.require_subcommand(1);
  app.set_version_flag("--version", saegt::version::line("saegt"));
  app.option_defaults()->always_capture_default();  // help shows every default
  app.fallthrough();  // --log-level (and the like) also after the command word
  app.footer(
      "Examples:\n"
      "  saegt mission --scenario /usr/share/saegt/scenarios/default.yaml --out /tmp/m\n"
      "  saegt launch --scenario /usr/share/saegt/scenarios/rover_escort.yaml --out /tmp/l "
      "--record /tmp/l.mcap\n"
      "  saegt replay case.json -o out.json --summary\n"
      "  saegt security init /etc/saegt/security\n"
      "  saegt render --record /tmp/l.mcap --out /tmp/pictures\n"
      "Exit status: 0 passed, 1 criteria failed, 2 bad input, 3 internal error, 128+N stopped by "
      "signal N.\n"
      "Environment: SAEGT_LOG_LEVEL, SAEGT_DATA_DIR, SAEGT_DDS_DOMAIN, SAEGT_DDS_PROFILE, "
      "SAEGT_SECURITY.\n"
      "See saegt(1) and /usr/share/doc/saegt/docs/cli.md.");
  log_option.add_to(app);
}

CLI::App* add_replay_command(CLI::App& app, ReplayArgs& args) {
  CLI::App* replay = app.add_subcommand(
      "replay", "Replay Algorithm 1 over the measurements of CASE.json and write the final state");
  replay
      ->add_option("CASE", args.case_path,
                   "input case (JSON; format in docs/records.md, section saegt replay)")
      ->required();
  replay->add_option("-o,--output", args.out_path, "output file (JSON); written only on success")
      ->required();
  replay->add_flag("--summary", args.summary, "print a one-line human summary to stdout");
  return replay;
}

int run_replay_command(const ReplayArgs& args) {
  const std::string text = read_file(args.case_path);
  const nlohmann::json doc = parse_json_text(text, args.case_path);
  // Every refusal names the case file, as a scenario's names the scenario file.
  const auto naming_the_file = [&](auto&& f) {
    try {
      return f();
    } catch (const core::ConfigError& e) {
      const std::string what = e.what();
      if (what.rfind(args.case_path + ": ", 0) == 0) throw;
      throw core::ConfigError(args.case_path + ": " + what);
    }
  };
  const ReplayCase rc = naming_the_file([&] { return parse_replay_case(doc); });
  const ReplayResult out = naming_the_file([&] { return compute_replay(rc); });
  write_file_atomically(args.out_path, dump_replay(out) + "\n");
  if (args.summary) std::cout << summarize_replay(out.head, rc.grid.resolution) << "\n";
  return 0;
}

std::string command_word(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    if (std::strcmp(a, "--log-level") == 0) {
      ++i;  // its value
    } else if (std::strncmp(a, "--log-level=", 12) != 0) {
      return a[0] == '-' ? std::string() : std::string(a);
    }
  }
  return {};
}

}  // namespace saegt::cli
