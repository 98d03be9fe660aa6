#include "scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <set>
#include <utility>

#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::scenario {

using core::ConfigError;
using core::format_number;
using core::Vec2;

namespace {

// A YAML node with its key path, for one-line errors "<file>: <path>: got X, expected Y".
class Node {
 public:
  Node(YAML::Node n, std::string path, const std::string* file)
      : n_(std::move(n)), path_(std::move(path)), file_(file) {}

  [[noreturn]] void fail(const std::string& expected) const {
    throw ConfigError(*file_ + ": " + path_, describe(), expected);
  }
  std::string describe() const {
    if (!n_ || n_.IsNull()) return "nothing";
    if (n_.IsScalar()) return "\"" + n_.Scalar() + "\"";
    if (n_.IsSequence()) return "a list of " + std::to_string(n_.size());
    return "a mapping";
  }
  bool present() const { return n_ && !n_.IsNull(); }
  bool is_null() const { return n_ && n_.IsNull(); }
  Node at(const std::string& key) const {
    expect_map();
    Node child(n_[key], path_.empty() ? key : path_ + "." + key, file_);
    if (!n_[key]) child.fail("a value (missing key)");
    return child;
  }
  std::optional<Node> find(const std::string& key) const {
    expect_map();
    if (!n_[key]) return std::nullopt;
    return Node(n_[key], path_.empty() ? key : path_ + "." + key, file_);
  }
  Node operator[](std::size_t i) const {
    return Node(n_[i], path_ + "[" + std::to_string(i) + "]", file_);
  }
  std::size_t size() const { return n_.size(); }
  void expect_map(std::initializer_list<const char*> keys = {}) const {
    if (!n_ || !n_.IsMap()) fail("a mapping");
    if (keys.size() == 0) return;
    for (const auto& kv : n_) {
      const std::string k = kv.first.Scalar();
      if (std::none_of(keys.begin(), keys.end(), [&](const char* a) { return k == a; })) {
        std::string names;
        for (const char* a : keys) names += (names.empty() ? "" : ", ") + std::string(a);
        Node(kv.second, path_.empty() ? k : path_ + "." + k, file_)
            .fail("no such key (known: " + names + ")");
      }
    }
  }
  void expect_list(long n = -1) const {
    if (!n_ || !n_.IsSequence() || (n >= 0 && static_cast<long>(n_.size()) != n)) {
      fail(n >= 0 ? "a list of " + std::to_string(n) + " numbers" : "a list");
    }
  }
  double number() const {
    if (!n_ || !n_.IsScalar()) fail("a number");
    try {
      const double v = n_.as<double>();
      if (!std::isfinite(v)) fail("a finite number");
      return v;
    } catch (const YAML::Exception&) {
      fail("a number");
    }
  }
  double number(double lo, double hi, const std::string& expected) const {
    const double v = number();
    if (!(v >= lo && v <= hi)) fail(expected);
    return v;
  }
  long integer(long lo, long hi) const {
    const double v = number();
    if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi)) {
      fail("an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return static_cast<long>(v);
  }
  /// An integer representable as int (its range is the parameter's validate()).
  int int32() const {
    return static_cast<int>(
        integer(std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
  }
  /// An integer representable as a 64-bit long (within +-2^53, exactly as a double).
  long int64() const { return integer(-(1L << 53), 1L << 53); }
  bool boolean() const {
    if (!n_ || !n_.IsScalar()) fail("true or false");
    try {
      return n_.as<bool>();
    } catch (const YAML::Exception&) {
      fail("true or false");
    }
  }
  std::string text() const {
    if (!n_ || !n_.IsScalar()) fail("a string");
    return n_.Scalar();
  }
  std::string choice(std::initializer_list<const char*> choices) const {
    const std::string s = n_ && n_.IsScalar() ? n_.Scalar() : std::string();
    for (const char* c : choices) {
      if (s == c) return s;
    }
    std::string names;
    for (const char* c : choices) names += (names.empty() ? "" : " | ") + std::string(c);
    fail("one of " + names);
  }
  Vec2 point() const {
    expect_list(2);
    return {(*this)[0].number(), (*this)[1].number()};
  }
  std::pair<double, double> range() const {
    expect_list(2);
    const double a = (*this)[0].number(), b = (*this)[1].number();
    if (a > b) fail("[low, high] with low <= high");
    return {a, b};
  }
  const std::string& path() const { return path_; }

 private:
  YAML::Node n_;
  std::string path_;
  const std::string* file_;
};

// Every mapping of the document, recursively: a key given twice is an error (yaml-cpp keeps both
// pairs and lookups see only the first, so the second would be ignored silently).
// Nesting is bounded (a scenario is at most a few levels deep; an alias that contains itself
// would be infinite).
void reject_duplicate_keys(const YAML::Node& n, const std::string& path, const std::string& file,
                           int depth = 0) {
  constexpr int kMaxDepth = 32;
  if (depth > kMaxDepth) {
    throw ConfigError(file + ": " + (path.empty() ? std::string("document") : path),
                      "nesting deeper than " + std::to_string(kMaxDepth) + " levels",
                      "a scenario mapping a few levels deep");
  }
  if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) {
      reject_duplicate_keys(n[i], path + "[" + std::to_string(i) + "]", file, depth + 1);
    }
    return;
  }
  if (!n.IsMap()) return;
  std::set<std::string> seen;
  for (const auto& kv : n) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
    const std::string at = path.empty() ? k : path + "." + k;
    if (!seen.insert(k).second) {
      throw ConfigError(file + ": " + at, "a second value", "each key once (duplicate key)");
    }
    reject_duplicate_keys(kv.second, at, file, depth + 1);
  }
}

