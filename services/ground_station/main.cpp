// saegt-gs: ground-station tools over DDS.
//   list                      topics and types seen in discovery
//   echo TOPIC [--count N] [--json]   samples of one topic (one JSON object per line with --json)
//   record FILE [--duration S]        every topic, one JSON line per sample (format in README)
//   render --out DIR                  PNG of the current certificate and agents
// Readers are RELIABLE + TRANSIENT_LOCAL, so a late joiner gets the current certificate at once.
#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "parse.hpp"
#include "saegt/core/grid.hpp"
#include "security_option.hpp"
#include "service.hpp"
#include "version.hpp"

using namespace saegt;

int main(int argc, char** argv) {
  CLI::App app{"saegt-gs: ground-station tools (list, echo, record, render) over DDS"};
  app.set_version_flag("--version", saegt::version::line("saegt-gs"));
  app.require_subcommand(1);
  double wait_s = 2.0;
  auto* list = app.add_subcommand("list", "topics and types seen in discovery");
  list->add_option("--wait", wait_s, "seconds to listen")->check(CLI::PositiveNumber);

  std::string topic;
  long count = 0;
  bool as_json = false;
  double timeout_s = 1e9;
  auto* echo = app.add_subcommand("echo", "print the samples of one topic");
  echo->add_option("TOPIC", topic, "topic name, e.g. saegt/scout/safe_region")->required();
  echo->add_option("--count", count, "stop after N samples (exit 1 if fewer by --timeout)")
      ->check(CLI::NonNegativeNumber);
  echo->add_flag("--json", as_json, "one JSON object per line");
  echo->add_option("--timeout", timeout_s, "seconds before giving up")->check(CLI::PositiveNumber);

  std::string file;
  double duration_s = 0.0;
  auto* rec = app.add_subcommand("record", "record every topic to a JSON-lines file");
  rec->add_option("FILE", file, "output file")->required();
  rec->add_option("--duration", duration_s, "seconds to record (default: until SIGINT)")
      ->check(CLI::NonNegativeNumber);

  std::string dir, scout = "scout";
  double render_timeout = 10.0;
  auto* ren = app.add_subcommand("render", "PNG of the current certificate and agents");
  ren->add_option("--out", dir, "output directory")->required();
  ren->add_option("--scout", scout, "scout agent id");
  ren->add_option("--timeout", render_timeout, "seconds to wait for a certificate")
      ->check(CLI::PositiveNumber);
  long long max_cells = 4'000'000;
  ren->add_option("--max-cells", max_cells,
                  "largest grid (cells) a received certificate may have (default 4000000)")
      ->check(CLI::Range(1LL, core::GridParams::kMaxCells));
  service_cli::SecurityOption security;
  for (CLI::App* sub : {list, echo, rec, ren}) security.add_to(*sub);
  if (const auto code = service_cli::parse(app, argc, argv, "saegt-gs")) return *code;

  transport::install_stop_handlers();
  return service_cli::guarded("saegt-gs", [&] {
    // The ground station's identity may read every topic and write none.
    const auto p =
        transport::Node::options("saegt-gs", security.resolve(security::kGroundStationIdentity));
    if (*list) return gs::list(p, wait_s);
    if (*echo) return gs::echo(p, topic, count, as_json, timeout_s);
    if (*rec) return gs::record(p, file, duration_s);
    if (*ren) return gs::render(p, dir, scout, render_timeout, max_cells);
    return 0;
  });
}
