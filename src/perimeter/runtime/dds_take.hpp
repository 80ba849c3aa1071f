// SPDX-License-Identifier: MIT
#pragma once
// Taking every sample a DDS reader holds, in loans of 16: the one loop of
// the transport's topics and the vehicle-stack profiles' (internal to
// src/perimeter/runtime).

#include <dds/dds.h>

#include <cstddef>

namespace perimeter::runtime {

/// Calls f(const Sample&) for each valid sample `reader` holds (taken:
/// removed from the reader), in the order DDS returns them.
template <class Sample, class F>
void take_samples(dds_entity_t reader, F&& f) {
  constexpr std::size_t kMax = 16;
  for (;;) {
    void* buf[kMax] = {nullptr};
    dds_sample_info_t info[kMax];
    const dds_return_t n = dds_take(reader, buf, info, kMax, kMax);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      if (info[i].valid_data) f(*static_cast<const Sample*>(buf[i]));
    }
    dds_return_loan(reader, buf, n);
    if (n < static_cast<dds_return_t>(kMax)) break;
  }
}

}  // namespace perimeter::runtime
