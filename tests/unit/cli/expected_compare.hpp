#pragma once
// Comparison of a replay output with a reference output in the shared oracle's format, with the
// oracle's own rules (compare.py): floats to 1e-6 relative, set membership may differ only where
// the reference's margin is below 1e-6 (scaled), the subgoal must be one of its acceptable cells.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace saegt::test {

inline double as_double(const nlohmann::json& v) {
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    return std::numeric_limits<double>::quiet_NaN();
  }
  return v.get<double>();
}

/// Returns a list of mismatches (empty when the outputs agree).
inline std::vector<std::string> compare_with_expected(const nlohmann::json& c,
                                                      const nlohmann::json& exp,
                                                      const nlohmann::json& act) {
  std::vector<std::string> bad;
  const double h = c["h"].get<double>(), L = c["L"].get<double>();
  const double scale = std::max({1.0, std::abs(h), c["kernel"]["sigma_f"].get<double>()});
  const double atol = 1e-6 * scale, eps = 1e-6 * scale;
  for (const char* key : {"mu", "sigma", "lower", "upper"}) {
    const auto& a = act[key];
    const auto& e = exp[key];
    if (a.size() != e.size()) {
      bad.push_back(std::string(key) + " length");
      continue;
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
      const double x = as_double(a[i]), y = as_double(e[i]);
      if (std::isinf(x) || std::isinf(y)) {
        if (x != y) bad.push_back(std::string(key) + "[" + std::to_string(i) + "] inf");
      } else if (!(std::abs(x - y) <= atol + 1e-6 * std::abs(y))) {
        bad.push_back(std::string(key) + "[" + std::to_string(i) + "] " + std::to_string(x) +
                      " vs " + std::to_string(y));
      }
    }
  }
  const std::size_t n = exp["safe"].size();
  std::vector<bool> tol_safe(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    if (act["safe"][i] != exp["safe"][i]) {
      if (std::abs(as_double(exp["safe_margin"][i])) < eps) {
        tol_safe[i] = true;
      } else {
        bad.push_back("safe[" + std::to_string(i) + "]");
      }
    }
    if (act["frontier"][i] != exp["frontier"][i] && !tol_safe[i] &&
        !(std::abs(as_double(exp["frontier_margin"][i])) < eps)) {
      bad.push_back("frontier[" + std::to_string(i) + "]");
    }
  }
  // g on expected-safe cells, unless some unsafe cell sits within eps of the threshold.
  const int nx = exp["nx"].get<int>();
  const double res = c["grid"]["resolution"].get<double>();
  for (std::size_t k = 0; k < n; ++k) {
    if (exp["safe"][k] != 1 || act["g"][k] == exp["g"][k]) continue;
    const double u = as_double(exp["upper"][k]);
    bool explained = false;
    for (std::size_t j = 0; j < n && !explained; ++j) {
      if (exp["safe"][j] == 1) continue;
      const double dx = static_cast<double>(static_cast<long>(k % nx) - static_cast<long>(j % nx));
      const double dy = static_cast<double>(static_cast<long>(k / nx) - static_cast<long>(j / nx));
      explained = std::abs(u - L * res * std::sqrt(dx * dx + dy * dy) - h) < eps;
    }
    if (!explained) bad.push_back("g[" + std::to_string(k) + "]");
  }
  const auto& es = exp["subgoal"];
  const auto& as = act["subgoal"];
  if (es.is_null() != as.is_null()) {
    bad.push_back("subgoal null mismatch");
  } else if (!es.is_null()) {
    bool ok = false;
    for (const auto& k : es["acceptable"]) ok = ok || k == as["index"];
    if (!ok) bad.push_back("subgoal " + as["index"].dump() + " not in " + es["acceptable"].dump());
  }
  return bad;
}

}  // namespace saegt::test
