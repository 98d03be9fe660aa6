// The ground station in the Foxglove ecosystem, tested with Foxglove's own npm clients: a
// Foxglove WebSocket client watching a secure mission through `saegt-gs serve`, MCAP recordings
// read with @mcap/core's stream and indexed readers (schemas decoded with @foxglove/omgidl-*),
// a SIGKILLed recorder's file, and `saegt-gs play` reaching `saegt-gs echo` on another domain.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>

#include "codec.hpp"
#include "dds_support.hpp"
#include "raw.hpp"
#include "recording.hpp"
#include "scenario.hpp"

namespace saegt::test {
namespace {

using std::chrono::milliseconds;

// `node SCRIPT args...` with the test's npm packages; its stdout parsed as JSON.
CommandResult node(const std::string& script, std::vector<std::string> args,
                   milliseconds timeout = milliseconds(60000)) {
  std::vector<std::string> a = {std::string("NODE_PATH=") + SAEGT_NODE_MODULES, "node",
                                source("tests/js/" + script)};
  a.insert(a.end(), args.begin(), args.end());
  return run_command("/usr/bin/env", a, timeout);
}

nlohmann::json last_json_line(const std::string& out) {
  std::string line, last;
  std::istringstream in(out);
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '{') last = line;
  }
  return nlohmann::json::parse(last, nullptr, false);
}

// The port `saegt-gs serve --port 0` printed.
int served_port(Process& serve) {
  int port = 0;
  eventually(
      [&] {
        std::smatch m;
        const std::string log = serve.log();
        if (std::regex_search(log, m, std::regex("ws://127\\.0\\.0\\.1:([0-9]+)"))) {
          port = std::stoi(m[1]);
        }
        return port != 0 || !serve.running();
      },
      milliseconds(20000));
  return port;
}

// Checks a complete recording with @mcap/core: both readers see every message, every schema
// decodes, and each counting topic's messages fill its seq range (lossless).
void expect_lossless_recording(const std::string& file, const nlohmann::json& metrics) {
  const CommandResult r = node("mcap_check.js", {file});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = last_json_line(r.out);
  ASSERT_TRUE(j.is_object()) << r.out;
  EXPECT_TRUE(j["stream"]["done"].get<bool>());
  EXPECT_TRUE(j["stream"]["error"].is_null()) << j["stream"]["error"];
  std::uint64_t total = 0;
  for (const char* reader : {"stream", "indexed"}) {
    for (const auto& [topic, t] : j[reader]["topics"].items()) {
      EXPECT_EQ(t["count"], t["decoded"]) << reader << " " << topic;
      if (t["type"] != "saegt::msg::Measurement" && t["type"] != "saegt::msg::TraversabilityMap") {
        EXPECT_TRUE(t["lossless"].get<bool>()) << reader << " " << topic << ": " << t.dump();
        // Only lockstep answers are ever written twice (AnswerRepeater, while no tick comes).
        if (t["type"] != "saegt::msg::VelocityCommand") {
          EXPECT_EQ(t["duplicates"], 0) << reader << " " << topic << ": " << t.dump();
        }
      }
      if (std::string(reader) == "indexed") total += t["count"].get<std::uint64_t>();
    }
  }
  EXPECT_EQ(j["indexed"]["statistics"]["message_count"].get<std::uint64_t>(), total);
  EXPECT_GT(j["indexed"]["chunks"].get<int>(), 0);
  for (const char* topic : {"saegt/scout/safe_region", "saegt/scout/state", "saegt/scout/map",
                            "saegt/mission/goal", "saegt/scout/status"}) {
    EXPECT_TRUE(j["indexed"]["topics"].contains(topic)) << topic;
  }
  // The recorder saw the mission from its first tick (the sim waited for it: --observers).
  EXPECT_EQ(j["indexed"]["topics"]["saegt/scout/state"]["seq_min"], 0);
  // The last certificate of the mission is in the recording (epoch t has seq t - 1), as a
  // keyframe or a delta.
  const auto& topics = j["indexed"]["topics"];
  std::uint64_t last_seq = topics["saegt/scout/safe_region"]["seq_max"].get<std::uint64_t>();
  if (topics.contains("saegt/scout/safe_region_delta")) {
    last_seq =
        std::max(last_seq, topics["saegt/scout/safe_region_delta"]["seq_max"].get<std::uint64_t>());
  }
  EXPECT_EQ(last_seq + 1, metrics["time_steps"].get<std::uint64_t>());
  const auto& md = j["stream"]["metadata"]["saegt.mission"];
  EXPECT_EQ(md["mission_id"], "default/seed=7");
  EXPECT_EQ(md["seed"], "7");
  EXPECT_NE(md["scenario"].get<std::string>().find("grid:"), std::string::npos);
  EXPECT_NE(md["version"].get<std::string>().find("saegt"), std::string::npos);
  // Our own reader agrees: no gaps, and the file is smaller than its payload (zstd).
  const recording::FileInfo info = recording::inspect(file);
  EXPECT_TRUE(info.report.complete) << info.report.stopped_because;
  std::uint64_t gaps = 0;
  for (const auto& [topic, t] : info.topics) gaps += t.gaps;
  EXPECT_EQ(gaps, 0u) << recording::describe(info);
  EXPECT_LT(info.file_bytes, info.payload_bytes);
  std::cout << recording::describe(info);
}

