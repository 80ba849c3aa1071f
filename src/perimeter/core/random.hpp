// SPDX-License-Identifier: MIT
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <utility>

#include "perimeter/core/types.hpp"

/// The one random-number source of the code base: splitmix64 (Steele, Lea,
/// Flood 2014) and conversions written out here, so that every generator and
/// noise source gives the same bits on every platform, compiler and standard
/// library (std::mt19937_64 is specified, but std::uniform_real_distribution,
/// std::normal_distribution and std::shuffle are not). Draws that build one
/// value from several numbers (in_unit_ball, normal3) take them in a fixed
/// order: never draw twice within one function call's arguments, whose order
/// of evaluation is unspecified (GCC goes right to left, Clang left to right).
namespace perimeter::random {

inline constexpr std::uint64_t kGamma = 0x9E3779B97F4A7C15ull;  ///< splitmix64's increment

/// splitmix64's output function of state x + kGamma: a bijective 64-bit
/// hash, also the first number of the Stream seeded with x.
constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
  std::uint64_t z = x + kGamma;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// Uniform in [0, 1) from the top 53 bits.
constexpr double unit_interval(std::uint64_t bits) noexcept { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

/// A splitmix64 stream: the state advances by kGamma, each number is
/// splitmix64 of the state before.
class Stream {
 public:
  constexpr explicit Stream(std::uint64_t seed = 0) noexcept : state_(seed) {}

  /// Independent stream number `index` of `seed` (e.g. one per robot and
  /// purpose): the state is a hash of both.
  static constexpr Stream derive(std::uint64_t seed, std::uint64_t index) noexcept {
    return Stream(splitmix64(seed ^ splitmix64(index)));
  }

  constexpr std::uint64_t next() noexcept {
    const std::uint64_t x = state_;
    state_ += kGamma;
    return splitmix64(x);
  }

  /// Uniform in [0, 1), 53 random bits.
  constexpr double uniform() noexcept { return unit_interval(next()); }

  /// a + (b - a) u, u uniform in [0, 1): uniform between a and b.
  constexpr double uniform(double a, double b) noexcept { return a + (b - a) * uniform(); }

  /// Uniform in the unit ball: points uniform in the cube [-1, 1]^3,
  /// rejected until |p| <= 1. Each candidate is drawn z, then y, then x (the
  /// order GCC gave the layouts' former Vec3(u(), u(), u()), which the
  /// recorded scenarios' start positions keep).
  Vec3 in_unit_ball() noexcept {
    Vec3 p;
    do {
      const double z = uniform(-1.0, 1.0);
      const double y = uniform(-1.0, 1.0);
      const double x = uniform(-1.0, 1.0);
      p = Vec3(x, y, z);
    } while (p.squaredNorm() > 1.0);
    return p;
  }

  /// An index in [0, n), n >= 1: floor(u n), clamped against rounding.
  constexpr std::size_t below(std::size_t n) noexcept {
    const auto k = static_cast<std::size_t>(uniform() * static_cast<double>(n));
    return k < n ? k : n - 1;
  }

  /// Two independent N(0, 1) numbers (Box-Muller, u1 in (0, 1] so that the
  /// logarithm is finite).
  void normal_pair(double& z0, double& z1) noexcept {
    const double u1 = static_cast<double>((next() >> 11) + 1) * 0x1.0p-53;
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double a = 2.0 * std::numbers::pi * u2;
    z0 = r * std::cos(a);
    z1 = r * std::sin(a);
  }

  /// Three independent N(0, 1) numbers (x, y from one normal_pair, z from a
  /// second whose other number is dropped: four draws).
  Vec3 normal3() noexcept {
    double x, y, z, unused;
    normal_pair(x, y);
    normal_pair(z, unused);
    return Vec3(x, y, z);
  }

  constexpr std::uint64_t state() const noexcept { return state_; }

 private:
  std::uint64_t state_;
};

/// A uniform distribution object in the style of <random>: U(stream) is
/// stream.uniform(a, b).
struct Uniform {
  double a = 0.0, b = 1.0;
  double operator()(Stream& s) const noexcept { return s.uniform(a, b); }
};

/// Fisher-Yates with Stream::below: the same permutation everywhere
/// (std::shuffle's algorithm is the library's own).
template <class RandomIt>
void shuffle(RandomIt first, RandomIt last, Stream& s) {
  for (auto n = static_cast<std::size_t>(last - first); n > 1; --n) {
    using std::swap;
    swap(first[static_cast<std::ptrdiff_t>(n - 1)], first[static_cast<std::ptrdiff_t>(s.below(n))]);
  }
}

}  // namespace perimeter::random
