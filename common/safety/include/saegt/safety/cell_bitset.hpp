#pragma once
/// @file
/// A per-cell bit set stored row by row in 64-bit words, with span queries used by the safe-set
/// and frontier computations (a span of a row is tested or counted 64 cells per operation).

#include <algorithm>
#include <cstdint>
#include <vector>

#include "saegt/core/types.hpp"

namespace saegt::safety {

/// Bits for an nx-by-ny grid, row-aligned (each row starts a new word).
class CellBitset {
 public:
  CellBitset() = default;
  CellBitset(int nx, int ny)
      : words_per_row_((nx + 63) / 64),
        words_(static_cast<std::size_t>(ny) * ((nx + 63) / 64), 0) {}

  bool test(int ix, int iy) const { return (words_[word_index(ix, iy)] >> (ix & 63)) & 1u; }
  void set(int ix, int iy) { words_[word_index(ix, iy)] |= std::uint64_t{1} << (ix & 63); }
  void reset(int ix, int iy) { words_[word_index(ix, iy)] &= ~(std::uint64_t{1} << (ix & 63)); }

  /// True when some bit in columns [lo, hi] of row iy is clear. O((hi - lo) / 64 + 1).
  bool any_clear(int iy, int lo, int hi) const;
  /// Lowest (or, with `highest`, highest) clear column in [lo, hi] of row iy, or -1.
  /// O((hi - lo) / 64 + 1).
  int find_clear(int iy, int lo, int hi, bool highest) const;
  /// Number of clear bits in columns [lo, hi] of row iy. O((hi - lo) / 64 + 1).
  int count_clear(int iy, int lo, int hi) const;
  /// Sets columns [lo, hi] of row iy and calls `on_new(ix)` for every bit that was clear.
  template <typename F>
  void set_span(int iy, int lo, int hi, F&& on_new);
  /// Calls f(ix) for every set bit of row iy in columns [lo, hi], in increasing ix.
  template <typename F>
  void for_each_set(int iy, int lo, int hi, F&& f) const;

  int words_per_row() const { return words_per_row_; }

 private:
  std::size_t word_index(int ix, int iy) const {
    return static_cast<std::size_t>(iy) * words_per_row_ + static_cast<std::size_t>(ix >> 6);
  }
  static std::uint64_t span_mask(int word, int lo, int hi) {
    const int a = std::max(lo - word * 64, 0);
    const int b = std::min(hi - word * 64, 63);
    const std::uint64_t upper = b == 63 ? ~std::uint64_t{0} : ((std::uint64_t{1} << (b + 1)) - 1);
    return upper & (~std::uint64_t{0} << a);
  }

  int words_per_row_ = 0;
  std::vector<std::uint64_t> words_;
};

inline bool CellBitset::any_clear(int iy, int lo, int hi) const {
  const std::uint64_t* row = words_.data() + static_cast<std::size_t>(iy) * words_per_row_;
  for (int w = lo >> 6; w <= (hi >> 6); ++w) {
    if (~row[w] & span_mask(w, lo, hi)) return true;
  }
  return false;
}

inline int CellBitset::find_clear(int iy, int lo, int hi, bool highest) const {
  const std::uint64_t* row = words_.data() + static_cast<std::size_t>(iy) * words_per_row_;
  if (highest) {
    for (int w = hi >> 6; w >= (lo >> 6); --w) {
      const std::uint64_t bits = ~row[w] & span_mask(w, lo, hi);
      if (bits) return w * 64 + 63 - __builtin_clzll(bits);
    }
  } else {
    for (int w = lo >> 6; w <= (hi >> 6); ++w) {
      const std::uint64_t bits = ~row[w] & span_mask(w, lo, hi);
      if (bits) return w * 64 + __builtin_ctzll(bits);
    }
  }
  return -1;
}

inline int CellBitset::count_clear(int iy, int lo, int hi) const {
  const std::uint64_t* row = words_.data() + static_cast<std::size_t>(iy) * words_per_row_;
  int count = 0;
  for (int w = lo >> 6; w <= (hi >> 6); ++w) {
    count += __builtin_popcountll(~row[w] & span_mask(w, lo, hi));
  }
  return count;
}

template <typename F>
void CellBitset::set_span(int iy, int lo, int hi, F&& on_new) {
  std::uint64_t* row = words_.data() + static_cast<std::size_t>(iy) * words_per_row_;
  for (int w = lo >> 6; w <= (hi >> 6); ++w) {
    std::uint64_t fresh = ~row[w] & span_mask(w, lo, hi);
    row[w] |= fresh;
    while (fresh) {
      const int bit = __builtin_ctzll(fresh);
      on_new(w * 64 + bit);
      fresh &= fresh - 1;
    }
  }
}

template <typename F>
void CellBitset::for_each_set(int iy, int lo, int hi, F&& f) const {
  const std::uint64_t* row = words_.data() + static_cast<std::size_t>(iy) * words_per_row_;
  for (int w = lo >> 6; w <= (hi >> 6); ++w) {
    std::uint64_t bits = row[w] & span_mask(w, lo, hi);
    while (bits) {
      const int bit = __builtin_ctzll(bits);
      f(w * 64 + bit);
      bits &= bits - 1;
    }
  }
}

}  // namespace saegt::safety
