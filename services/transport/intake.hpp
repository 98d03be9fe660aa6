#pragma once
/// @file
/// What every receiving service does with its inputs, DDS-free (the generated message structs
/// only): CertificateIntake decodes a SafeRegion and offers it to mission::CertificateAcceptor;
/// LockstepInbox buffers lockstep samples (states, readings, commands) by seq with a bound, so
/// that no participant can grow a receiver's memory. Each returns the one-line rejection of a
/// refused input for the caller to count and report.

#include <cmath>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "codec.hpp"
#include "region_delta.hpp"
#include "saegt/core/grid.hpp"
#include "service.hpp"
#include "topics.hpp"

namespace saegt::transport {

/// Decoding (codec.hpp) then acceptance (mission::CertificateAcceptor), on an injected clock.
class CertificateIntake {
 public:
  explicit CertificateIntake(mission::AcceptanceParams params) : acceptor_(std::move(params)) {}

  /// The accepted certificate, or nullptr and `why` (one line naming the field). A refused one
  /// changes nothing. Cost: decode_safe_region + CertificateAcceptor::offer.
  std::shared_ptr<const mission::AcceptedCertificate> offer(const msg::SafeRegion& region,
                                                            double now_s, std::string& why) {
    auto claim = decode_safe_region(region, &acceptor_.params().grid, why);
    if (!claim) return nullptr;
    const mission::Verdict v = acceptor_.offer(std::move(*claim), now_s);
    if (!v) {
      why = v.rejection->text();
      return nullptr;
    }
    return v.accepted;
  }
  const mission::CertificateAcceptor& acceptor() const { return acceptor_; }

 private:
  mission::CertificateAcceptor acceptor_;
};

/// One scout's certificates as they arrive on its two topics, keyframes on
/// saegt/<agent>/safe_region (certificate QoS: the last one) and deltas on
/// saegt/<agent>/safe_region_delta (stream QoS, the last 8: a reader that matches while the
/// first time steps go by still gets them, as it does the lockstep topics), rebuilt into whole
/// SafeRegions (RegionAssembler) handed to the caller's acceptance (its CertificateIntake).
/// Cost per sample: RegionAssembler::add.
class CertificateFeed {
 public:
  /// Readers of `agent`'s topics; `expected_grid` (or at most `max_cells` cells) as for
  /// RegionAssembler.
  CertificateFeed(Participant& participant, const std::string& agent,
                  const core::GridParams* expected_grid,
                  long long max_cells = core::GridParams::kMaxCells)
      : keyframes_(participant, topics::safe_region(agent), Role::kCertificate),
        deltas_(participant, topics::safe_region_delta(agent), Role::kStream),
        assembler_(expected_grid, max_cells) {}
  void attach(WaitSet& waitset) {
    waitset.attach(keyframes_);
    waitset.attach(deltas_);
  }
  /// Takes every available sample (keyframes first) and hands each whole SafeRegion to
  /// `accept` in the order they are rebuilt; the assembler's refusals (one line each) go to
  /// `rejected`.
  void take(const AcceptRegion& accept, std::vector<std::string>& rejected) {
    keyframe_samples_.clear();
    keyframes_.take(keyframe_samples_);
    for (const auto& s : keyframe_samples_) assembler_.add(s.data, accept, rejected);
    delta_samples_.clear();
    deltas_.take(delta_samples_);
    for (const auto& s : delta_samples_) assembler_.add(s.data, accept, rejected);
  }
  /// RegionAssembler::hold: deltas up to `seq` are not rebuilt (the receiver holds one).
  void hold(std::uint64_t seq) { assembler_.hold(seq); }
  /// Whether a writer of either topic is alive (its liveliness asserted).
  bool writers_alive() const {
    return keyframes_.writers().alive > 0 || deltas_.writers().alive > 0;
  }
  const RegionAssembler& assembler() const { return assembler_; }

 private:
  Reader<msg::SafeRegion> keyframes_;
  Reader<msg::SafeRegionDelta> deltas_;
  RegionAssembler assembler_;
  std::vector<Sample<msg::SafeRegion>> keyframe_samples_;
  std::vector<Sample<msg::SafeRegionDelta>> delta_samples_;
};

/// Lockstep samples by seq, served in order from `next`. Bound::kWindow keeps only
/// next <= seq < next + kLockstepWindow (one further ahead is refused); Bound::kSize keeps at most
/// kLockstepWindow samples, dropping the one farthest ahead (for a restarted agent, which does
/// not know the tick before it replayed the history; the tick served next is always the lowest,
/// so genuine samples cannot be pushed out). Samples behind `next` are ignored. O(log n) each.
template <typename M>
class LockstepInbox {
 public:
  enum class Bound { kWindow, kSize };
  explicit LockstepInbox(Bound bound) : bound_(bound) {}