TEST(Dds, FoxgloveClientWatchesASecureMissionThatIsRecorded) {
  const std::string dir = work_dir("foxglove");
  const std::string sec = make_credentials(dir);
  // Small per-client bounds, so that the stalled companion client overflows within the mission.
  Process serve(bin("saegt-gs"),
                {"serve", "--port", "0", "--security", sec, "--client-queue", "16",
                 "--client-buffer", "16384"},
                dir + "/serve.log");
  const int port = served_port(serve);
  ASSERT_GT(port, 0) << serve.log();
  // Loopback only: the WebSocket listener and the DDS sockets alike.
  for (const std::string& a : socket_addresses(serve.pid())) {
    EXPECT_EQ(a.rfind("0100007F:", 0), 0u) << "serve bound to " << a;
  }
  const CommandResult bad_address =
      run_command(bin("saegt-gs"), {"serve", "--address", "nope", "--security", sec});
  EXPECT_EQ(bad_address.status, 2);
  EXPECT_NE(bad_address.err.find("--address"), std::string::npos) << bad_address.err;
  // Paced so that the client connects while the mission runs (the default mission is ~220 s of
  // sim time: about 6 s at rate 40).
  Process launch(bin("saegt"),
                 {"launch", "--scenario", kScenario, "--out", dir + "/run", "--security", sec,
                  "--rate", "40", "--record", dir + "/rec.mcap", "--observers", "2"},
                 dir + "/launch.log");
  // Once the mission has certified something (an echo exits on the first certificate), a client
  // that connects must decode one within 1 s.
  const CommandResult echo = run_command(
      bin("saegt-gs"),
      {"echo", "saegt/scout/safe_region", "--count", "1", "--timeout", "30", "--security", sec});
  ASSERT_EQ(echo.status, 0) << echo.err;
  // Every time step's certificate after the first keyframe is a delta: the client counts those.
  const CommandResult c = node("foxglove_client.js", {"ws://127.0.0.1:" + std::to_string(port),
                                                      "saegt/scout/safe_region_delta", "--samples",
                                                      "20", "--timeout", "30", "--slow-companion"});
  ASSERT_EQ(c.status, 0) << c.out << c.err;
  const auto j = last_json_line(c.out);
  EXPECT_EQ(j["subprotocol"], "foxglove.websocket.v1");
  EXPECT_EQ(j["after_unsubscribe"], 0);  // after the fence (see foxglove_client.js)
  std::cout << "foxglove client: " << j["in_flight_after_unsubscribe"]
            << " frame(s) in flight after the unsubscribe, " << j["fence_requests"]
            << " fence request(s)\n";
  ASSERT_GE(j["samples"].size(), 20u);
  const auto& first = j["samples"][0];
  EXPECT_EQ(first["mission_id"], "default/seed=7");
  EXPECT_EQ(first["first_bytes"], nlohmann::json({0, 1, 0, 0}));  // CDR little-endian header
  const double first_ms = first["at_ms"].get<double>() - j["connected_ms"].get<double>();
  std::cout << "foxglove client: first decoded certificate " << first_ms
            << " ms after connecting\n";
  bool advertised_grid = false;
  for (const auto& ch : j["channels"]) {
    if (ch["topic"] == "saegt/scout/safe_region") {
      EXPECT_EQ(ch["schemaName"], "saegt::msg::SafeRegion");
      EXPECT_EQ(ch["encoding"], "cdr");
      EXPECT_EQ(ch["schemaEncoding"], "omgidl");
    }
    if (ch["topic"] == "saegt/scout/safe_region_delta") {
      EXPECT_EQ(ch["schemaName"], "saegt::msg::SafeRegionDelta");
      EXPECT_EQ(ch["encoding"], "cdr");
      EXPECT_EQ(ch["schemaEncoding"], "omgidl");
    }
    advertised_grid = advertised_grid || ch["schemaName"] == "foxglove.Grid";
  }
  EXPECT_TRUE(advertised_grid);
  ASSERT_TRUE(j["grid"].is_object());
  EXPECT_EQ(j["grid"]["fields"], nlohmann::json({"mean", "lower", "upper", "certified"}));
  EXPECT_GT(j["grid"]["certified_cells"].get<int>(), 0);
  ASSERT_TRUE(j["scene"].is_object());
  EXPECT_GT(j["scene"]["lines"].get<int>(), 0);  // the certified polygon at least

  ASSERT_EQ(launch.wait(milliseconds(120000)).value_or(-1), 0) << launch.log();
  serve.stop();
  // The stalled client lost frames (counted); the live one got everything it asked for above,
  // and the recording below has no gap: nothing upstream waited for the slow client.
  std::smatch dropped;
  const std::string slog = serve.log();
  ASSERT_TRUE(std::regex_search(slog, dropped, std::regex("([0-9]+) dropped"))) << slog;
  EXPECT_GT(std::stol(dropped[1]), 0) << slog;
  expect_lossless_recording(dir + "/rec.mcap", read_json(dir + "/run/metrics.json"));
}

