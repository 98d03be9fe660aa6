// Benchmarks of the ground station in the Foxglove ecosystem:
//
//   GatewayLatency/n:<n>   what `saegt-gs serve` adds to a certificate's latency: this process
//                          writes a typical n-by-n certificate (insecure, one in flight), a
//                          Foxglove WebSocket client here (websocketpp, subprotocol
//                          foxglove.websocket.v1) subscribed through a `saegt-gs serve` child
//                          receives it; added = the client's wall clock at receipt minus the
//                          frame's timestamp (the gateway's DDS receive time, same host clock).
//                          Counters added_p50_ms, added_p99_ms, added_max_ms, added_over_1ms
//                          (the figure); dds_p50_ms, dds_p99_ms (the same samples' DDS hop,
//                          writer to the gateway's take: the paired baseline); e2e_p50_ms,
//                          e2e_p99_ms (writer to client); bytes.
//   McapWrite/n:<n>        the recorder's file writer: typical certificates into an MCAP file
//                          (zstd chunks); counters MB_per_s of CDR payload and file_to_payload.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <websocketpp/client.hpp>
#include <websocketpp/config/asio_no_tls_client.hpp>

#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "raw.hpp"
#include "recording.hpp"
#include "service.hpp"
#include "transport.hpp"
#include "typical_certificate.hpp"

namespace {

using namespace saegt;
using Clock = std::chrono::steady_clock;
using WsClient = websocketpp::client<websocketpp::config::asio_client>;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

std::string self_dir() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path();
}

// A Foxglove client: subscribes to one topic and hands over what it receives.
class FoxgloveClient {
 public:
  struct Got {
    std::uint64_t seq = 0;
    double added_ms = 0.0, e2e_ms = 0.0, dds_ms = 0.0;
  };

  FoxgloveClient(int port, std::string topic) : topic_(std::move(topic)) {
    c_.clear_access_channels(websocketpp::log::alevel::all);
    c_.clear_error_channels(websocketpp::log::elevel::all);
    c_.init_asio();
    c_.set_tcp_post_init_handler([this](websocketpp::connection_hdl h) {
      websocketpp::lib::error_code ec;
      auto con = c_.get_con_from_hdl(h, ec);
      websocketpp::lib::asio::error_code aec;
      if (con) con->get_socket().set_option(websocketpp::lib::asio::ip::tcp::no_delay(true), aec);
    });
    c_.set_message_handler(
        [this](websocketpp::connection_hdl h, WsClient::message_ptr m) { on_message(h, m); });
    websocketpp::lib::error_code ec;
    auto con = c_.get_connection("ws://127.0.0.1:" + std::to_string(port), ec);
    if (ec) throw std::runtime_error(ec.message());
    con->add_subprotocol("foxglove.websocket.v1");
    c_.connect(con);
    thread_ = std::thread([this] { c_.run(); });
  }
  ~FoxgloveClient() {
    c_.stop();
    if (thread_.joinable()) thread_.join();
  }
  bool subscribed(Clock::time_point deadline) {
    std::unique_lock<std::mutex> lock(m_);
    return cv_.wait_until(lock, deadline, [&] { return subscribed_; });
  }
  std::optional<Got> wait_for(std::uint64_t seq, Clock::time_point deadline) {
    std::unique_lock<std::mutex> lock(m_);
    if (!cv_.wait_until(lock, deadline, [&] { return last_.seq >= seq; })) return std::nullopt;
    return last_;
  }

 private:
  void on_message(websocketpp::connection_hdl h, WsClient::message_ptr m) {
    const std::string& p = m->get_payload();
    if (m->get_opcode() == websocketpp::frame::opcode::text) {
      const auto j = nlohmann::json::parse(p, nullptr, false);
      if (!j.is_object() || j.value("op", "") != "advertise") return;
      for (const auto& ch : j["channels"]) {
        if (ch["topic"] == topic_) {
          websocketpp::lib::error_code ec;
          c_.send(h,
                  nlohmann::json{{"op", "subscribe"},
                                 {"subscriptions", {{{"id", 1}, {"channelId", ch["id"]}}}}}
                      .dump(),
                  websocketpp::frame::opcode::text, ec);
          std::lock_guard<std::mutex> lock(m_);
          subscribed_ = true;
          cv_.notify_all();
        }
      }
      return;
    }
    if (p.size() < 13 || p[0] != 0x01) return;
    std::uint64_t ts = 0;
    for (int i = 0; i < 8; ++i)
      ts |= static_cast<std::uint64_t>(static_cast<unsigned char>(p[5 + i])) << (8 * i);
    const std::uint64_t wall = transport::wall_ns(), mono = transport::monotonic_ns();
    msg::SafeRegion r;
    if (!transport::from_cdr(p.substr(13), r)) return;
    std::lock_guard<std::mutex> lock(m_);
    last_.seq = r.header().seq();
    last_.added_ms = static_cast<double>(static_cast<std::int64_t>(wall - ts)) * 1e-6;
    last_.dds_ms =
        static_cast<double>(static_cast<std::int64_t>(ts - r.header().stamp_utc_ns())) * 1e-6;
    last_.e2e_ms =
        static_cast<double>(static_cast<std::int64_t>(mono - r.header().stamp_ns())) * 1e-6;
    cv_.notify_all();
  }

  std::string topic_;
  WsClient c_;
  std::thread thread_;
  std::mutex m_;
  std::condition_variable cv_;
  bool subscribed_ = false;
  Got last_;
};

