// libFuzzer target: the replay case reader (`saegt replay`) on arbitrary bytes: the JSON text
// (with the spec's "inf"/"nan" strings), then the case's validation, then, for cases small
// enough to run thousands a second, the replay itself. Every input is read or refused with
// core::ConfigError; nothing else may escape (no crash, no other exception).
#include <cstddef>
#include <cstdint>
#include <string>

#include "json_input.hpp"
#include "replay.hpp"
#include "saegt/core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json doc = saegt::cli::parse_json_text(text, "case.json");
    const saegt::cli::ReplayCase c = saegt::cli::parse_replay_case(doc);
    std::size_t measurements = 0;
    for (const auto& step : c.steps) measurements += step.size();
    const auto cells = static_cast<std::size_t>(c.grid.nx) * static_cast<std::size_t>(c.grid.ny);
    if (cells <= 400 && measurements <= 16 && c.steps.size() <= 8) {
      (void)saegt::cli::run_replay(c);
    }
  } catch (const saegt::core::ConfigError&) {
  }
  return 0;
}