TEST(Dds, KilledRecorderFileReadsAndPlayReachesEchoOnAnotherDomain) {
  const std::string dir = work_dir("mcap_kill");
  Process rec(bin("saegt-gs"), {"record", "--out", dir + "/rec.mcap", "--insecure"},
              dir + "/rec.log");
  ASSERT_TRUE(eventually([&] { return rec.log().find("recording") != std::string::npos; },
                         milliseconds(20000)));
  Process launch(
      bin("saegt"),
      {"launch", "--scenario", kScenario, "--out", dir + "/run", "--insecure", "--rate", "40"},
      dir + "/launch.log");
  // Killed mid-mission, after a few flushed chunks (one per second).
  ASSERT_TRUE(eventually(
      [&] { return fs::exists(dir + "/rec.mcap") && fs::file_size(dir + "/rec.mcap") > 20000; },
      milliseconds(60000)));
  // A live mission runs on this domain: play refuses it.
  const CommandResult refused =
      run_command(bin("saegt-gs"), {"play", dir + "/rec.mcap", "--insecure"});
  EXPECT_EQ(refused.status, 1) << refused.err;
  EXPECT_NE(refused.err.find("live mission"), std::string::npos) << refused.err;
  rec.kill9();

  const CommandResult s = node("mcap_check.js", {dir + "/rec.mcap", "--stream-only"});
  ASSERT_EQ(s.status, 0) << s.err;
  const auto j = last_json_line(s.out);
  EXPECT_FALSE(j["stream"]["done"].get<bool>());  // no footer: the recorder never finished
  std::uint64_t read = 0;
  for (const auto& [topic, t] : j["stream"]["topics"].items()) {
    EXPECT_EQ(t["count"], t["decoded"]) << topic;
    read += t["count"].get<std::uint64_t>();
  }
  EXPECT_GT(read, 100u);
  const recording::FileInfo info = recording::inspect(dir + "/rec.mcap");
  EXPECT_FALSE(info.report.complete);
  std::uint64_t ours = 0;
  for (const auto& [topic, t] : info.topics) ours += t.count;
  EXPECT_EQ(ours, read);  // both readers stop at the same complete chunk
  const CommandResult inf = run_command(bin("saegt-gs"), {"info", dir + "/rec.mcap"});
  EXPECT_EQ(inf.status, 0);
  EXPECT_NE(inf.out.find("incomplete"), std::string::npos) << inf.out;
  ASSERT_EQ(launch.wait(milliseconds(120000)).value_or(-1), 0) << launch.log();

  // Played into domain 59 (reserved for this test), where an echo listens.
  Process echo("/usr/bin/env",
               {"SAEGT_DDS_DOMAIN=59", bin("saegt-gs"), "echo", "saegt/scout/safe_region",
                "--count", "1", "--json", "--timeout", "30", "--insecure"},
               dir + "/echo.log");
  const CommandResult play = run_command(
      bin("saegt-gs"), {"play", dir + "/rec.mcap", "--domain", "59", "--rate", "0", "--insecure"});
  EXPECT_EQ(play.status, 0) << play.err;
  EXPECT_NE(play.err.find("incomplete"), std::string::npos) << play.err;
  ASSERT_EQ(echo.wait(milliseconds(30000)).value_or(-1), 0) << echo.log();
  const auto sample = nlohmann::json::parse(echo.log().substr(0, echo.log().find('\n')));
  EXPECT_EQ(sample["header"]["mission_id"], "default/seed=7");
}

