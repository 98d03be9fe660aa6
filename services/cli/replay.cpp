#include "replay.hpp"

#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "json_input.hpp"
#include "saegt/core/error.hpp"
#include "saegt/core/format.hpp"

namespace saegt::cli {

using core::CellIndex;
using core::ConfigError;
using core::format_number;
using nlohmann::json;

namespace {

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.4g", v);
  return buf;
}

gp::Measurement parse_triple(const JsonNode& node, const core::Grid& grid) {
  node.expect_array(3);
  gp::Measurement m;
  m.position.x = node[0].finite_number();
  m.position.y = node[1].finite_number();
  m.value = node[2].finite_number();
  if (!grid.cell_of(m.position)) {
    node.fail("a position inside the grid [" + format_number(grid.origin().x) + ", " +
              format_number(grid.x_max()) + ") x [" + format_number(grid.origin().y) + ", " +
              format_number(grid.y_max()) + ")");
  }
  return m;
}

json encode(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

}  // namespace

ReplayCase parse_replay_case(const json& doc) {
  const JsonNode root(doc, "");
  root.expect_object();
  ReplayCase rc;

  const JsonNode g = root.at("grid");
  g.expect_object({"nx", "ny", "resolution", "origin"});
  {
    const long long nx = g.at("nx").integer();
    const long long ny = g.at("ny").integer();
    if (nx < 1 || nx > 1'000'000'000) g.at("nx").fail("an integer >= 1");
    if (ny < 1 || ny > 1'000'000'000) g.at("ny").fail("an integer >= 1");
    rc.grid.nx = static_cast<int>(nx);
    rc.grid.ny = static_cast<int>(ny);
    const JsonNode res = g.at("resolution");
    rc.grid.resolution = res.finite_number();
    if (!(rc.grid.resolution > 0.0)) res.fail("a finite number > 0 (metres)");
    if (auto o = g.find("origin")) {
      o->expect_array(2);
      rc.grid.origin = {(*o)[0].finite_number(), (*o)[1].finite_number()};
    }
    rc.grid.validate();
  }
  const core::Grid grid(rc.grid);

  const JsonNode k = root.at("kernel");
  k.expect_object({"sigma_f", "lengthscale", "sigma_noise", "prior_mean", "jitter"});
  gp::KernelParams& kp = rc.params.gp.kernel;
  kp.sigma_f = k.at("sigma_f").finite_number();
  if (!(kp.sigma_f > 0.0)) k.at("sigma_f").fail("a finite number > 0");
  kp.lengthscale = k.at("lengthscale").finite_number();
  if (!(kp.lengthscale > 0.0)) k.at("lengthscale").fail("a finite number > 0 (metres)");
  kp.sigma_noise = k.at("sigma_noise").finite_number();
  if (kp.sigma_noise < 0.0) k.at("sigma_noise").fail("a finite number >= 0");
  if (auto pm = k.find("prior_mean")) kp.prior_mean = pm->finite_number();
  if (auto jt = k.find("jitter")) {
    kp.jitter = jt->finite_number();
    if (kp.jitter < 0.0) jt->fail("a finite number >= 0");
  }

  safety::SafetyParams& sp = rc.params.safety;
  sp.beta = root.at("beta").finite_number();
  if (sp.beta < 0.0) root.at("beta").fail("a finite number >= 0");
  sp.lipschitz = root.at("L").finite_number();
  if (sp.lipschitz < 0.0) root.at("L").fail("a finite number >= 0");
  sp.h = root.at("h").finite_number();
  {
    const JsonNode nf = root.at("n_frontier");
    const long long n = nf.integer();
    if (n < 0 || n > 1'000'000'000) nf.fail("an integer >= 0");
    rc.params.n_frontier = static_cast<int>(n);
  }
  if (auto goal = root.find("goal"); goal && !goal->is_null()) {
    if (!goal->is_array() || goal->size() != 2) goal->fail("null or [x, y]");
    rc.params.goal = core::Vec2{(*goal)[0].finite_number(), (*goal)[1].finite_number()};
  }

  if (auto opt = root.find("options"); opt && !opt->is_null()) {
    opt->expect_object({"beta_convention", "empty_intersection", "safe_update", "record_steps",
                        "c0", "tol_width", "tol_dist"});
    if (auto v = opt->find("beta_convention")) {
      sp.beta_convention = v->choice({"sqrt", "linear"}) == "sqrt"
                               ? safety::BetaConvention::kSqrt
                               : safety::BetaConvention::kLinear;
    }
    if (auto v = opt->find("empty_intersection")) {
      sp.empty_intersection = v->choice({"clamp", "naive"}) == "clamp"
                                  ? safety::EmptyIntersection::kClamp
                                  : safety::EmptyIntersection::kNaive;
    }
    if (auto v = opt->find("safe_update")) {
      sp.safe_update = v->choice({"one_hop", "closure"}) == "one_hop"
                           ? safety::SafeUpdate::kOneHop
                           : safety::SafeUpdate::kClosure;
    }
    if (auto v = opt->find("c0")) {
      rc.params.c0 = v->choice({"R", "prior"}) == "R" ? explore::InitialInterval::kReals
                                                      : explore::InitialInterval::kPrior;
    }
    if (auto v = opt->find("record_steps")) rc.record_steps = v->boolean();
    // tol_width / tol_dist only shape the reference's list of acceptable subgoals.
    for (const char* key : {"tol_width", "tol_dist"}) {
      if (auto v = opt->find(key)) {
        if (v->finite_number() < 0.0) v->fail("a finite number >= 0");
      }
    }
  }

  const JsonNode s0 = root.at("initial_safe");
  s0.expect_array();
  if (s0.size() == 0) s0.fail("a non-empty list of flat indices and/or [x, y] points");
  for (std::size_t i = 0; i < s0.size(); ++i) {
    const JsonNode item = s0[i];
    if (item.is_array()) {
      item.expect_array(2);
      const core::Vec2 p{item[0].finite_number(), item[1].finite_number()};
      const auto cell = grid.cell_of(p);
      if (!cell) {
        item.fail("a point inside the grid [" + format_number(grid.origin().x) + ", " +
                  format_number(grid.x_max()) + ") x [" + format_number(grid.origin().y) + ", " +
                  format_number(grid.y_max()) + ")");
      }
      rc.initial_safe.push_back(*cell);
    } else {
      if (!item.is_number()) item.fail("a flat cell index or an [x, y] point");
      const long long idx = item.integer();
      if (idx < 0 || idx >= grid.size()) {
        item.fail("a flat cell index in [0, " + std::to_string(grid.size() - 1) + "]");
      }
      rc.initial_safe.push_back(static_cast<CellIndex>(idx));
    }
  }

  if (auto ms = root.find("measurements"); ms && !ms->is_null()) {
    ms->expect_array();
    for (std::size_t i = 0; i < ms->size(); ++i) {
      const JsonNode entry = (*ms)[i];
      if (!entry.is_array()) entry.fail("[x, y, y_obs] or a list of such triples");
      std::vector<gp::Measurement> batch;
      if (entry.size() > 0 && entry[0].is_array()) {
        for (std::size_t j = 0; j < entry.size(); ++j)
          batch.push_back(parse_triple(entry[j], grid));
      } else if (entry.size() > 0) {
        batch.push_back(parse_triple(entry, grid));
      }
      rc.steps.push_back(std::move(batch));
    }
  }
  rc.params.validate();
  return rc;
}

ReplayResult compute_replay(const ReplayCase& rc) {
  const core::Grid grid(rc.grid);
  explore::Explorer ex(grid, rc.params, rc.initial_safe);
  json history = json::array();
  json steps = json::array();
  auto record = [&]() {
    const explore::StepSummary& s = ex.last_step();
    history.push_back({{"t", s.t},
                       {"n_safe", s.n_safe},
                       {"n_frontier", s.n_frontier},
                       {"n_empty_intersections", s.n_empty_intersections},
                       {"subgoal_index", s.subgoal_index ? json(*s.subgoal_index) : json()}});
    if (rc.record_steps) {
      std::vector<CellIndex> safe = ex.safety().safe_cells();
      std::sort(safe.begin(), safe.end());
      steps.push_back({{"t", s.t},
                       {"safe_indices", safe},
                       {"frontier_indices", ex.safety().frontier_cells()},
                       {"subgoal_index", s.subgoal_index ? json(*s.subgoal_index) : json()}});
    }
  };
  std::size_t n_data = 0;
  for (std::size_t i = 0; i < rc.steps.size(); ++i) {
    ex.advance();
    record();
    const explore::ObserveResult r = ex.observe(rc.steps[i]);
    if (!r) {
      const bool batch = rc.steps[i].size() > 1;
      const gp::Measurement& m = rc.steps[i][*r.degenerate_index];
      throw ConfigError(
          "measurements[" + std::to_string(i) + "]" +
              (batch ? "[" + std::to_string(*r.degenerate_index) + "]" : std::string()),
          "[" + format_number(m.position.x) + ", " + format_number(m.position.y) + ", " +
              format_number(m.value) + "] (a repeated position: K is singular)",
          "kernel.sigma_noise > 0 or kernel.jitter > 0 when positions repeat");
    }
    n_data += r.added;
  }
  ex.advance();
  record();

  const std::size_t n = static_cast<std::size_t>(grid.size());
  const safety::SafetyMap& sm = ex.safety();
  ReplayResult r;
  r.mu = ex.gp().mean();
  r.sigma.resize(n);
  r.safe.resize(n);
  r.frontier.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const CellIndex c = static_cast<CellIndex>(k);
    r.sigma[k] = ex.gp().stddev(c);
    r.safe[k] = sm.is_safe(c) ? 1 : 0;
    r.frontier[k] = sm.is_frontier(c) ? 1 : 0;
  }
  r.lower = sm.lower();
  r.upper = sm.upper();
  r.g = sm.expansion_counts();
  std::vector<CellIndex> safe_idx = sm.safe_cells();
  std::sort(safe_idx.begin(), safe_idx.end());
  json subgoal;
  if (const auto& s = ex.subgoal()) {
    subgoal = {{"index", s->index},
               {"ix", s->ix},
               {"iy", s->iy},
               {"x", s->position.x},
               {"y", s->position.y},
               {"width", encode(s->width)},
               {"dist_to_goal", s->dist_to_goal ? json(*s->dist_to_goal) : json()}};
  }
  r.head = {{"nx", grid.nx()},
            {"ny", grid.ny()},
            {"n_cells", n},
            {"n_measurements", rc.steps.size()},
            {"n_data", n_data},
            {"t_final", ex.t()},
            {"safe_indices", safe_idx},
            {"frontier_indices", sm.frontier_cells()},
            {"subgoal", subgoal},
            {"history", std::move(history)}};
  if (rc.record_steps) r.head["steps"] = std::move(steps);
  return r;
}

json to_json(ReplayResult r) {
  json out = std::move(r.head);
  const auto floats = [](const std::vector<double>& v) {
    json a = json::array();
    for (double x : v) a.push_back(encode(x));
    return a;
  };
  out["mu"] = floats(r.mu);
  out["sigma"] = floats(r.sigma);
  out["lower"] = floats(r.lower);
  out["upper"] = floats(r.upper);
  out["safe"] = r.safe;
  out["frontier"] = r.frontier;
  out["g"] = r.g;
  return out;
}

std::string dump_replay(const ReplayResult& r) {
  std::string s = r.head.dump();
  s.pop_back();  // the head's closing brace: the arrays follow
  s.reserve(s.size() + 26 * (4 * r.mu.size()) + 20 * r.g.size());
  char buf[32];
  const auto number = [&](auto v) {
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, res.ptr);
  };
  const auto floats = [&](const char* name, const std::vector<double>& v) {
    s += ",\"";
    s += name;
    s += "\":[";
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (k) s += ',';
      const double x = v[k];
      if (std::isnan(x)) {
        s += "\"nan\"";
      } else if (std::isinf(x)) {
        s += x > 0 ? "\"inf\"" : "\"-inf\"";
      } else {
        number(x);
      }
    }
    s += ']';
  };
  const auto ints = [&](const char* name, const auto& v) {
    s += ",\"";
    s += name;
    s += "\":[";
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (k) s += ',';
      number(static_cast<std::int64_t>(v[k]));
    }
    s += ']';
  };
  floats("mu", r.mu);
  floats("sigma", r.sigma);
  floats("lower", r.lower);
  floats("upper", r.upper);
  ints("safe", r.safe);
  ints("frontier", r.frontier);
  ints("g", r.g);
  s += '}';
  return s;
}