std::string dir_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

std::string resolve(const std::string& base_dir, const std::string& p) {
  return !p.empty() && p[0] == '/' ? p : base_dir + "/" + p;
}

// `dem_nodata`: a DEM's traversability where its elevation is unknown (checked against h later).
std::shared_ptr<const sim::TerrainField> load_terrain(const Node& t, const core::GridParams& g,
                                                      const std::string& file,
                                                      std::optional<double>& dem_nodata) {
  const std::string type = t.at("type").choice({"features", "image", "csv", "dem"});
  const sim::Rect domain{g.origin,
                         {g.origin.x + g.nx * g.resolution, g.origin.y + g.ny * g.resolution}};
  if (type == "image") {
    t.expect_map({"type", "yaml"});
    return sim::load_terrain_image(resolve(dir_of(file), t.at("yaml").text()));
  }
  if (type == "dem") {
    t.expect_map({"type", "file", "band", "origin", "traversability"});
    sim::DemSource d;
    d.file = resolve(dir_of(file), t.at("file").text());
    if (auto b = t.find("band")) d.band = static_cast<int>(b->integer(1, 65535));
    if (auto o = t.find("origin")) d.origin = o->point();
    if (auto tr = t.find("traversability")) {
      tr->expect_map({"base", "per_degree", "per_metre", "floor", "nodata", "max_gradient"});
      sim::DemTraversability& x = d.traversability;
      if (auto v = tr->find("base")) x.base = v->number();
      if (auto v = tr->find("per_degree")) {
        x.per_degree = v->number(0.0, 1e12, "a number >= 0 (units of f per degree of slope)");
      }
      if (auto v = tr->find("per_metre")) {
        x.per_metre = v->number(0.0, 1e12, "a number >= 0 (units of f per metre of roughness)");
      }
      if (auto v = tr->find("floor")) x.floor = v->number();
      if (auto v = tr->find("nodata")) x.nodata = v->number();
      if (auto v = tr->find("max_gradient")) {
        x.max_gradient = v->number(1e-9, 1e12, "a number > 0 (units of f per metre)");
      }
    }
    dem_nodata = d.traversability.nodata;
    return sim::load_terrain_dem(d);
  }
  if (type == "csv") {
    t.expect_map({"type", "file", "resolution", "origin"});
    const double res = t.at("resolution").number(1e-9, 1e9, "a resolution > 0 (metres)");
    const Vec2 origin = t.find("origin") ? t.at("origin").point() : Vec2{0, 0};
    return sim::load_terrain_csv(resolve(dir_of(file), t.at("file").text()), res, origin);
  }
  t.expect_map({"type", "base", "bumps", "ridges", "random_bumps"});
  const double base = t.at("base").number();
  std::vector<sim::FeatureField::Bump> bumps;
  std::vector<sim::FeatureField::Ridge> ridges;
  if (auto b = t.find("bumps")) {
    b->expect_list();
    for (std::size_t i = 0; i < b->size(); ++i) {
      const Node e = (*b)[i];
      e.expect_map({"centre", "amplitude", "width"});
      // Widths are FeatureField's to check (terrain.bumps[i].width).
      bumps.push_back({e.at("centre").point(), e.at("amplitude").number(), e.at("width").number()});
    }
  }
  if (auto r = t.find("ridges")) {
    r->expect_list();
    for (std::size_t i = 0; i < r->size(); ++i) {
      const Node e = (*r)[i];
      e.expect_map({"from", "to", "amplitude", "width"});
      ridges.push_back({e.at("from").point(), e.at("to").point(), e.at("amplitude").number(),
                        e.at("width").number()});
    }
  }
  if (auto rb = t.find("random_bumps")) {
    rb->expect_map({"count", "amplitude", "width", "seed"});
    const long count = rb->at("count").integer(0, 100000);
    const auto [a0, a1] = rb->at("amplitude").range();
    const auto [w0, w1] = rb->at("width").range();
    if (w0 <= 0.0) rb->at("width").fail("widths > 0 (metres)");
    std::mt19937_64 rng(static_cast<std::uint64_t>(rb->at("seed").integer(0, 1L << 62)));
    std::uniform_real_distribution<double> ux(domain.min.x, domain.max.x),
        uy(domain.min.y, domain.max.y);
    std::uniform_real_distribution<double> ua(a0, a1), uw(w0, w1);
    for (long i = 0; i < count; ++i) bumps.push_back({{ux(rng), uy(rng)}, ua(rng), uw(rng)});
  }
  return std::make_shared<sim::FeatureField>(base, std::move(bumps), std::move(ridges), domain);
}

}  // namespace