// `saegt mission --record`: the same channels from an in-process mission, read by @mcap/core,
// and `saegt render --record` draws frames and the final picture from it.
TEST(Dds, InProcessRecordingReadsWithMcapCoreAndRenders) {
  const std::string dir = work_dir("mcap_inproc");
  const std::string scenario = source("config/scenarios/rover_escort.yaml");
  const CommandResult m =
      run_command(bin("saegt"), {"mission", "--scenario", scenario, "--out", dir + "/run",
                                 "--quiet", "--record", dir + "/rec.mcap"});
  ASSERT_EQ(m.status, 0) << m.err;
  const CommandResult r = node("mcap_check.js", {dir + "/rec.mcap"});
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = last_json_line(r.out);
  const auto metrics = read_json(dir + "/run/metrics.json");
  for (const char* reader : {"stream", "indexed"}) {
    const auto& t = j[reader]["topics"];
    for (const char* topic : {"saegt/scout/state", "saegt/rover/state", "saegt/scout/safe_region",
                              "saegt/scout/map", "saegt/rover/plan", "saegt/mission/goal"}) {
      ASSERT_TRUE(t.contains(topic)) << reader << " " << topic;
      EXPECT_EQ(t[topic]["count"], t[topic]["decoded"]);
    }
    // Every time step's certificate, as a keyframe or a delta (as a scout over DDS writes it).
    const std::uint64_t deltas =
        t.contains("saegt/scout/safe_region_delta")
            ? t["saegt/scout/safe_region_delta"]["count"].get<std::uint64_t>()
            : 0;
    EXPECT_GT(deltas, 0u);
    EXPECT_EQ(t["saegt/scout/safe_region"]["count"].get<std::uint64_t>() + deltas,
              metrics["time_steps"].get<std::uint64_t>() - 1);
    EXPECT_TRUE(t["saegt/scout/safe_region"]["lossless"].get<bool>());
    EXPECT_TRUE(t["saegt/scout/state"]["lossless"].get<bool>());
    EXPECT_EQ(t["saegt/scout/state"]["duplicates"], 0);
  }
  EXPECT_EQ(j["stream"]["metadata"]["saegt.mission"]["source"], "in-process");
  const CommandResult render = run_command(bin("saegt"), {"render", "--record", dir + "/rec.mcap",
                                                          "--out", dir + "/pics", "--every", "20"});
  ASSERT_EQ(render.status, 0) << render.err;
  EXPECT_GT(fs::file_size(dir + "/pics/final.png"), 10000u);
  EXPECT_TRUE(fs::exists(dir + "/pics/frames/0001.png"));
  EXPECT_NE(render.out.find("0 refused"), std::string::npos) << render.out;
  // Negative control: a recording holding only a forged certificate (the whole grid, CRC
  // correct) draws nothing: verification refuses it.
  {
    const scenario::Scenario sc = scenario::load_scenario(scenario);
    msg::SafeRegion forged = fake_certificate(sc, 5);
    forged.polygons({whole_grid_polygon(core::Grid(sc.grid))});
    transport::seal(forged);
    recording::Recorder rec(dir + "/forged.mcap", {"rover_escort/seed=7", "", "7", "test"});
    transport::RawSample raw;
    raw.cdr = transport::to_cdr(forged);
    raw.agent_id = "scout";
    raw.seq = 5;
    rec.add("saegt/scout/safe_region", "saegt::msg::SafeRegion", raw, 1000);
    rec.finish();
  }
  const CommandResult forged = run_command(
      bin("saegt"), {"render", "--record", dir + "/forged.mcap", "--out", dir + "/bad"});
  EXPECT_EQ(forged.status, 1) << forged.out << forged.err;
  EXPECT_NE(forged.err.find("1 refused"), std::string::npos) << forged.err;
  EXPECT_NE(forged.err.find("outside the union of the certified discs"), std::string::npos)
      << forged.err;
  EXPECT_FALSE(fs::exists(dir + "/bad/final.png"));
  const CommandResult not_mcap = run_command(
      bin("saegt"), {"render", "--record", dir + "/run/metrics.json", "--out", dir + "/bad2"});
  EXPECT_EQ(not_mcap.status, 2) << not_mcap.err;
  EXPECT_NE(not_mcap.err.find("--record"), std::string::npos) << not_mcap.err;
}

