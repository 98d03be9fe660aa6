#pragma once
// Waiting for a DDS sample (callers link saegt_transport): the tests' and bench_faults'.
#include <chrono>
#include <optional>
#include <vector>

#include "transport.hpp"

namespace saegt::test {

// The first sample `r` takes within `timeout` for which `pred` holds (earlier ones are consumed).
template <typename T, typename Pred>
std::optional<transport::Sample<T>> wait_sample(transport::Reader<T>& r, Pred&& pred,
                                                std::chrono::milliseconds timeout) {
  transport::WaitSet ws;
  ws.attach(r);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::vector<transport::Sample<T>> got;
  while (std::chrono::steady_clock::now() < deadline) {
    ws.wait(std::chrono::milliseconds(20));
    got.clear();
    r.take(got);
    for (const auto& s : got) {
      if (pred(s.data)) return s;
    }
  }
  return std::nullopt;
}

}  // namespace saegt::test
