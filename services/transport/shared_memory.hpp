#pragma once
/// @file
/// Shared-memory segments that Fast DDS processes killed with SIGKILL leave behind.
///
/// Fast DDS's shared-memory transport keeps each participant's segment in /dev/shm as
/// `fastrtps_<16 hex digits>` with a lock file `..._el` that its process holds (flock) while it
/// lives, and each port as `fastrtps_port<N>`, `..._el` and `sem.fastrtps_port<N>_mutex`. A
/// process that exits normally removes its files; one killed with SIGKILL cannot, and Fast DDS
/// never reclaims them itself (`fastdds shm clean` does, by hand). Every saegt participant and
/// `saegt launch` reclaim them when they start, so a mission killed any way leaves nothing once
/// the next one starts.

#include <chrono>
#include <string>

namespace saegt::transport {

/// What one reclaim found.
struct ShmReclaim {
  int zombies = 0;  ///< segments and ports removed (their owner is gone)
  int in_use = 0;   ///< segments and ports a live process holds
};

/// Removes the segments and ports in `dir` whose lock file no process holds: the rule of
/// `fastdds shm clean`, made safe beside running Fast DDS processes. Left alone: a lock file or a
/// segment file younger than `min_age` (its creator may not have locked it yet, or it was
/// created again since), and a port whose creation mutex (`sem.<port>_mutex`, which Fast DDS
/// 2.9.1 holds while it opens or creates a port) is taken. The lock file, and for a port the
/// mutex, are held while the files go, so no Fast DDS process can take them up meanwhile. Never
/// throws: a file that cannot be examined is skipped.
/// Linear in the number of files in `dir`.
ShmReclaim reclaim_shared_memory(std::chrono::milliseconds min_age = std::chrono::milliseconds(500),
                                 const std::string& dir = "/dev/shm");

}  // namespace saegt::transport