void PassCriteria::validate() const {
  for (const auto& [v, key] : {std::pair{max_unsafe_steps, "pass.max_unsafe_steps"},
                               {max_uncertified_steps, "pass.max_uncertified_steps"},
                               {max_false_safe_cells, "pass.max_false_safe_cells"},
                               {max_rover_unsafe_steps, "pass.max_rover_unsafe_steps"},
                               {max_contacts, "pass.max_contacts"}}) {
    SAEGT_THROW_UNLESS(v >= 0, key, std::to_string(v), "an integer >= 0");
  }
  if (max_iterations) {
    SAEGT_THROW_UNLESS(*max_iterations >= 1, "pass.max_iterations", std::to_string(*max_iterations),
                       "an integer >= 1");
  }
  SAEGT_THROW_UNLESS(min_certified_fraction >= 0.0 && min_certified_fraction <= 1.0,
                     "pass.min_certified_fraction", format_number(min_certified_fraction),
                     "a fraction in [0, 1]");
}

namespace {

// The algorithm's keys by their path in a scenario file (the structs name them relative to
// themselves, as `saegt replay` does).
std::string scenario_key(const std::string& key) {
  if (key == "gp.truncation_tolerance") return "saegt.truncation_tolerance";
  if (key == "geometry.simplify_tolerance") return "mission.simplify_tolerance";
  if (key == "beta" || key == "L" || key == "h" || key == "n_frontier" ||
      key.rfind("kernel.", 0) == 0) {
    return "saegt." + key;
  }
  return key;
}

}  // namespace

void Scenario::validate() const {
  grid.validate();
  SAEGT_THROW_UNLESS(std::isfinite(initial_safe_radius) && initial_safe_radius >= 0.0,
                     "initial_safe.radius", format_number(initial_safe_radius),
                     "a radius >= 0 (metres)");
  SAEGT_THROW_UNLESS(std::isfinite(lipschitz_margin) && lipschitz_margin > 0.0,
                     "saegt.lipschitz_margin", format_number(lipschitz_margin), "a factor > 0");
  SAEGT_THROW_UNLESS(std::isfinite(sensor_noise) && sensor_noise >= 0.0, "sensor.noise",
                     format_number(sensor_noise), "a number >= 0");
  SAEGT_THROW_UNLESS(bootstrap_measurements >= 0 && bootstrap_measurements <= 100000,
                     "sensor.bootstrap", std::to_string(bootstrap_measurements),
                     "an integer in [0, 100000]");
  SAEGT_THROW_UNLESS(std::isfinite(control_dt) && control_dt >= 1e-4 && control_dt <= 100.0,
                     "mission.control_dt", format_number(control_dt), "a period in [1e-4, 100] s");
  SAEGT_THROW_UNLESS(std::isfinite(max_sim_time) && max_sim_time >= 1.0, "mission.max_sim_time",
                     format_number(max_sim_time), "seconds >= 1");
  pass.validate();
  try {
    scout.validate();
    scout.region.validate_params();
  } catch (const ConfigError& e) {
    throw e.with_key(scenario_key(e.key()));
  }
  for (std::size_t i = 0; i < more_scouts.size(); ++i) {
    try {
      more_scouts[i].params.validate();
    } catch (const ConfigError& e) {
      const std::string key = e.key().rfind("scout.", 0) == 0
                                  ? "scouts[" + std::to_string(i + 1) + "]." + e.key().substr(6)
                                  : scenario_key(e.key());
      throw e.with_key(key);
    }
  }
  if (rover) rover->validate();
  for (const FleetRover& r : more_rovers) r.params.validate();
  SAEGT_THROW_UNLESS(more_rovers.empty() || rover, "rovers", std::to_string(more_rovers.size()),
                     "a first rover before the others");
}

