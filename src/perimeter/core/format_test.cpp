// SPDX-License-Identifier: MIT
#include "perimeter/core/format.hpp"
#include "perimeter/core/require.hpp"
#include "perimeter/core/types.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <sstream>
#include <vector>

#include "perimeter/core/random.hpp"

namespace perimeter::format {
namespace {

// Doubles of every kind: random bit patterns (subnormals, huge, tiny),
// short decimals, and the special values.
std::vector<double> samples() {
  std::vector<double> v = {0.0, -0.0, 0.1, 0.2, 0.3, 0.65, 1.0 / 3.0, 1e21, 1e-7, 123456789012345678.0,
                           5e-324, std::numeric_limits<double>::max(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()};
  random::Stream rng(7);
  for (int k = 0; k < 20000; ++k) {
    const double d = std::bit_cast<double>(rng.next());
    v.push_back(d);
    v.push_back(static_cast<double>(static_cast<std::int64_t>(rng.next() % 2000001) - 1000000) / 1000.0);
  }
  return v;
}

TEST(Format, GeneralIsPrintfsPercentGAndTheStreamsPrecision) {
  for (const int p : {1, 4, 6, 12, 17}) {
    for (const double v : samples()) {
      char b[64];
      std::snprintf(b, sizeof b, "%.*g", p, v);
      std::ostringstream os;
      os.precision(p);
      os << v;
      ASSERT_EQ(general(v, p), b) << p << " " << b;
      ASSERT_EQ(general(v, p), os.str()) << p << " " << b;
    }
  }
}

TEST(Format, ShortestReadsBackToTheSameBitsAndIsNoLongerThan17Digits) {
  for (const double v : samples()) {
    if (!std::isfinite(v)) continue;
    const std::string s = shortest(v);
    double back = 0.0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), back);
    ASSERT_EQ(r.ptr, s.data() + s.size()) << s;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(back), std::bit_cast<std::uint64_t>(v)) << s;
    ASSERT_LE(s.size(), general(v, 17).size() + 1) << s;  // never longer than %.17g (the exponent form aside)
  }
  EXPECT_EQ(shortest(0.2), "0.2");
  EXPECT_EQ(general(0.2, 17), "0.20000000000000001");
  EXPECT_EQ(shortest(-0.0), "-0");
  std::string s = "x=";
  append_shortest(s, 1.5);
  append_general(s, 2.0 / 3.0, 4);
  EXPECT_EQ(s, "x=1.50.6667");
}

TEST(Format, GeneralOrNamedNeverPrintsNanOrInf) {
  EXPECT_EQ(general_or_named(std::numeric_limits<double>::quiet_NaN(), 4), "(not a number)");
  EXPECT_EQ(general_or_named(std::numeric_limits<double>::infinity(), 4), "(+infinite)");
  EXPECT_EQ(general_or_named(-std::numeric_limits<double>::infinity(), 4), "(-infinite)");
  EXPECT_EQ(general_or_named(0.123456, 4), "0.1235");
}

// require()/input_error() format through core/format.hpp: the same text a
// precision-17 stream gave before (the oracle here), part by part.
TEST(Format, PreconditionMessagesMatchAPrecision17Stream) {
  const double values[] = {0.1, 1.0 / 3.0, -2.5e-300, 1e22, 123456789.125, 0.0, -0.0,
                           std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(),
                           std::numeric_limits<double>::denorm_min()};
  for (const double v : values) {
    std::ostringstream want;
    want.precision(17);
    want << "x = " << v << ", n = " << 42 << ", f = " << 0.1f << ", b = " << true << ", c = " << 'q' << ", s = "
         << std::string("text") << ", v = " << Vec3(v, 1, -2).transpose();
    try {
      input_error("x = ", v, ", n = ", 42, ", f = ", 0.1f, ", b = ", true, ", c = ", 'q', ", s = ", std::string("text"),
                  ", v = ", Vec3(v, 1, -2).transpose());
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), want.str());
    }
  }
  EXPECT_NO_THROW(require(true, "never formatted"));
  EXPECT_THROW(require(false, "checked: ", 3), InputError);
}

// RFC 3629's well-formed sequences, their boundaries and the usual faults.
TEST(Format, FirstInvalidUtf8) {
  constexpr auto npos = std::string_view::npos;
  EXPECT_EQ(first_invalid_utf8(""), npos);
  EXPECT_EQ(first_invalid_utf8("fig6_6"), npos);
  EXPECT_EQ(first_invalid_utf8("\xc3\xa9t\xc3\xa9 \xe2\x82\xac \xf0\x9f\x9a\x81"), npos);  // été € 🚁
  EXPECT_EQ(first_invalid_utf8("\xef\xbf\xbf\xf4\x8f\xbf\xbf"), npos);                  // U+FFFF, U+10FFFF
  EXPECT_EQ(first_invalid_utf8("a\xffb"), 1U);              // never a lead byte
  EXPECT_EQ(first_invalid_utf8("ab\x80"), 2U);              // a lone continuation
  EXPECT_EQ(first_invalid_utf8("\xc0\xaf"), 0U);           // overlong '/'
  EXPECT_EQ(first_invalid_utf8("\xe0\x80\xaf"), 0U);      // overlong, three bytes
  EXPECT_EQ(first_invalid_utf8("x\xed\xa0\x80"), 1U);     // a surrogate (U+D800)
  EXPECT_EQ(first_invalid_utf8("\xf4\x90\x80\x80"), 0U); // above U+10FFFF
  EXPECT_EQ(first_invalid_utf8("ok\xe2\x82"), 2U);         // truncated at the end
}

}  // namespace
}  // namespace perimeter::format
