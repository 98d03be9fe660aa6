// saegt-gs record / info / play: MCAP recordings of a mission over DDS (see commands.hpp).
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "log.hpp"
#include "notify.hpp"
#include "raw.hpp"
#include "recording.hpp"
#include "service.hpp"

namespace saegt::gs {

namespace {

using Clock = std::chrono::steady_clock;

bool is_saegt(const std::string& topic) {
  return topic.rfind("saegt/", 0) == 0;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

int record_mcap(const transport::ParticipantOptions& participant, const RecordOptions& o) {
  if (!o.scenario_file.empty() && !std::filesystem::is_regular_file(o.scenario_file)) {
    std::cerr << "saegt-gs: --scenario: got '" << o.scenario_file
              << "', expected a readable scenario file\n";
    return 2;
  }
  transport::Participant p(participant);
  recording::MissionInfo info;
  info.source = "dds domain " + std::to_string(p.domain());
  if (!o.scenario_file.empty()) info.scenario_text = read_text(o.scenario_file);
  std::unique_ptr<recording::Recorder> rec;
  try {
    rec = std::make_unique<recording::Recorder>(o.out, info);
  } catch (const std::exception& e) {
    std::cerr << "saegt-gs: --out: got '" << o.out << "', expected a writable path (" << e.what()
              << ")\n";
    return 2;
  }
  const std::set<std::string> wanted(o.topics.begin(), o.topics.end());
  std::map<std::string, std::unique_ptr<transport::RawReader>> readers;
  transport::WaitSet ws;
  std::vector<transport::RawSample> samples;
  const auto deadline = o.duration_s > 0
                            ? Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(o.duration_s))
                            : Clock::time_point::max();
  auto subscribe = [&](const std::string& topic, const std::string& type) {
    if (readers.count(topic) || !is_saegt(topic)) return;
    if (!wanted.empty() && !wanted.count(topic)) return;
    auto r = transport::make_raw_reader(p, topic, type);
    if (!r) return;  // not one of our types
    ws.attach(r->base());
    readers.emplace(topic, std::move(r));
  };
  // The usual agents' topics at once, so that their readers exist before the writers appear and
  // the recording starts with the mission's first samples; other topics as they are discovered.
  for (const char* agent : {"sim", "scout", "rover"}) {
    for (const char* name :
         {"state", "measurement", "cmd_vel", "status", "events", "safe_region", "safe_region_delta",
          "map", "frontier", "subgoal", "plan", "history"}) {
      const std::string topic = std::string("saegt/") + agent + "/" + name;
      subscribe(topic, type_of_topic(topic));
    }
  }
  subscribe("saegt/mission/goal", type_of_topic("saegt/mission/goal"));
  log::info("recording " + std::to_string(readers.size()) +
            " topics (and any other saegt topic discovered) on domain " +
            std::to_string(p.domain()) + " to " + o.out);
  notify::ready("recording to " + o.out);
  notify::Watchdog watchdog;
  auto next_scan = Clock::now();
  auto next_flush = Clock::now() + std::chrono::seconds(1);
  std::uint64_t gaps = 0;
  auto drain = [&] {
    for (auto& [topic, r] : readers) {
      samples.clear();
      r->take(samples);
      for (const auto& s : samples) {
        if (const auto missing = rec->add(topic, r->type_name(), s, s.receive_wall_ns)) {
          ++gaps;
          log::warn("gap on " + topic + ": " + std::to_string(missing) + " sample(s) before seq " +
                    std::to_string(s.seq));
        }
      }
    }
  };
  while (!transport::stop_requested() && Clock::now() < deadline) {
    if (Clock::now() >= next_scan) {
      for (const auto& t : p.discovered_topics()) subscribe(t.topic, t.type);
      next_scan = Clock::now() + std::chrono::milliseconds(100);
    }
    ws.wait(std::chrono::milliseconds(20));
    drain();
    watchdog.kick();
    if (Clock::now() >= next_flush) {
      rec->flush();  // a killed recorder loses at most the last second
      next_flush = Clock::now() + std::chrono::seconds(1);
    }
  }
  drain();
  rec->finish();
  log::info("recorded " + std::to_string(rec->messages()) + " samples of " +
            std::to_string(rec->topics().size()) + " topics to " + o.out + " (" +
            std::to_string(gaps) + " gaps)");
  return 0;
}

int info(const std::string& file) {
  try {
    const recording::FileInfo i = recording::inspect(file);
    std::cout << recording::describe(i);
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "saegt-gs: FILE: got '" << file << "', expected an MCAP file (" << e.what()
              << ")\n";
    return 2;
  }
}

int play(const transport::ParticipantOptions& participant, const PlayOptions& o) {
  std::vector<recording::Entry> entries;
  mcap::ReadReport report;
  try {
    entries = recording::read_entries(o.file, &report);
  } catch (const std::exception& e) {
    std::cerr << "saegt-gs: FILE: got '" << o.file << "', expected an MCAP file (" << e.what()
              << ")\n";
    return 2;
  }
  if (!report.complete) {
    std::cerr << "saegt-gs: " << o.file << " is incomplete (" << report.stopped_because
              << "); playing its " << entries.size() << " complete messages\n";
  }
  transport::ParticipantOptions po = participant;
  if (o.domain >= 0) po.domain = o.domain;
  transport::Participant p(po);
  // A live mission on this domain would take replayed samples for its own: look first.
  const auto look_until =
      Clock::now() + std::chrono::milliseconds(static_cast<long>(o.look_s * 1000));
  std::string live;
  while (live.empty() && Clock::now() < look_until && !transport::stop_requested()) {
    for (const auto& t : p.discovered_topics()) {
      if (is_saegt(t.topic)) live = t.topic;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!live.empty() && !o.force) {
    std::cerr << "saegt-gs: --domain: got " << p.domain() << ", where a live mission publishes "
              << live << "; expected a domain without one (or --force)\n";
    return 1;
  }
  std::map<std::string, std::unique_ptr<transport::RawWriter>> writers;
  for (const auto& e : entries) {
    if (writers.count(e.topic)) continue;
    auto w = transport::make_raw_writer(p, e.topic, e.type);
    if (!w) {
      std::cerr << "saegt-gs: skipping " << e.topic << ": type '" << e.type
                << "' is not a saegt::msg type\n";
    }
    writers.emplace(e.topic, std::move(w));
  }
  // Give readers that are already there the time to match before the first sample.
  const auto match_until =
      Clock::now() + std::chrono::milliseconds(static_cast<long>(o.match_s * 1000));
  while (Clock::now() < match_until && !transport::stop_requested()) {
    bool any = false;
    for (const auto& [t, w] : writers) any = any || (w && w->matched() > 0);
    if (any) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const auto start = Clock::now();
  const std::uint64_t t0 = entries.empty() ? 0 : entries.front().log_time_ns;
  long written = 0, refused = 0;
  for (const auto& e : entries) {
    if (transport::stop_requested()) break;
    auto& w = writers[e.topic];
    if (!w) continue;
    if (o.rate > 0 && e.log_time_ns > t0) {
      const double offset_s = static_cast<double>(e.log_time_ns - t0) * 1e-9 / o.rate;
      std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(
                                                std::chrono::duration<double>(offset_s)));
    }
    if (w->write(e.cdr)) {
      ++written;
    } else {
      ++refused;
    }
  }
  const auto linger_until =
      Clock::now() + std::chrono::milliseconds(static_cast<long>(o.linger_s * 1000));
  while (Clock::now() < linger_until && !transport::stop_requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::cerr << "saegt-gs: played " << written << " samples on " << writers.size()
            << " topics to domain " << p.domain() << " in "
            << std::chrono::duration<double>(Clock::now() - start).count() << " s";
  if (refused) std::cerr << " (" << refused << " did not decode and were skipped)";
  std::cerr << "\n";
  return 0;
}

}  // namespace saegt::gs
