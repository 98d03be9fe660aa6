// The `saegt` command-line tool. Thin: parses arguments, calls the library, maps errors to exit
// codes (0 success, 1 ran but failed, 2 bad command line or input).
#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "json_input.hpp"
#include "replay.hpp"
#include "saegt/core/error.hpp"

namespace {

int run_replay_command(const std::string& case_path, const std::string& out_path, bool summary) {
  using namespace saegt::cli;
  const std::string text = read_file(case_path);
  const nlohmann::json doc = parse_json_text(text, case_path);
  const ReplayCase rc = parse_replay_case(doc);
  const nlohmann::json out = run_replay(rc);
  write_file_atomically(out_path, out.dump() + "\n");
  if (summary) std::cout << summarize_replay(out, rc.grid.resolution) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"saegt: safe active exploration for granular terrain (SAEGT) mission tools"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "saegt 0.1.0");

  std::string case_path, out_path;
  bool summary = false;
  CLI::App* replay = app.add_subcommand(
      "replay", "Replay Algorithm 1 over the measurements of CASE.json and write the final state");
  replay
      ->add_option("CASE", case_path,
                   "input case (JSON; format in README.md, section saegt replay)")
      ->required();
  replay->add_option("-o,--output", out_path, "output file (JSON); written only on success")
      ->required();
  replay->add_flag("--summary", summary, "print a one-line human summary to stdout");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "saegt: " << e.what() << " (see saegt --help)\n";
    return 2;
  }

  try {
    if (*replay) return run_replay_command(case_path, out_path, summary);
  } catch (const saegt::core::ConfigError& e) {
    std::cerr << "saegt: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "saegt: internal error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
