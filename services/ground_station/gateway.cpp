// saegt-gs serve: a Foxglove WebSocket protocol v1 server in front of the mission's DDS topics
// (see commands.hpp). The only file that includes websocketpp's server (Boost.Asio).
//
// Threads: the caller's thread reads DDS (Role::kRecord readers) and builds frames; one Asio
// thread runs websocketpp. They share the channel table and the clients' queues under one mutex.
// Frames reach a client through its bounded queue, which only the Asio thread drains, sending
// while the connection buffers less than `buffered_limit` bytes: a slow client fills its queue
// and loses (and counts) frames, and never holds up DDS or the other clients.
#include <pthread.h>
#include <sched.h>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <deque>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "foxglove_views.hpp"
#include "idl_text.hpp"
#include "log.hpp"
#include "notify.hpp"
#include "raw.hpp"
#include "region_delta.hpp"
#include "saegt/core/error.hpp"
#include "service.hpp"
#include "version.hpp"

namespace saegt::gs {

namespace {

using nlohmann::json;
using Server = websocketpp::server<websocketpp::config::asio>;
using Clock = std::chrono::steady_clock;
constexpr const char* kSubprotocol = "foxglove.websocket.v1";

struct Frame {
  bool binary = false;
  std::shared_ptr<const std::string> bytes;
  std::uint64_t taken_monotonic_ns = 0;  // when DDS handed the sample over (0: not timed)
};

struct Channel {
  std::uint32_t id = 0;
  std::string topic, encoding, schema_name, schema_encoding;
  const std::string* schema = nullptr;
  bool advertised = false;
  // The latest payload per instance (agent, tile): sent to a new subscriber at once, as a
  // TRANSIENT_LOCAL reader would get it.
  std::map<std::string, std::shared_ptr<const std::string>> latest;
  json advertisement() const {
    return {{"id", id},
            {"topic", topic},
            {"encoding", encoding},
            {"schemaName", schema_name},
            {"schemaEncoding", schema_encoding},
            {"schema", *schema}};
  }
};

struct Client {
  std::map<std::uint32_t, std::uint32_t> subscriptions;  // subscription id -> channel id
  std::deque<Frame> queue;
  long dropped = 0, sent = 0;
};

std::string message_frame(std::uint32_t subscription, std::uint64_t stamp_ns,
                          const std::string& payload) {
  std::string f(1 + 4 + 8, '\0');
  f[0] = 0x01;
  for (int i = 0; i < 4; ++i) f[1 + i] = static_cast<char>((subscription >> (8 * i)) & 0xff);
  for (int i = 0; i < 8; ++i) f[5 + i] = static_cast<char>((stamp_ns >> (8 * i)) & 0xff);
  return f + payload;
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

class Gateway {
 public:
  explicit Gateway(const ServeOptions& o) : o_(o) {
    server_.clear_access_channels(websocketpp::log::alevel::all);
    server_.clear_error_channels(websocketpp::log::elevel::all);
    server_.set_error_channels(websocketpp::log::elevel::fatal);
    server_.init_asio();
    server_.set_reuse_addr(true);
    // No Nagle: small frames (statuses, states) would otherwise wait for the peer's delayed ACK
    // (40 ms on Linux) behind a large one.
    // (After accept: the socket-init handler runs before the socket is open.)
    server_.set_tcp_post_init_handler([this](websocketpp::connection_hdl h) {
      websocketpp::lib::error_code ec;
      auto con = server_.get_con_from_hdl(h, ec);
      websocketpp::lib::asio::error_code aec;
      if (!con) return;
      con->get_socket().set_option(websocketpp::lib::asio::ip::tcp::no_delay(true), aec);
      // The kernel's send buffer counts against the client's bound too (Linux doubles the value).
      const int sndbuf = static_cast<int>(std::min<std::size_t>(o_.buffered_limit / 2, 4u << 20));
      con->get_socket().set_option(websocketpp::lib::asio::socket_base::send_buffer_size(sndbuf),
                                   aec);
    });
    server_.set_validate_handler([this](websocketpp::connection_hdl h) { return validate(h); });
    server_.set_open_handler([this](websocketpp::connection_hdl h) { open(h); });
    server_.set_close_handler([this](websocketpp::connection_hdl h) { close(h); });
    server_.set_fail_handler([this](websocketpp::connection_hdl h) { close(h); });
    server_.set_message_handler(
        [this](websocketpp::connection_hdl h, Server::message_ptr m) { message(h, m); });
  }

  /// Binds and starts the Asio thread; returns the port bound.
  int start() {
    websocketpp::lib::asio::error_code aec;
    websocketpp::lib::error_code ec;
    const auto address = websocketpp::lib::asio::ip::make_address(o_.address, aec);
    if (aec) throw core::ConfigError("--address", "\"" + o_.address + "\"", "an IP address");
    server_.listen(
        websocketpp::lib::asio::ip::tcp::endpoint(address, static_cast<unsigned short>(o_.port)),
        ec);
    if (ec) {
      throw core::ConfigError("--port", std::to_string(o_.port),
                              "a free port on " + o_.address + " (" + ec.message() + ")");
    }
    server_.start_accept();
    const int port = server_.get_local_endpoint(aec).port();
    thread_ = std::thread([this] { server_.run(); });
    return port;
  }

  void stop() {
    websocketpp::lib::error_code ec;
    server_.stop_listening(ec);
    {
      std::lock_guard<std::mutex> lock(m_);
      for (auto& [h, c] : clients_) {
        server_.close(h, websocketpp::close::status::going_away, "server stopping", ec);
      }
    }
    // Give the closes a moment to go out, then stop the loop.
    const auto until = Clock::now() + std::chrono::milliseconds(500);
    while (Clock::now() < until) {
      {
        std::lock_guard<std::mutex> lock(m_);
        if (clients_.empty()) break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    server_.stop();
    if (thread_.joinable()) thread_.join();
  }

  /// A channel (raw or derived); advertised to every client when `advertise`.
  Channel& channel(const std::string& topic, const std::string& encoding,
                   const std::string& schema_name, const std::string& schema_encoding,
                   const std::string* schema, bool advertise) {
    std::lock_guard<std::mutex> lock(m_);
    auto it = by_topic_.find(topic);
    if (it == by_topic_.end()) {
      Channel c;
      c.id = next_channel_++;
      c.topic = topic;
      c.encoding = encoding;
      c.schema_name = schema_name;
      c.schema_encoding = schema_encoding;
      c.schema = schema;
      it = by_topic_.emplace(topic, c.id).first;
      channels_.emplace(c.id, std::move(c));
    }
    Channel& c = channels_.at(it->second);
    if (advertise && !c.advertised) advertise_locked(c);
    return c;
  }

  void advertise(const std::string& topic) {
    std::lock_guard<std::mutex> lock(m_);
    const auto it = by_topic_.find(topic);
    if (it != by_topic_.end() && !channels_.at(it->second).advertised) {
      advertise_locked(channels_.at(it->second));
    }
  }

  /// A new sample on `topic`: kept as its instance's latest, queued for every subscriber.
  void publish(const std::string& topic, const std::string& instance,
               std::shared_ptr<const std::string> payload, std::uint64_t stamp_ns,
               std::uint64_t taken_monotonic_ns) {
    {
      std::lock_guard<std::mutex> lock(m_);
      const auto it = by_topic_.find(topic);
      if (it == by_topic_.end()) return;
      Channel& c = channels_.at(it->second);
      if (!c.advertised) advertise_locked(c);
      c.latest[instance] = payload;
      for (auto& [h, client] : clients_) {
        for (const auto& [sub, ch] : client.subscriptions) {
          if (ch != c.id) continue;
          enqueue(
              client,
              {true, std::make_shared<const std::string>(message_frame(sub, stamp_ns, *payload)),
               taken_monotonic_ns});
        }
      }
    }
    post_flush();
  }

  bool has_subscribers(const std::string& topic) {
    std::lock_guard<std::mutex> lock(m_);
    const auto it = by_topic_.find(topic);
    if (it == by_topic_.end()) return false;
    for (const auto& [h, client] : clients_) {
      for (const auto& [sub, ch] : client.subscriptions) {
        if (ch == it->second) return true;
      }
    }
    return false;
  }

  void post_flush() {
    websocketpp::lib::asio::post(server_.get_io_service(), [this] { flush(); });
  }

  std::string report() {
    std::lock_guard<std::mutex> lock(m_);
    std::ostringstream out;
    out << "served " << clients_seen_ << " client(s): " << frames_sent_ << " frames sent, "
        << frames_dropped_ << " dropped (slow clients), " << bad_requests_
        << " bad requests; gateway latency (DDS take to WebSocket send) p50 "
        << percentile(latency_us_, 0.5) << " us, p99 " << percentile(latency_us_, 0.99)
        << " us over " << latency_us_.size() << " frames";
    return out.str();
  }

 private:
  bool validate(websocketpp::connection_hdl h) {
    auto con = server_.get_con_from_hdl(h);
    for (const std::string& p : con->get_requested_subprotocols()) {
      if (p == kSubprotocol) {
        con->select_subprotocol(kSubprotocol);
        return true;
      }
    }
    con->set_status(websocketpp::http::status_code::bad_request);
    return false;  // Foxglove clients ask for it; anything else is not one
  }

  void open(websocketpp::connection_hdl h) {
    {
      std::lock_guard<std::mutex> lock(m_);
      Client& c = clients_[h];
      ++clients_seen_;
      json info = {{"op", "serverInfo"},
                   {"name", "saegt-gs " + version::text()},
                   {"capabilities", json::array()},
                   {"supportedEncodings", json::array()},
                   {"metadata", {{"scout", o_.scout}}},
                   {"sessionId", std::to_string(transport::wall_ns())}};
      enqueue(c, text(info));
      json channels = json::array();
      for (const auto& [id, ch] : channels_) {
        if (ch.advertised) channels.push_back(ch.advertisement());
      }
      enqueue(c, text({{"op", "advertise"}, {"channels", channels}}));
    }
    flush();
  }

  void close(websocketpp::connection_hdl h) {
    std::lock_guard<std::mutex> lock(m_);
    clients_.erase(h);
  }

  void status(Client& c, int level, const std::string& message) {
    ++bad_requests_;
    enqueue(c, text({{"op", "status"}, {"level", level}, {"message", message}}));
  }

  void message(websocketpp::connection_hdl h, Server::message_ptr m) {
    {
      std::lock_guard<std::mutex> lock(m_);
      const auto it = clients_.find(h);
      if (it == clients_.end()) return;
      Client& c = it->second;
      if (m->get_opcode() != websocketpp::frame::opcode::text) {
        status(c, 2, "binary client messages are not supported (no client publishing)");
      } else {
        const json req = json::parse(m->get_payload(), nullptr, false);
        const std::string op = req.is_object() && req.contains("op") && req["op"].is_string()
                                   ? req["op"].get<std::string>()
                                   : std::string();
        if (op == "subscribe" && req.contains("subscriptions") && req["subscriptions"].is_array()) {
          for (const json& s : req["subscriptions"]) {
            if (!s.is_object() || !s.contains("id") || !s.contains("channelId") ||
                !s["id"].is_number_unsigned() || !s["channelId"].is_number_unsigned()) {
              status(c, 2, "subscribe: expected {id, channelId} with unsigned integers");
              continue;
            }
            const auto sub = s["id"].get<std::uint32_t>();
            const auto ch = s["channelId"].get<std::uint32_t>();
            const auto cit = channels_.find(ch);
            if (cit == channels_.end() || !cit->second.advertised) {
              status(c, 2, "subscribe: channelId " + std::to_string(ch) + " is not advertised");
              continue;
            }
            if (c.subscriptions.count(sub)) {
              status(c, 2, "subscribe: subscription id " + std::to_string(sub) + " is in use");
              continue;
            }
            c.subscriptions[sub] = ch;
            // The latest sample of each instance at once (transient-local semantics).
            for (const auto& [instance, payload] : cit->second.latest) {
              enqueue(c, {true,
                          std::make_shared<const std::string>(
                              message_frame(sub, transport::wall_ns(), *payload)),
                          0});
            }
          }
        } else if (op == "unsubscribe" && req.contains("subscriptionIds") &&
                   req["subscriptionIds"].is_array()) {
          for (const json& id : req["subscriptionIds"]) {
            if (id.is_number_unsigned()) c.subscriptions.erase(id.get<std::uint32_t>());
          }
        } else {
          status(c, 2,
                 "unsupported request: got op \"" + op +
                     "\", expected subscribe or unsubscribe (this server has no other capability)");
        }
      }
    }
    flush();
  }

  static Frame text(const json& j) {
    return {false, std::make_shared<const std::string>(j.dump()), 0};
  }

  void enqueue(Client& c, Frame f) {  // m_ held
    if (c.queue.size() >= o_.queue_limit) {
      ++c.dropped;
      ++frames_dropped_;
      return;
    }
    c.queue.push_back(std::move(f));
  }

  void advertise_locked(Channel& c) {  // m_ held
    c.advertised = true;
    const json a = {{"op", "advertise"}, {"channels", json::array({c.advertisement()})}};
    for (auto& [h, client] : clients_) enqueue(client, text(a));
  }

  // Runs on the Asio thread only.
  void flush() {
    std::lock_guard<std::mutex> lock(m_);
    for (auto& [h, c] : clients_) {
      websocketpp::lib::error_code ec;
      auto con = server_.get_con_from_hdl(h, ec);
      if (ec || !con) continue;
      while (!c.queue.empty() && con->get_buffered_amount() < o_.buffered_limit) {
        Frame& f = c.queue.front();
        ec = con->send(*f.bytes, f.binary ? websocketpp::frame::opcode::binary
                                          : websocketpp::frame::opcode::text);
        if (f.taken_monotonic_ns != 0 && latency_us_.size() < 1'000'000) {
          latency_us_.push_back(
              static_cast<double>(transport::monotonic_ns() - f.taken_monotonic_ns) * 1e-3);
        }
        c.queue.pop_front();
        ++c.sent;
        ++frames_sent_;
      }
    }
  }

  ServeOptions o_;
  Server server_;
  std::thread thread_;
  std::mutex m_;
  std::map<std::uint32_t, Channel> channels_;
  std::map<std::string, std::uint32_t> by_topic_;
  std::map<websocketpp::connection_hdl, Client, std::owner_less<websocketpp::connection_hdl>>
      clients_;
  std::uint32_t next_channel_ = 1;
  long clients_seen_ = 0, frames_sent_ = 0, frames_dropped_ = 0, bad_requests_ = 0;
  std::vector<double> latency_us_;
};

// What the view thread has still to look at: the latest of each map tile and of everything else
// (bounded by the number of tiles and agents however long the view thread waits for CPU).
struct PendingView {
  std::mutex m;
  std::map<std::uint32_t, msg::TraversabilityMap> tiles;
  std::optional<transport::RawSample> region, region_delta, frontier, subgoal;
  std::map<std::string, transport::RawSample> states, plans;
  bool any = false;
};

// Decodes and verifies what arrived for the derived channels and publishes a Grid and a
// SceneUpdate at most every `period_s`: off the DDS thread, so that certificate verification
// and building a grid never delay the raw samples.
void view_loop(Gateway& gw, PendingView& pending, const ServeOptions& o, std::atomic<bool>& stop,
               const std::string& grid_topic, const std::string& scene_topic, long& refused) {
  // Below the relay: SCHED_IDLE runs the views only on CPU time nothing else wants, so building
  // them never delays a raw sample (measured: bench_gateway GatewayLatency).
  sched_param idle{};
  ::pthread_setschedparam(::pthread_self(), SCHED_IDLE, &idle);
  MissionView view(o.footprint_radius_m);
  // The scout's keyframes and deltas, rebuilt into whole certificates (region_delta.hpp).
  transport::RegionAssembler assembler(nullptr, MissionView::kMaxCells);
  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.view_period_s));
  while (!stop) {
    std::this_thread::sleep_for(period);
    std::map<std::uint32_t, msg::TraversabilityMap> tiles;
    std::optional<transport::RawSample> region, region_delta, frontier, subgoal;
    std::map<std::string, transport::RawSample> states, plans;
    {
      std::lock_guard<std::mutex> lock(pending.m);
      if (!pending.any) continue;
      tiles.swap(pending.tiles);
      region.swap(pending.region);
      region_delta.swap(pending.region_delta);
      frontier.swap(pending.frontier);
      subgoal.swap(pending.subgoal);
      states.swap(pending.states);
      plans.swap(pending.plans);
      pending.any = false;
    }
    for (const auto& [id, t] : tiles) view.add(t);
    // The view verifies each certificate against itself (MissionView::add); what it refuses is
    // not drawn and, for a keyframe, not used as the base of deltas.
    std::vector<std::string> broken;
    const transport::AcceptRegion accept = [&](const msg::SafeRegion& m) {
      std::string why;
      if (view.add(m, why)) return true;
      broken.push_back("certificate seq " + std::to_string(m.header().seq()) + ": " + why);
      return false;
    };
    if (region) {
      msg::SafeRegion m;
      if (transport::from_cdr(region->cdr, m)) {
        assembler.add(m, accept, broken);
      } else {
        broken.push_back("certificate seq " + std::to_string(region->seq) + ": does not decode");
      }
    }
    if (region_delta) {
      msg::SafeRegionDelta m;
      if (transport::from_cdr(region_delta->cdr, m)) {
        assembler.add(m, accept, broken);
      } else {
        broken.push_back("certificate delta seq " + std::to_string(region_delta->seq) +
                         ": does not decode");
      }
    }
    for (const std::string& why : broken) {
      ++refused;
      log::warn("certificate not drawn: " + why);
    }
    msg::Frontier f;
    if (frontier && transport::from_cdr(frontier->cdr, f)) view.add(f);
    msg::Subgoal g;
    if (subgoal && transport::from_cdr(subgoal->cdr, g)) view.add(g);
    for (const auto& [agent, s] : states) {
      msg::AgentState m;
      if (transport::from_cdr(s.cdr, m)) view.add(m);
    }
    for (const auto& [agent, s] : plans) {
      msg::RoverPlan m;
      if (transport::from_cdr(s.cdr, m)) view.add(m);
    }
    const std::uint64_t now = transport::wall_ns();
    if (auto grid = view.grid_json(now)) {
      gw.publish(grid_topic, "", std::make_shared<const std::string>(grid->dump()), now, 0);
    }
    gw.publish(scene_topic, "", std::make_shared<const std::string>(view.scene_json(now).dump()),
               now, 0);
  }
}

}  // namespace

int serve(const transport::ParticipantOptions& participant, const ServeOptions& o) {
  transport::Participant p(participant);
  Gateway gw(o);
  const std::string grid_topic = "saegt/" + o.scout + "/viz/grid";
  const std::string scene_topic = "saegt/" + o.scout + "/viz/scene";
  gw.channel(grid_topic, "json", "foxglove.Grid", "jsonschema", &grid_json_schema(), true);
  gw.channel(scene_topic, "json", "foxglove.SceneUpdate", "jsonschema", &scene_update_json_schema(),
             true);
  static const std::string idl = msg::idl_text();

  std::map<std::string, std::unique_ptr<transport::RawReader>> readers;
  transport::WaitSet ws;
  auto subscribe = [&](const std::string& topic, const std::string& type, bool discovered) {
    if (topic.rfind("saegt/", 0) != 0) return;
    if (!readers.count(topic)) {
      auto r = transport::make_raw_reader(p, topic, type);
      if (!r) return;
      ws.attach(r->base());
      gw.channel(topic, "cdr", type, "omgidl", &idl, false);
      readers.emplace(topic, std::move(r));
    }
    if (discovered) gw.advertise(topic);
  };
  for (const std::string& agent : {std::string("sim"), o.scout, std::string("rover")}) {
    for (const char* name :
         {"state", "measurement", "cmd_vel", "status", "events", "safe_region", "safe_region_delta",
          "map", "frontier", "subgoal", "plan", "history"}) {
      const std::string topic = "saegt/" + agent + "/" + name;
      subscribe(topic, type_of_topic(topic), false);
    }
  }
  subscribe("saegt/mission/goal", type_of_topic("saegt/mission/goal"), false);
  const int port = gw.start();
  std::cout << "saegt-gs: Foxglove WebSocket server on ws://" << o.address << ":" << port
            << " (subprotocol foxglove.websocket.v1)" << std::endl;
  notify::ready("serving Foxglove WebSocket on " + o.address + ":" + std::to_string(port));
  notify::Watchdog watchdog;

  const auto deadline = o.duration_s > 0
                            ? Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(o.duration_s))
                            : Clock::time_point::max();
  PendingView pending;
  std::atomic<bool> stop_view{false};
  long refused = 0;
  std::thread viewer(
      [&] { view_loop(gw, pending, o, stop_view, grid_topic, scene_topic, refused); });
  auto next_scan = Clock::now();
  std::vector<transport::RawSample> samples;
  while (!transport::stop_requested() && Clock::now() < deadline) {
    if (Clock::now() >= next_scan) {
      for (const auto& t : p.discovered_topics()) subscribe(t.topic, t.type, true);
      next_scan = Clock::now() + std::chrono::milliseconds(200);
    }
    ws.wait(std::chrono::milliseconds(20));
    watchdog.kick();
    for (auto& [topic, r] : readers) {
      samples.clear();
      r->take(samples);
      const std::string& type = r->type_name();
      for (auto& s : samples) {
        std::string instance = s.agent_id;
        std::optional<msg::TraversabilityMap> tile;
        if (type == "saegt::msg::TraversabilityMap") {
          msg::TraversabilityMap m;
          if (!transport::from_cdr(s.cdr, m)) continue;  // cannot be relayed as what it claims
          instance += "/" + std::to_string(m.tile_id());
          if (m.agent_id() == o.scout) tile = std::move(m);
        }
        // The raw sample first: nothing the views do delays it.
        auto payload = std::make_shared<const std::string>(s.cdr);
        gw.publish(topic, instance, payload, s.receive_wall_ns, s.receive_monotonic_ns);
        std::lock_guard<std::mutex> lock(pending.m);
        const bool scouts = s.agent_id == o.scout;
        if (tile) {
          const std::uint32_t id = tile->tile_id();
          pending.tiles[id] = std::move(*tile);
        } else if (type == "saegt::msg::SafeRegion" && scouts) {
          pending.region = std::move(s);
        } else if (type == "saegt::msg::SafeRegionDelta" && scouts) {
          pending.region_delta = std::move(s);
        } else if (type == "saegt::msg::Frontier" && scouts) {
          pending.frontier = std::move(s);
        } else if (type == "saegt::msg::Subgoal" && scouts) {
          pending.subgoal = std::move(s);
        } else if (type == "saegt::msg::AgentState") {
          pending.states[s.agent_id] = std::move(s);
        } else if (type == "saegt::msg::RoverPlan") {
          pending.plans[s.agent_id] = std::move(s);
        } else {
          continue;
        }
        pending.any = true;
      }
    }
  }
  stop_view = true;
  viewer.join();
  gw.stop();
  log::info(gw.report());
  if (refused) log::warn(std::to_string(refused) + " certificate(s) refused and not drawn");
  return 0;
}

}  // namespace saegt::gs
