// libFuzzer target: a certificate delta from raw CDR bytes, as a receiver gets it from the wire
// or a recording, against a fixed genuine keyframe: Fast CDR decoding, the assembler (its
// checks and the rebuild), then the codec's decoder and the exact verification of the rebuilt
// certificate. With SAEGT_FUZZ_WRITE_SEEDS=<dir> it first writes genuine deltas against that
// keyframe there (how tests/fuzz/corpus/region_delta/ was made).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "codec.hpp"
#include "region_delta.hpp"
#include "saegt/geometry/certified_region.hpp"
#include "saegt/mission/certificate_acceptance.hpp"
#include "transport.hpp"

namespace {

namespace transport = saegt::transport;
using saegt::core::Vec2;

// The certificate after `steps` growth steps: discs of rising radii along a fixed path.
saegt::msg::SafeRegion certificate(int steps) {
  saegt::core::GridParams gp;
  gp.nx = 24;
  gp.ny = 20;
  gp.resolution = 0.5;
  const saegt::core::Grid grid(gp);
  std::vector<double> radius(static_cast<std::size_t>(grid.size()), -1.0);
  std::vector<std::uint8_t> safe(radius.size(), 0);
  for (int s = 0; s <= steps; ++s) {
    const int cx = 6 + s, cy = 8 + (s % 3);
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = -2; dx <= 2; ++dx) {
        double& r = radius[grid.index(cx + dx, cy + dy)];
        r = std::max(r, 0.4) + 0.05 * (s + 1);
        safe[grid.index(cx + dx, cy + dy)] = 1;
      }
    }
  }
  std::vector<saegt::safety::Disc> discs;
  for (saegt::core::CellIndex k = 0; k < grid.size(); ++k) {
    if (radius[k] >= 0) discs.push_back({grid.centre(k), radius[k]});
  }
  const saegt::safety::Certificate cert(grid, discs);
  transport::CertificateContent c;
  c.grid = gp;
  c.safe = safe;
  c.certificate = &cert;
  if (auto e = saegt::geometry::exact_component(grid, saegt::safety::quantise_down(cert),
                                                grid.centre(grid.index(6, 8)))) {
    c.polygons.push_back(e->polygon);
  }
  c.beta = 4.0;
  c.lipschitz = 1.0;
  c.h = 0.2;
  c.epoch = c.iteration = static_cast<std::uint32_t>(steps + 1);
  saegt::msg::SafeRegion m = transport::encode_safe_region(c);
  m.agent_id("scout");
  m.header().mission_id("fuzz");
  m.header().seq(static_cast<std::uint64_t>(steps + 1));
  transport::seal(m);
  return m;
}

struct Base {
  saegt::msg::SafeRegion keyframe = certificate(0);
  saegt::mission::AcceptanceParams params;
  Base() {
    params.mission_id = "fuzz";
    params.grid = transport::from_msg(keyframe.grid());
  }
};

const Base& base() {
  static const Base b;
  return b;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  if (const char* dir = std::getenv("SAEGT_FUZZ_WRITE_SEEDS")) {
    transport::RegionDeltaEncoder encoder;
    (void)encoder.encode(base().keyframe);
    for (int s = 1; s <= 8; ++s) {
      if (auto d = encoder.encode(certificate(s))) {
        std::ofstream(std::string(dir) + "/delta_" + std::to_string(s) + ".cdr", std::ios::binary)
            << transport::to_cdr(*d);
      }
    }
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  saegt::msg::SafeRegionDelta d;
  if (!transport::from_cdr(std::string(reinterpret_cast<const char*>(data), size), d)) return 0;
  const Base& b = base();
  const saegt::core::GridParams grid = b.params.grid;
  transport::RegionAssembler assembler(&grid);
  saegt::mission::CertificateAcceptor acceptor(b.params);
  const transport::AcceptRegion accept = [&](const saegt::msg::SafeRegion& m) {
    std::string why;
    auto claim = transport::decode_safe_region(m, &grid, why);
    return claim && acceptor.offer(std::move(*claim), 0.0);
  };
  std::vector<std::string> rejected;
  assembler.add(b.keyframe, accept, rejected);
  // The fuzzer rarely finds both CRCs: also try the delta resealed, so the checks behind them
  // are reached.
  assembler.add(d, accept, rejected);
  transport::seal(d);
  assembler.add(d, accept, rejected);
  return 0;
}
