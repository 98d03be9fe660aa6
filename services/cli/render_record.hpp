#pragma once
/// @file
/// `saegt render --record FILE.mcap --out DIR`: pictures of a recorded mission. Every certificate
/// in the recording is decoded and verified against itself (as `saegt-gs render` does: a forged
/// one is never drawn as certified); DIR/frames/NNNN.png shows the mission at every `every`-th
/// certificate and DIR/final.png at the last one, with the frontier, subgoal, goal, agents and
/// their paths as recorded. When the recording holds its scenario (saegt.mission metadata), the
/// true field and its h contour are drawn from it.
///
/// Cost: O(messages + certificates * |D|) plus the PNG encoding of each frame.

#include <string>

namespace saegt::cli {

struct RenderRecordOptions {
  std::string record_file;
  std::string out_dir;
  int every = 1;  ///< a frame every this many certificates (0: final.png only)
  std::string scout = "scout";
};

/// Returns the exit status (0, or 1 when the recording holds no verifiable certificate).
/// @throws core::ConfigError naming --record or --out for a file that cannot be read or written.
int render_record(const RenderRecordOptions& options);

}  // namespace saegt::cli