  /// Buffers `sample`; returns the rejection when the bound refuses it (or drops another).
  std::optional<std::string> put(std::uint64_t seq, const M& sample, const std::string& what) {
    if (seq < next_) return std::nullopt;
    if (bound_ == Bound::kWindow && !in_lockstep_window(seq, next_)) {
      return what + ": header.seq " + std::to_string(seq) + " is more than " +
             std::to_string(kLockstepWindow) + " ticks ahead of tick " + std::to_string(next_);
    }
    pending_[seq] = sample;
    if (pending_.size() > kLockstepWindow) {
      const auto last = std::prev(pending_.end());
      const std::string why = what + ": header.seq " + std::to_string(last->first) +
                              " dropped, more than " + std::to_string(kLockstepWindow) +
                              " samples ahead";
      pending_.erase(last);
      return why;
    }
    return std::nullopt;
  }
  /// The sample for `seq`, if buffered.
  const M* find(std::uint64_t seq) const {
    const auto it = pending_.find(seq);
    return it == pending_.end() ? nullptr : &it->second;
  }
  /// The lowest buffered seq (nullopt when empty).
  std::optional<std::uint64_t> first() const {
    return pending_.empty() ? std::nullopt : std::optional(pending_.begin()->first);
  }
  /// Drops every sample below `next` and serves from there.
  void advance(std::uint64_t next) {
    next_ = next;
    pending_.erase(pending_.begin(), pending_.lower_bound(next));
  }
  std::uint64_t next() const { return next_; }
  std::size_t size() const { return pending_.size(); }

 private:
  Bound bound_;
  std::uint64_t next_ = 0;
  std::map<std::uint64_t, M> pending_;
};

/// Why a lockstep state cannot be used (a position that is not a finite point inside `grid`, a
/// non-finite heading), nullopt when it can.
inline std::optional<std::string> invalid_state(const msg::AgentState& st, const core::Grid& grid) {
  if (!std::isfinite(st.x()) || !std::isfinite(st.y()) || !grid.cell_of({st.x(), st.y()})) {
    return "state: position (" + std::to_string(st.x()) + ", " + std::to_string(st.y()) +
           ") is not a finite point inside the grid";
  }
  if (!std::isfinite(st.heading())) return "state: non-finite heading";
  for (std::size_t i = 0; i < st.others().size(); ++i) {
    const auto& o = st.others()[i];
    if (!std::isfinite(o.x()) || !std::isfinite(o.y()) || !std::isfinite(o.radius()) ||
        !std::isfinite(o.max_speed()) || o.radius() < 0.0 || o.max_speed() < 0.0) {
      return "state: others[" + std::to_string(i) +
             "] is not a finite disc with radius >= 0 and max_speed >= 0";
    }
  }
  for (std::size_t i = 0; i < st.claims().size(); ++i) {
    const auto& c = st.claims()[i];
    if (!std::isfinite(c.x()) || !std::isfinite(c.y())) {
      return "state: claims[" + std::to_string(i) + "] is not a finite point";
    }
  }
  return std::nullopt;
}

/// Why a Measurement cannot be used (a non-finite or off-grid reading), nullopt when it can.
inline std::optional<std::string> invalid_readings(const msg::Measurement& m,
                                                   const core::Grid& grid) {
  for (const auto& r : m.readings()) {
    if (!std::isfinite(r.x()) || !std::isfinite(r.y()) || !std::isfinite(r.value()) ||
        !grid.cell_of({r.x(), r.y()})) {
      return "measurement with a non-finite or off-grid reading";
    }
  }
  return std::nullopt;
}

/// Why a VelocityCommand cannot be applied (a non-finite component), nullopt when it can.
inline std::optional<std::string> invalid_command(const msg::VelocityCommand& c) {
  if (!std::isfinite(c.vx()) || !std::isfinite(c.vy()) || !std::isfinite(c.omega())) {
    return "non-finite velocity";
  }
  return std::nullopt;
}

/// Puts every sample of `got` for `node`'s mission into `inbox`: a sample for which
/// `invalid` returns a reason, or that the inbox's bound refuses, is rejected (counted and
/// reported as `input_rejected`).
template <typename M, typename Invalid>
void put_into(const std::vector<Sample<M>>& got, Node& node, LockstepInbox<M>& inbox,
              const std::string& what, Invalid&& invalid) {
  for (const auto& s : got) {
    if (s.data.header().mission_id() != node.mission_id) continue;
    if (const std::optional<std::string> why = invalid(s.data)) {
      node.reject(msg::EVENT_INPUT_REJECTED, *why);
    } else if (const auto refused = inbox.put(s.data.header().seq(), s.data, what)) {
      node.reject(msg::EVENT_INPUT_REJECTED, *refused);
    }
  }
}

/// Takes every sample of `reader` and puts it into `inbox` as put_into does.
template <typename M, typename Invalid>
void take_into(Reader<M>& reader, Node& node, LockstepInbox<M>& inbox, const std::string& what,
               Invalid&& invalid) {
  std::vector<Sample<M>> got;
  reader.take(got);
  put_into(got, node, inbox, what, invalid);
}

/// Takes every sample of `reader` and keeps the newest of this mission in `latest`.
template <typename T>
void take_latest(Reader<T>& reader, const std::string& mission_id, std::optional<T>& latest) {
  std::vector<Sample<T>> got;
  reader.take(got);
  for (const auto& s : got) {
    if (s.data.header().mission_id() == mission_id) latest = s.data;
  }
}

/// Whether one of `statuses` is this mission's DONE.
template <typename Samples>
bool reports_done(const Samples& statuses, const std::string& mission_id) {
  for (const auto& s : statuses) {
    if (s.data.header().mission_id() == mission_id && s.data.state() == msg::MODE_DONE) return true;
  }
  return false;
}

}  // namespace saegt::transport