// The recorder keeps up with a long mission over DDS: paper_navigation_b, secure, full speed
// (about 40 000 lockstep ticks): no gap on any topic, from tick 0 to the last certificate.
TEST(Dds, RecorderKeepsUpWithPaperNavigationB) {
  const std::string dir = work_dir("mcap_nav_b");
  const std::string sec = make_credentials(dir);
  const CommandResult launch = run_command(
      bin("saegt"),
      {"launch", "--scenario", source("config/scenarios/paper_navigation_b.yaml"), "--out",
       dir + "/run", "--security", sec, "--record", dir + "/rec.mcap", "--quiet"});
  ASSERT_EQ(launch.status, 0) << launch.out << launch.err;
  const recording::FileInfo info = recording::inspect(dir + "/rec.mcap");
  ASSERT_TRUE(info.report.complete) << info.report.stopped_because;
  std::uint64_t messages = 0;
  for (const auto& [topic, t] : info.topics) {
    EXPECT_EQ(t.gaps, 0u) << topic;
    messages += t.count;
  }
  const auto metrics = read_json(dir + "/run/metrics.json");
  EXPECT_EQ(info.topics.at("saegt/scout/state").first_seq, 0u);
  EXPECT_EQ(info.topics.at("saegt/scout/state").count, metrics["ticks"].get<std::uint64_t>() + 1);
  // The last certificate, a keyframe or a delta (the two topics share one seq, whose gaps the
  // loop above checked on the keyframe topic).
  std::uint64_t last_seq = info.topics.at("saegt/scout/safe_region").last_seq;
  if (info.topics.count("saegt/scout/safe_region_delta")) {
    last_seq = std::max(last_seq, info.topics.at("saegt/scout/safe_region_delta").last_seq);
  }
  EXPECT_EQ(last_seq + 1, metrics["time_steps"].get<std::uint64_t>());
  EXPECT_LT(info.file_bytes, info.payload_bytes / 2);
  std::cout << "paper_navigation_b: " << messages << " messages, " << info.file_bytes
            << " bytes for " << info.payload_bytes << " bytes of CDR\n";
}

}  // namespace
}  // namespace saegt::test
