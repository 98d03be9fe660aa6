// saegt-gs: ground-station tools over DDS.
//   list                      topics and types seen in discovery
//   echo TOPIC [--count N] [--json]   samples of one topic (one JSON object per line with --json)
//   record --out FILE.mcap [--topics T...] [--duration S]   MCAP recording (raw CDR, indexed)
//   info FILE                         topics, counts, gaps of a recording
//   play FILE [--rate X] [--domain D] republish a recording
//   render --out DIR                  PNG of the current certificate and agents
// Readers are RELIABLE + TRANSIENT_LOCAL, so a late joiner gets the current certificate at once.
#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "fatal_signal.hpp"
#include "log_option.hpp"
#include "parse.hpp"
#include "saegt/core/grid.hpp"
#include "security_option.hpp"
#include "service.hpp"
#include "version.hpp"

using namespace saegt;

int main(int argc, char** argv) {
  CLI::App app{
      "saegt-gs: ground-station tools (list, echo, record, info, play, serve, render) over DDS",
      "saegt-gs"};
  app.set_version_flag("--version", saegt::version::line("saegt-gs"));
  app.option_defaults()->always_capture_default();  // help shows every default
  app.fallthrough();  // --log-level (and the like) also after the command word
  app.footer(
      "Examples:\n"
      "  saegt-gs list --security /etc/saegt/security\n"
      "  saegt-gs echo saegt/scout/status --count 5 --json --security /etc/saegt/security\n"
      "  saegt-gs record --out mission.mcap --security /etc/saegt/security\n"
      "  saegt-gs serve --port 8765 --security /etc/saegt/security   (Foxglove: "
      "ws://127.0.0.1:8765)\n"
      "  saegt-gs info mission.mcap\n"
      "Exit status: 0 done, 1 not found what was asked (samples, a certificate), 2 bad input, 3 "
      "internal\n"
      "error, 128+N stopped by signal N (record and serve run until SIGINT). See saegt-gs(1).");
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

  gs::RecordOptions rec_opts;
  auto* rec = app.add_subcommand("record", "record a mission to an MCAP file (or JSON lines)");
  rec->add_option("--out", rec_opts.out,
                  "FILE.mcap: raw CDR with omgidl schemas, zstd chunks, indexed; FILE.jsonl: "
                  "one decoded JSON object per line")
      ->required();
  rec->add_option("--topics", rec_opts.topics, "only these topics (default: every saegt topic)");
  rec->add_option("--duration", rec_opts.duration_s, "seconds to record (default: until SIGINT)")
      ->check(CLI::NonNegativeNumber);
  rec->add_option("--scenario", rec_opts.scenario_file,
                  "scenario file to store in the recording's metadata")
      ->check(CLI::ExistingFile);

  std::string info_file;
  auto* inf = app.add_subcommand("info", "topics, types, counts, gaps and duration of a recording");
  inf->add_option("FILE", info_file, "an MCAP recording")->required()->check(CLI::ExistingFile);

  gs::PlayOptions play_opts;
  std::string play_identity = security::kGroundStationIdentity;
  auto* ply = app.add_subcommand("play", "republish a recording with its original timing");
  ply->add_option("FILE", play_opts.file, "an MCAP recording")
      ->required()
      ->check(CLI::ExistingFile);
  ply->add_option("--rate", play_opts.rate, "speed factor (default 1; 0: as fast as possible)")
      ->check(CLI::NonNegativeNumber);
  ply->add_option("--domain", play_opts.domain,
                  "DDS domain to play into (default: SAEGT_DDS_DOMAIN)")
      ->check(CLI::Range(0, 232));
  ply->add_flag("--force", play_opts.force, "play even into a domain where a mission runs");
  ply->add_option("--identity", play_identity,
                  "credentials identity to publish with on a secure domain (default gs, which "
                  "may publish nothing: give one whose permissions cover the recorded topics)");

  gs::ServeOptions serve_opts;
  auto* srv = app.add_subcommand("serve", "Foxglove WebSocket server (ws://127.0.0.1:8765)");
  srv->add_option("--address", serve_opts.address, "address to listen on (default 127.0.0.1)");
  srv->add_option("--port", serve_opts.port, "TCP port (default 8765; 0: any free port)")
      ->check(CLI::Range(0, 65535));
  srv->add_option("--scout", serve_opts.scout, "scout agent id whose map the views show");
  srv->add_option("--duration", serve_opts.duration_s, "seconds to serve (default: until SIGINT)")
      ->check(CLI::NonNegativeNumber);
  srv->add_option("--client-queue", serve_opts.queue_limit,
                  "frames queued per client before new ones are dropped and counted (default 4096)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 20));
  srv->add_option("--client-buffer", serve_opts.buffered_limit,
                  "bytes a client connection may buffer before its queue waits (default 8388608)")
      ->check(CLI::Range(std::size_t{1024}, std::size_t{1} << 30));
  srv->add_option("--footprint", serve_opts.footprint_radius_m,
                  "radius of the agent footprints drawn, m (default 0.25)")
      ->check(CLI::PositiveNumber);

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
  for (CLI::App* sub : {list, echo, rec, ren, ply, srv}) security.add_to(*sub);
  service_cli::LogOption log_option;
  log_option.add_to(app);
  if (const auto code = service_cli::parse(app, argc, argv, "saegt-gs")) return *code;

  transport::install_stop_handlers();
  transport::install_fatal_signal_report("saegt-gs");
  if (*inf) {
    return service_cli::guarded("saegt-gs", [&] {
      log_option.start("saegt-gs");
      return gs::info(info_file);
    });
  }
  // A command SIGINT or SIGTERM ended (record and serve run until then) exits 128 + N.
  return transport::exit_status(service_cli::guarded("saegt-gs", [&] {
    log_option.start("saegt-gs");
    // The ground station's identity may read every topic and write none.
    const auto p =
        transport::Node::options("saegt-gs", security.resolve(security::kGroundStationIdentity));
    if (*list) return gs::list(p, wait_s);
    if (*echo) return gs::echo(p, topic, count, as_json, timeout_s);
    if (*rec) {
      const std::string& f = rec_opts.out;
      if (f.size() > 6 && f.compare(f.size() - 6, 6, ".jsonl") == 0) {
        return gs::record(p, f, rec_opts.duration_s);
      }
      return gs::record_mcap(p, rec_opts);
    }
    if (*ply) {
      const auto pp = transport::Node::options("saegt-gs-play", security.resolve(play_identity));
      return gs::play(pp, play_opts);
    }
    if (*srv) return gs::serve(p, serve_opts);
    if (*ren) return gs::render(p, dir, scout, render_timeout, max_cells);
    return 0;
  }));
}