void GatewayLatency(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  msg::SafeRegion cert = bench::typical_certificate(n);
  const std::string log = "/tmp/saegt_bench_gateway_" + std::to_string(::getpid()) + ".log";
  // The child's stdout is a pipe: the bench blocks on it until `serve` prints its port.
  int out[2];
  if (::pipe(out) != 0) {
    state.SkipWithError("pipe failed");
    return;
  }
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out[1], 1);
    ::dup2(fd, 2);
    ::close(out[0]);
    const std::string gs = self_dir() + "/saegt-gs";
    ::execl(gs.c_str(), gs.c_str(), "serve", "--port", "0", "--insecure", nullptr);
    ::_exit(127);
  }
  ::close(out[1]);
  auto stop_child = [&] {
    ::kill(pid, SIGTERM);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ::close(out[0]);
  };
  int port = 0;
  std::string printed;
  const auto port_deadline = Clock::now() + std::chrono::seconds(10);
  while (port == 0 && Clock::now() < port_deadline) {
    pollfd pfd{out[0], POLLIN, 0};
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(port_deadline - Clock::now()).count();
    if (::poll(&pfd, 1, static_cast<int>(std::max<long>(left, 0))) <= 0) break;
    char buf[256];
    const ssize_t got = ::read(out[0], buf, sizeof(buf));
    if (got <= 0) break;  // the child exited
    printed.append(buf, static_cast<std::size_t>(got));
    std::smatch m;
    if (std::regex_search(printed, m, std::regex("127\\.0\\.0\\.1:([0-9]+)"))) {
      port = std::stoi(m[1]);
    }
  }
  if (port == 0) {
    stop_child();
    state.SkipWithError("saegt-gs serve did not start");
    return;
  }
  transport::Participant p(transport::ParticipantOptions::named("bench-gateway-writer"));
  transport::Writer<msg::SafeRegion> w(p, "saegt/scout/safe_region", transport::Role::kCertificate);
  std::vector<double> added, e2e, dds;
  {
    FoxgloveClient client(port, "saegt/scout/safe_region");
    // The channel is advertised once the gateway has discovered the writer.
    std::uint64_t seq = 1;
    const auto until = Clock::now() + std::chrono::seconds(20);
    bool ready = false;
    while (!ready && Clock::now() < until) {
      cert.header(transport::make_header("bench/seed=1", seq, 0));
      w.write(cert);
      ready = client.subscribed(Clock::now() + std::chrono::milliseconds(200)) &&
              client.wait_for(seq, Clock::now() + std::chrono::milliseconds(500)).has_value();
      ++seq;
    }
    if (!ready) {
      stop_child();
      state.SkipWithError("the Foxglove client got no certificate within 20 s");
      return;
    }
    // A fixed publication schedule, 50 Hz at most (a scout publishes one certificate per time
    // step; the views rebuild at 5 Hz): the next certificate goes out at its slot, or at once
    // when the previous one took longer.
    auto slot = Clock::now();
    for (auto _ : state) {
      std::this_thread::sleep_until(slot);
      slot = std::max(slot + std::chrono::milliseconds(20), Clock::now());
      cert.header(transport::make_header("bench/seed=1", seq, 0));
      transport::seal(cert);
      w.write(cert);
      const auto got = client.wait_for(seq, Clock::now() + std::chrono::seconds(5));
      if (!got) {
        stop_child();
        state.SkipWithError("a certificate did not arrive within 5 s");
        return;
      }
      added.push_back(got->added_ms);
      e2e.push_back(got->e2e_ms);
      dds.push_back(got->dds_ms);
      ++seq;
    }
  }
  stop_child();
  if (std::getenv("SAEGT_BENCH_KEEP_LOG") == nullptr) std::filesystem::remove(log);
  state.counters["added_p50_ms"] = quantile(added, 0.5);
  state.counters["added_p99_ms"] = quantile(added, 0.99);
  state.counters["added_max_ms"] = quantile(added, 1.0);
  state.counters["added_over_1ms"] = static_cast<double>(
      std::count_if(added.begin(), added.end(), [](double a) { return a > 1.0; }));
  // The DDS hop of the same samples (writer to the gateway's take, wall clock): the paired
  // baseline that shows how much of a tail is the machine rather than the gateway.
  state.counters["dds_p50_ms"] = quantile(dds, 0.5);
  state.counters["dds_p99_ms"] = quantile(dds, 0.99);
  state.counters["e2e_p50_ms"] = quantile(e2e, 0.5);
  state.counters["e2e_p99_ms"] = quantile(e2e, 0.99);
  state.counters["bytes"] = static_cast<double>(transport::serialized_size(cert));
}
BENCHMARK(GatewayLatency)
    ->Arg(100)
    ->Arg(200)
    ->ArgName("n")
    ->Iterations(500)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void McapWrite(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  msg::SafeRegion cert = bench::typical_certificate(n);
  const std::string path = "/tmp/saegt_bench_" + std::to_string(::getpid()) + ".mcap";
  std::size_t payload = 0;
  std::uint64_t seq = 0;
  {
    recording::Recorder rec(path, {"bench/seed=1", "", "1", "bench"});
    for (auto _ : state) {
      ++seq;
      cert.header(transport::make_header("bench/seed=1", seq, seq * 1000000));
      transport::RawSample s;
      s.cdr = transport::to_cdr(cert);
      s.agent_id = "scout";
      s.seq = seq;
      payload += s.cdr.size();
      rec.add("saegt/scout/safe_region", "saegt::msg::SafeRegion", s, seq * 1000000);
    }
    rec.finish();
  }
  state.counters["MB_per_s"] =
      benchmark::Counter(static_cast<double>(payload) * 1e-6, benchmark::Counter::kIsRate);
  state.counters["file_to_payload"] =
      static_cast<double>(std::filesystem::file_size(path)) / static_cast<double>(payload);
  std::filesystem::remove(path);
}
BENCHMARK(McapWrite)->Arg(200)->ArgName("n")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
