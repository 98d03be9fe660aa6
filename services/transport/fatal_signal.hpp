#pragma once
/// @file
/// A one-line report of a fatal signal (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT) on stderr,
/// before the process dies of it as it would have: which signal, its si_code, the faulting
/// address and the mapping that holds it (for a SIGBUS, usually a file in /dev/shm), or who sent
/// it, then a raw backtrace. A service killed this way used to leave an empty log: a process
/// dying of a signal prints nothing itself, and only its exit status (128 + N) told what
/// happened, not where.
///
/// Everything the handler does is async-signal-safe (write, open, read on /proc/self/maps, no
/// allocation) except the backtrace, for which glibc's unwinder is loaded beforehand. Not
/// installed in sanitizer builds, whose own handlers report better.

#include <cstddef>
#include <cstdint>

namespace saegt::transport {

/// Installs the report for `program` (a string that must outlive the process, e.g. a literal),
/// once; later calls do nothing. The handlers run on an alternate stack (a stack overflow is
/// reported too, on the thread that installs it) and reset to the default action before the signal
/// takes its course.
void install_fatal_signal_report(const char* program);

/// Writes into `out` (NUL-terminated, at most `size` bytes) the path, or `[anon]`-style name, of
/// the mapping of this process that contains `address`, as /proc/self/maps lists it, with the
/// offset into it; "unmapped" when none does. Async-signal-safe. O(number of mappings).
void describe_address(std::uintptr_t address, char* out, std::size_t size);

}  // namespace saegt::transport
