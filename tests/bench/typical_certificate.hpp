#pragma once
// A typical certificate for the DDS and gateway benchmarks: Algorithm 1 for 300 iterations on an
// n-by-n grid of 1 m cells (smooth random terrain, lengthscale 5 cells, beta 9, L = 1.5 x the
// terrain's bound, measurements at the subgoals), encoded as the scout publishes it (run-length
// masks, 16-bit radii, the certified polygon). Deterministic (seed 42).
#include <algorithm>
#include <random>
#include <vector>

#include "codec.hpp"
#include "saegt/explore/explorer.hpp"
#include "saegt/geometry/certified_region.hpp"
#include "saegt/sim/terrain.hpp"

namespace saegt::bench {

inline msg::SafeRegion typical_certificate(int n) {
  core::GridParams gp;
  gp.nx = gp.ny = n;
  gp.resolution = 1.0;
  const core::Grid grid(gp);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> upos(0.0, n), uamp(-1.2, 0.5), uwid(20.0, 60.0);
  std::vector<sim::FeatureField::Bump> bumps;
  for (int i = 0; i < std::max(4, n * n / 20000); ++i) {
    bumps.push_back({{upos(rng), upos(rng)}, uamp(rng), uwid(rng)});
  }
  const sim::FeatureField f(1.0, bumps, {}, sim::Rect{{0, 0}, {double(n), double(n)}});
  explore::ExplorerParams p;
  p.gp.kernel.sigma_f = 1.0;
  p.gp.kernel.lengthscale = 5.0;
  p.gp.kernel.sigma_noise = 0.05;
  p.gp.kernel.prior_mean = 1.0;
  p.safety.beta = 9.0;
  p.safety.lipschitz = 1.5 * f.lipschitz_bound();
  p.safety.h = 0.3;
  p.n_frontier = 10;
  core::Vec2 start{n / 2.0, n / 2.0};
  for (int r = 0; r < n / 2 && f.value(start) < 0.9; ++r) start = {n / 2.0 + r, n / 2.0};
  std::vector<core::CellIndex> s0;
  for (core::CellIndex k = 0; k < grid.size(); ++k) {
    if ((grid.centre(k) - start).norm() <= 3.0) s0.push_back(k);
  }
  explore::Explorer ex(grid, p, s0);
  std::normal_distribution<double> noise(0.0, 0.05);
  ex.observe({{start, f.value(start) + noise(rng)}});
  for (int it = 0; it < 300; ++it) {
    const auto& sg = ex.advance();
    if (!sg) break;
    ex.observe({{sg->position, f.value(sg->position) + noise(rng)}});
  }
  ex.advance();
  const auto cert = safety::Certificate::from_safety(ex.safety());
  transport::CertificateContent c;
  c.grid = gp;
  c.safe.assign(static_cast<std::size_t>(grid.size()), 0);
  for (core::CellIndex k : ex.safety().safe_cells()) c.safe[k] = 1;
  c.certificate = &cert;
  if (auto r = geometry::build_certified_region(grid, cert, start); r.region) {
    c.polygons.push_back(r.region->exact);
  }
  c.beta = 9.0;
  c.lipschitz = p.safety.lipschitz;
  c.h = 0.3;
  c.epoch = static_cast<std::uint32_t>(ex.t());
  c.measurement_count = static_cast<std::uint32_t>(ex.measurements());
  msg::SafeRegion m = transport::encode_safe_region(c);
  m.agent_id("scout");
  return m;
}

}  // namespace saegt::bench