json run_replay(const ReplayCase& rc) {
  return to_json(compute_replay(rc));
}

std::string summarize_replay(const json& out, double resolution) {
  const json& last = out["history"].back();
  std::ostringstream s;
  const double area = last["n_safe"].get<double>() * resolution * resolution;
  s << "replayed " << out["n_measurements"].get<long>() << " steps (" << out["n_data"].get<long>()
    << " measurements) on a " << out["nx"].get<int>() << "x" << out["ny"].get<int>()
    << " grid: |S| = " << last["n_safe"].get<long>() << " cells (" << short_number(area)
    << " m^2), |G| = " << last["n_frontier"].get<long>() << ", empty intersections "
    << last["n_empty_intersections"].get<long>();
  const json& sg = out["subgoal"];
  if (sg.is_null()) {
    s << ", no subgoal (frontier empty)";
  } else {
    s << ", next subgoal cell " << sg["index"].get<long>() << " at ("
      << short_number(sg["x"].get<double>()) << ", " << short_number(sg["y"].get<double>()) << ")";
    if (!sg["dist_to_goal"].is_null()) {
      s << ", " << short_number(sg["dist_to_goal"].get<double>()) << " m from the goal";
    }
  }
  return s.str();
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    throw ConfigError("CASE", "\"" + path + "\"",
                      "a readable JSON file (" + std::string(std::strerror(errno)) + ")");
  }
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace saegt::cli
