// SPDX-License-Identifier: MIT
#include "perimeter/config/surveillance_config.hpp"

#include <cmath>
#include <string>

#include "perimeter/core/error.hpp"
#include "perimeter/core/format.hpp"

namespace perimeter::config {

void SurveillanceConfig::validate() const {
  if (bins < 1 || bins > kMaxBins)
    throw InputError("surveillance.bins: expected an integer from 1 to 10000000, got " + std::to_string(bins));
  if (watch_distance && !(std::isfinite(*watch_distance) && *watch_distance > 0.0))
    throw InputError("surveillance.watch_distance: expected a finite distance > 0 [m], got " +
                     format::shortest(*watch_distance));
  if (from && !(std::isfinite(*from) && *from >= 0.0))
    throw InputError("surveillance.from: expected a finite time >= 0 [s], got " + format::shortest(*from));
}

}  // namespace perimeter::config