std::size_t Scenario::scout_index(const std::string& agent, const std::string& option) const {
  if (scout_count() == 1) return 0;
  std::string ids;
  for (std::size_t i = 0; i < scout_count(); ++i) {
    if (scout_name(i) == agent) return i;
    ids += (i ? ", " : "") + scout_name(i);
  }
  throw ConfigError(option, "\"" + agent + "\"", "one of the scenario's scouts (" + ids + ")");
}

std::size_t Scenario::rover_index(const std::string& agent, const std::string& option) const {
  SAEGT_THROW_UNLESS(rover_count() > 0, option, "\"" + agent + "\"",
                     "a scenario with a rover (this one has none)");
  if (rover_count() == 1) return 0;
  std::string ids;
  for (std::size_t j = 0; j < rover_count(); ++j) {
    if (rover_name(j) == agent) return j;
    ids += (j ? ", " : "") + rover_name(j);
  }
  throw ConfigError(option, "\"" + agent + "\"", "one of the scenario's rovers (" + ids + ")");
}

Scenario load_scenario(const std::string& path, std::optional<std::uint64_t> seed) {
  YAML::Node doc;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw ConfigError(path,
                      std::filesystem::exists(path, ec) ? "not a regular file" : "no such file",
                      "a readable scenario YAML file");
  }
  try {
    doc = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path, "an unreadable file", "a readable scenario YAML file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " +
                      e.msg);
  }
  reject_duplicate_keys(doc, "", path);
  Scenario s;
  s.source = path;
  const Node root(doc, "", &s.source);
  root.expect_map({"name", "description", "seed", "grid", "terrain", "scout", "scouts",
                   "initial_safe", "goal", "saegt", "sensor", "mission", "pass", "rover", "rovers",
                   "fleet"});
  s.name = root.at("name").text();
  if (auto d = root.find("description")) s.description = d->text();
  s.seed = static_cast<std::uint64_t>(root.at("seed").integer(0, 1L << 62));
  if (seed) s.seed = *seed;

  const Node g = root.at("grid");
  g.expect_map({"nx", "ny", "resolution", "origin"});
  s.grid.nx = g.at("nx").int32();
  s.grid.ny = g.at("ny").int32();
  s.grid.resolution = g.at("resolution").number();
  if (auto o = g.find("origin")) s.grid.origin = o->point();
  try {
    s.grid.validate();  // before the grid is used
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  }
  const core::Grid grid(s.grid);

  std::optional<double> dem_nodata;
  try {
    s.terrain = load_terrain(root.at("terrain"), s.grid, path, dem_nodata);
  } catch (const ConfigError& e) {
    // The field's own checks name their key without the file.
    const std::string what = e.what();
    throw what.rfind(path + ": ", 0) == 0 ? e : ConfigError(path + ": " + what);
  }

  // The scouts: `scout:` (one) or `scouts:` (a fleet, each entry with an id).
  const auto scouts_node = root.find("scouts");
  if (scouts_node && root.find("scout")) {
    root.at("scout").fail("no `scout:` next to `scouts:` (a fleet lists every scout in scouts)");
  }
  std::vector<Node> scout_nodes;
  if (scouts_node) {
    scouts_node->expect_list();
    if (scouts_node->size() < 1 || scouts_node->size() > 32) {
      scouts_node->fail("a list of 1 to 32 scouts");
    }
    for (std::size_t i = 0; i < scouts_node->size(); ++i) scout_nodes.push_back((*scouts_node)[i]);
  } else {
    scout_nodes.push_back(root.at("scout"));
  }
  std::vector<std::string> ids;
  const auto agent_id = [&ids](const Node& entry) {
    const Node id = entry.at("id");
    const std::string v = id.text();
    const bool ok = !v.empty() && v.size() <= 32 && std::all_of(v.begin(), v.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    });
    if (!ok) id.fail("an id of 1 to 32 letters, digits, '_' or '-'");
    if (std::find(ids.begin(), ids.end(), v) != ids.end()) {
      id.fail("an id no other scout or rover has");
    }
    ids.push_back(v);
    return v;
  };
  // An entry's own keys; the rest of a scout's parameters are the first scout's.
  const auto scout_entry = [&](const Node& sc, mission::ScoutParams& p, Vec2& start_out) {
    if (scouts_node) {
      sc.expect_map({"id", "start", "speed", "body_radius", "agent_margin", "goal", "waypoints"});
    } else {
      sc.expect_map({"start", "speed", "body_radius", "agent_margin"});
    }
    if (auto v = sc.find("agent_margin")) p.agent_margin = v->number(0.0, 5.0, "metres in [0, 5]");
    if (auto v = sc.find("body_radius")) p.body_radius = v->number(0.0, 5.0, "metres in [0, 5]");
    const Vec2 start = sc.at("start").point();
    const auto start_cell = grid.cell_of(start);
    if (!start_cell) sc.at("start").fail("a point inside the grid");
    start_out = grid.centre(*start_cell);
    p.speed = sc.at("speed").number();
    if (auto gl = sc.find("goal")) {  // absent: the mission goal; null: goal-free
      p.explorer.goal.reset();
      if (gl->present()) {
        p.explorer.goal = gl->point();
        if (!grid.cell_of(*p.explorer.goal)) gl->fail("a point inside the grid, or null");
      }
    }
    if (auto w = sc.find("waypoints")) {
      w->expect_list();
      p.waypoints.clear();
      for (std::size_t i = 0; i < w->size(); ++i) {
        const Node wi = (*w)[i];
        p.waypoints.push_back(wi.point());
        if (!grid.cell_of(p.waypoints.back())) wi.fail("a point inside the grid");
      }
    }
  };
  if (scouts_node) s.scout_id = agent_id(scout_nodes[0]);

  explore::ExplorerParams& ep = s.scout.explorer;
  if (auto goal = root.find("goal"); goal && goal->present()) {
    ep.goal = goal->point();
    if (!grid.cell_of(*ep.goal)) goal->fail("a point inside the grid, or null");
  } else if (!goal && !scouts_node) {
    root.at("goal");  // required (null for goal-free); a fleet's scouts may name their own
  }
  const std::optional<Vec2> mission_goal = ep.goal;
  scout_entry(scout_nodes[0], s.scout, s.scout_start);
  s.scout_body_radius = s.scout.body_radius;
  std::vector<Vec2> starts{s.scout_start};
  for (std::size_t i = 1; i < scout_nodes.size(); ++i) {
    FleetScout f;
    f.id = agent_id(scout_nodes[i]);
    f.params.explorer.goal = mission_goal;
    scout_entry(scout_nodes[i], f.params, f.start);
    starts.push_back(f.start);
    s.more_scouts.push_back(std::move(f));
  }

  // The rovers: `rover:` (one) or `rovers:` (a fleet, each entry with an id and its goal).
  const auto rovers_node = root.find("rovers");
  if (rovers_node && root.find("rover")) {
    root.at("rover").fail("no `rover:` next to `rovers:` (a fleet lists every rover in rovers)");
  }
  std::vector<Node> rover_nodes;
  if (rovers_node) {
    rovers_node->expect_list();
    if (rovers_node->size() < 1 || rovers_node->size() > 32) {
      rovers_node->fail("a list of 1 to 32 rovers");
    }
    for (std::size_t i = 0; i < rovers_node->size(); ++i) rover_nodes.push_back((*rovers_node)[i]);
  } else if (auto rv = root.find("rover")) {
    rover_nodes.push_back(*rv);
  }
  double clearance = 0.0;
  for (std::size_t j = 0; j < rover_nodes.size(); ++j) {
    const Node& rv = rover_nodes[j];
    if (rovers_node) {
      rv.expect_map({"id", "start", "heading", "goal", "radius", "margin", "speed", "turn_rate",
                     "turning_radius", "planner", "plan_time", "plan_iterations",
                     "approach_nearest", "stale_after", "goal_tolerance", "lookahead",
                     "agent_margin"});
    } else {
      rv.expect_map({"start", "heading", "goal", "radius", "margin", "speed", "turn_rate",
                     "turning_radius", "planner", "plan_time", "plan_iterations",
                     "approach_nearest", "stale_after", "goal_tolerance", "lookahead",
                     "agent_margin"});
    }
    const std::string id = rovers_node ? agent_id(rv) : std::string("rover");
    mission::RoverParams r;
    r.start = rv.at("start").point();
    if (!grid.cell_of(r.start)) rv.at("start").fail("a point inside the grid");
    if (auto v = rv.find("heading")) r.start_heading = v->number();
    if (auto v = rv.find("goal"); v && v->present()) {
      r.goal = v->point();
      if (!grid.cell_of(r.goal)) v->fail("a point inside the grid");
      // By default the one scout explores towards the one rover's goal.
      if (!ep.goal && !scouts_node && !rovers_node) ep.goal = r.goal;
    } else if (mission_goal) {
      r.goal = *mission_goal;
    } else {
      rv.at("goal").fail("a point inside the grid (there is no mission goal)");
    }
    // Numbers only here: their ranges are RoverParams::validate()'s (one place, below).
    if (auto v = rv.find("radius")) r.radius = v->number();
    if (auto v = rv.find("margin")) r.margin = v->number();
    if (auto v = rv.find("speed")) r.tracker.speed = v->number();
    if (auto v = rv.find("turn_rate")) r.tracker.turn_rate = v->number();
    if (auto v = rv.find("turning_radius")) {
      r.planner.turning_radius = r.tracker.turning_radius = v->number();
    }
    if (auto v = rv.find("lookahead")) r.tracker.lookahead = v->number();
    if (auto v = rv.find("agent_margin")) r.agent_margin = v->number();
    if (auto v = rv.find("planner")) {
      r.planner.planner = planning::planner_from_string(v->choice(
          {"exact", "rrt_connect", "rrt_star", "informed_rrt_star", "prm_star", "bit_star"}));
    }
    if (auto v = rv.find("plan_time")) r.planner.time_budget_s = v->number();
    if (auto v = rv.find("plan_iterations")) r.planner.max_iterations = v->int32();
    if (auto v = rv.find("approach_nearest")) r.approach_nearest = v->boolean();
    if (auto v = rv.find("stale_after")) r.stale_after_s = v->number();
    if (auto v = rv.find("goal_tolerance")) r.goal_tolerance = v->number();
    r.planner.seed = s.seed + j;
    clearance = std::max(clearance, r.radius + r.margin);
    const std::string where = rovers_node ? "rovers[" + std::to_string(j) + "]." : "rover.";
    try {
      r.validate();
    } catch (const ConfigError& e) {
      const std::string key = e.key().rfind("rover.", 0) == 0 ? e.key().substr(6) : e.key();
      throw ConfigError(path + ": " + (e.key().empty() ? e : e.with_key(where + key)).what());
    }
    if (j == 0) {
      s.rover = r;
      if (rovers_node) s.rover_id = id;
    } else {
      s.more_rovers.push_back({id, r});
    }
  }
  // S_0: the discs around the landing sites (every scout's start; in a fleet every rover's too).
  s.landing_sites = starts;
  if (scouts_node || rovers_node) {
    s.landing_sites.push_back(s.rover ? s.rover->start : s.scout_start);
    if (!s.rover) s.landing_sites.pop_back();
    for (const FleetRover& r : s.more_rovers) s.landing_sites.push_back(r.params.start);
  }
  const Node s0 = root.at("initial_safe");
  s0.expect_map({"radius"});
  s.initial_safe_radius = s0.at("radius").number();
  for (core::CellIndex k = 0; k < grid.size(); ++k) {
    for (const Vec2& st : s.landing_sites) {
      if ((grid.centre(k) - st).norm() <= s.initial_safe_radius) {
        s.initial_safe.push_back(k);
        break;
      }
    }
  }
  // The scouts certify room for the largest rover footprint around their goals and waypoints
  // before they stop.
  s.scout.goal_clearance = clearance;
  for (FleetScout& f : s.more_scouts) f.params.goal_clearance = clearance;
  // One scout and one rover with a mission goal of its own: the scout certifies room at the
  // rover's goal on its way (a waypoint) and walks on to its goal, out of the rover's way.
  if (!scouts_node && !rovers_node && s.rover && ep.goal && !(*ep.goal == s.rover->goal)) {
    s.scout.waypoints = {s.rover->goal};
  }

  if (auto fl = root.find("fleet")) {
    fl->expect_map({"subgoal_spacing"});
    if (auto v = fl->find("subgoal_spacing")) {
      s.scout.subgoal_spacing_cells = v->number(0.0, 1000.0, "cells in [0, 1000]");
    }
  }

  const Node sa = root.at("saegt");
  sa.expect_map({"beta", "beta_convention", "L", "lipschitz_margin", "h", "n_frontier",
                 "safe_update", "kernel", "truncation_tolerance"});
  const Node beta = sa.at("beta");
  ep.safety.beta = beta.number();
  if (!(ep.safety.beta > 0.0)) {
    beta.fail("a confidence scaling > 0 (beta = 0 would certify on the GP mean alone)");
  }
  if (auto bc = sa.find("beta_convention")) {
    ep.safety.beta_convention = bc->choice({"sqrt", "linear"}) == "sqrt"
                                    ? safety::BetaConvention::kSqrt
                                    : safety::BetaConvention::kLinear;
  }
  ep.safety.h = sa.at("h").number();
  if (dem_nodata && !(*dem_nodata < ep.safety.h)) {
    const Node terrain = root.at("terrain");
    const auto tr = terrain.find("traversability");
    const auto nd = tr ? tr->find("nodata") : std::nullopt;
    (nd ? *nd : terrain)
        .fail("a DEM nodata traversability below saegt.h = " + core::format_number(ep.safety.h) +
              " (ground of unknown shape must never be certified)");
  }
  const Node Lnode = sa.at("L");
  const bool auto_L = Lnode.present() && Lnode.describe() == "\"auto\"";
  if (auto m = sa.find("lipschitz_margin")) {
    s.lipschitz_margin = m->number();
    if (auto_L && !(s.lipschitz_margin >= 1.0)) {
      m->fail(
          "a factor >= 1 with L: auto (below 1, L would be smaller than the terrain's proven "
          "bound and the certificate unsound)");
    }
  }
  if (auto_L) {
    ep.safety.lipschitz = s.lipschitz_margin * s.terrain->lipschitz_bound();
  } else {
    ep.safety.lipschitz = Lnode.number() * s.lipschitz_margin;
  }
  const Node nf = sa.at("n_frontier");
  ep.n_frontier = nf.int32();
  const bool any_goal =
      ep.goal || std::any_of(s.more_scouts.begin(), s.more_scouts.end(), [](const FleetScout& f) {
        return f.params.explorer.goal.has_value();
      });
  if (any_goal && ep.n_frontier < 1) {
    // The subgoal is chosen among the n_frontier frontier cells nearest the goal: none, ever.
    nf.fail("an integer >= 1 with a goal (0 leaves no frontier cell to choose a subgoal from)");
  }
  if (auto su = sa.find("safe_update")) {
    ep.safety.safe_update = su->choice({"one_hop", "closure"}) == "one_hop"
                                ? safety::SafeUpdate::kOneHop
                                : safety::SafeUpdate::kClosure;
  }
  if (auto tt = sa.find("truncation_tolerance")) {
    ep.gp.truncation_tolerance = tt->number();
  }

  const Node se = root.at("sensor");
  se.expect_map({"noise", "mode", "footstep_length", "bootstrap"});
  s.sensor_noise = se.at("noise").number();
  if (auto m = se.find("mode")) {
    s.scout.measurement = m->choice({"subgoal", "footstep"}) == "subgoal"
                              ? mission::MeasurementMode::kSubgoal
                              : mission::MeasurementMode::kFootstep;
  }
  if (auto f = se.find("footstep_length")) {
    s.scout.footstep_length = f->number();
  }
  if (auto b = se.find("bootstrap")) s.bootstrap_measurements = b->int32();

  const Node k = sa.at("kernel");
  k.expect_map({"sigma_f", "lengthscale", "sigma_noise", "prior_mean", "jitter"});
  ep.gp.kernel.sigma_f = k.at("sigma_f").number();
  ep.gp.kernel.lengthscale = k.at("lengthscale").number();
  ep.gp.kernel.sigma_noise = k.find("sigma_noise") ? k.at("sigma_noise").number() : s.sensor_noise;
  if (auto pm = k.find("prior_mean")) ep.gp.kernel.prior_mean = pm->number();
  if (auto j = k.find("jitter")) ep.gp.kernel.jitter = j->number();

  const Node mi = root.at("mission");
  mi.expect_map({"max_iterations", "control_dt", "goal_tolerance", "max_sim_time", "controller",
                 "polygon", "simplify_tolerance", "diffeo_smoothing", "diffeo_window", "diffeo",
                 "straight_legs"});
  if (auto sl = mi.find("straight_legs")) s.scout.straight_legs = sl->boolean();
  if (auto dm = mi.find("diffeo")) {  // lengths in cells, as ScoutParams::diffeo_cells
    dm->expect_map({"epsilon", "collar", "mu1", "mu2"});
    control::DiffeoParams& d = s.scout.diffeo_cells;
    if (auto v = dm->find("epsilon")) d.epsilon = v->number(1e-3, 100.0, "cells in [0.001, 100]");
    if (auto v = dm->find("collar")) d.collar = v->number(1e-3, 100.0, "cells in [0.001, 100]");
    if (auto v = dm->find("mu1")) d.mu1 = v->number(1e-3, 100.0, "cells in [0.001, 100]");
    if (auto v = dm->find("mu2")) d.mu2 = v->number(1e-6, 10.0, "a number in [1e-6, 10]");
  }
  if (auto dw = mi.find("diffeo_window")) {
    s.scout.diffeo_window_cells = dw->number(0.0, 1000.0, "cells in [0, 1000]");
  }
  if (auto ds = mi.find("diffeo_smoothing")) {
    s.scout.diffeo_smoothing_cells = ds->number(0.0, 100.0, "cells in [0, 100]");
  }
  if (auto pg = mi.find("polygon")) {
    s.scout.region.mode = pg->choice({"exact", "concave_hull"}) == "exact"
                              ? geometry::RegionParams::Mode::kExact
                              : geometry::RegionParams::Mode::kConcaveHull;
  }
  if (auto st = mi.find("simplify_tolerance")) {
    s.scout.region.simplify_tolerance = st->number();
  }
  if (auto c = mi.find("controller")) {
    const std::string name = c->choice({"grid", "fallback", "diffeomorphic"});
    s.scout.controller = name == "grid"       ? mission::Controller::kGrid
                         : name == "fallback" ? mission::Controller::kFallback
                                              : mission::Controller::kDiffeomorphic;
  }
  s.scout.max_iterations = mi.at("max_iterations").int32();
  if (auto c = mi.find("control_dt")) s.control_dt = c->number();
  if (auto gt = mi.find("goal_tolerance")) {
    s.scout.goal_tolerance = gt->number();
  }
  if (auto mt = mi.find("max_sim_time")) s.max_sim_time = mt->number();

  if (auto p = root.find("pass")) {
    p->expect_map({"reached_goal", "max_unsafe_steps", "max_false_safe_cells", "max_iterations",
                   "min_certified_fraction", "rover_reached_goal", "max_rover_unsafe_steps",
                   "max_uncertified_steps", "max_contacts"});
    if (auto v = p->find("max_contacts")) s.pass.max_contacts = v->int64();
    if (auto v = p->find("max_uncertified_steps")) {
      s.pass.max_uncertified_steps = v->int64();
    }
    if (auto v = p->find("rover_reached_goal")) s.pass.rover_reached_goal = v->boolean();
    if (auto v = p->find("max_rover_unsafe_steps")) {
      s.pass.max_rover_unsafe_steps = v->int64();
    }
    if (auto v = p->find("reached_goal")) s.pass.reached_goal = v->boolean();
    if (auto v = p->find("max_unsafe_steps")) s.pass.max_unsafe_steps = v->int64();
    if (auto v = p->find("max_false_safe_cells")) s.pass.max_false_safe_cells = v->int64();
    if (auto v = p->find("max_iterations")) s.pass.max_iterations = v->int32();
    if (auto v = p->find("min_certified_fraction")) {
      s.pass.min_certified_fraction = v->number();
    }
  }
  if (!any_goal) s.pass.reached_goal = false;
  // A fleet's scouts share every parameter but their own keys (scout_entry) with the first.
  for (FleetScout& f : s.more_scouts) {
    mission::ScoutParams p = s.scout;
    p.explorer.goal = f.params.explorer.goal;
    p.waypoints = f.params.waypoints;
    p.speed = f.params.speed;
    p.body_radius = f.params.body_radius;
    p.agent_margin = f.params.agent_margin;
    f.params = std::move(p);
  }
  // Every range is the parameter structs' (validate()); this names their keys by their path in
  // the file.
  try {
    s.validate();
  } catch (const ConfigError& e) {
    throw ConfigError(path + ": " + e.what());
  }
  if (s.initial_safe.empty()) {
    throw ConfigError(path + ": initial_safe.radius", format_number(s.initial_safe_radius),
                      "a radius that includes at least the start cell's centre");
  }
  return s;
}

}  // namespace saegt::scenario
