// SPDX-License-Identifier: MIT
// Shared by the campaign's files (campaign_spec.cpp: the campaign file;
// campaign_generate.cpp: scenarios from (seed, index); campaign.cpp: check
// and run; campaign_output.cpp: table, summary, files). Internal to campaign/.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "perimeter/core/format.hpp"
#include "perimeter/campaign/campaign.hpp"
#include "perimeter/core/random.hpp"

namespace perimeter::campaign::detail {

// ---------------------------------------------------------------- numbers

// Shortest text that reads back to the same double (core/format.hpp).
inline std::string num(double v) { return format::shortest(v); }

// v rounded to 6 significant digits (drawn values are rounded before use, so
// that the scenario file states them exactly and briefly).
inline double round6(double v) {
  const std::string s = format::general(v, 6);
  double out = v;
  std::from_chars(s.data(), s.data() + s.size(), out);
  return out;
}

inline std::string fixed(double v, int prec) {
  if (!std::isfinite(v)) return "";
  return format::general(v, prec);
}

// A portable generator (core/random.hpp): the same draws on every platform.
// Its state is its last number, x <- splitmix64(x), not random::Stream's
// x <- x + gamma: kept so that a campaign seed gives the scenarios it gave.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() { return s_ = random::splitmix64(s_); }
  double uniform() { return random::unit_interval(next()); }  // [0, 1)
  double draw(const Range& r) { const double u = uniform(); return r.constant() ? r.lo : round6(r.lo + (r.hi - r.lo) * u); }
  long long draw_int(const Range& r) {
    const double u = uniform();
    const auto lo = static_cast<long long>(r.lo), hi = static_cast<long long>(r.hi);
    return lo + std::min(hi - lo, static_cast<long long>(u * static_cast<double>(hi - lo + 1)));
  }
  template <class T>
  std::size_t pick(const std::vector<T>& items) {  // by weight
    double total = 0.0;
    for (const auto& it : items) total += it.weight;
    double u = uniform() * total;
    for (std::size_t k = 0; k < items.size(); ++k) {
      if (u < items[k].weight) return k;
      u -= items[k].weight;
    }
    return items.size() - 1;
  }

 private:
  std::uint64_t s_;
};

// ---------------------------------------------------------------- families

struct ParamDef {
  const char* name;
  double def_lo, def_hi;
  bool integer;
};

struct FamilyDef {
  const char* kind;
  std::vector<ParamDef> params;
};

/// A scenario index as a file name: 5 digits, zero-padded.
inline std::string fmt_index(std::size_t i) {
  char b[32];
  std::snprintf(b, sizeof b, "%05zu", i);
  return b;
}

/// The curve families and their parameters (defaults), in campaign_spec.cpp.
const std::vector<FamilyDef>& family_defs();
const FamilyDef* find_family(const std::string& kind);

}  // namespace perimeter::campaign::detail
