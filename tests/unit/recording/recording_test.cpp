// Gap counting of recordings: a scout's keyframes and deltas share one seq (recording.hpp).
#include "recording.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "saegt_test/temp_dir.hpp"

namespace saegt::recording {
namespace {

// A file with keyframes at `keyframes` and deltas at `deltas` (seqs); what inspect() counts.
TopicStats certificate_stats(const std::string& path, const std::vector<std::uint64_t>& keyframes,
                             const std::vector<std::uint64_t>& deltas) {
  {
    Recorder rec(path, MissionInfo{});
    std::vector<std::pair<std::uint64_t, bool>> all;
    for (auto k : keyframes) all.push_back({k, true});
    for (auto d : deltas) all.push_back({d, false});
    std::sort(all.begin(), all.end());
    for (const auto& [seq, keyframe] : all) {
      transport::RawSample s;
      s.cdr = keyframe ? transport::to_cdr(msg::SafeRegion{})
                       : transport::to_cdr(msg::SafeRegionDelta{});
      s.agent_id = "scout";
      s.seq = seq;
      s.mission_id = "m";
      rec.add(keyframe ? "saegt/scout/safe_region" : "saegt/scout/safe_region_delta",
              keyframe ? "saegt::msg::SafeRegion" : "saegt::msg::SafeRegionDelta", s, seq);
    }
    rec.finish();
  }
  const FileInfo info = inspect(path);
  if (!deltas.empty()) {  // the pair's gaps are counted on the keyframe topic
    EXPECT_EQ(info.topics.at("saegt/scout/safe_region_delta").gaps, 0u);
  }
  return info.topics.at("saegt/scout/safe_region");
}

TEST(Recording, KeyframesAndDeltasAreOneSequenceFromTheFirstDelta) {
  const test::TempDir dir("recording");
  // Lossless: deltas between keyframes fill the seqs; a keyframe from long before the first
  // delta (a late-matching recorder's history sample) is not a gap.
  TopicStats t =
      certificate_stats((dir / "a.mcap").string(), {1, 21}, {16, 17, 18, 19, 20, 22, 23});
  EXPECT_EQ(t.gaps, 0u);
  // One delta lost: one gap, one sample missing.
  t = certificate_stats((dir / "b.mcap").string(), {1, 21}, {16, 17, 18, 19, 20, 22, 24});
  EXPECT_EQ(t.gaps, 1u);
  EXPECT_EQ(t.missing, 1u);
  // A keyframe lost between deltas is a gap too.
  t = certificate_stats((dir / "c.mcap").string(), {1}, {2, 3, 5, 6});
  EXPECT_EQ(t.gaps, 1u);
  EXPECT_EQ(t.missing, 1u);
  // Keyframes only: they are the sequence.
  t = certificate_stats((dir / "d.mcap").string(), {1, 2, 3, 5}, {});
  EXPECT_EQ(t.gaps, 1u);
}

}  // namespace
}  // namespace saegt::recording
