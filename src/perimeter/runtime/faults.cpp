// SPDX-License-Identifier: MIT
#include "perimeter/runtime/faults.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "perimeter/core/format.hpp"
#include "perimeter/core/error.hpp"

namespace perimeter::runtime {

void parse_fault_spec(const std::string& spec, FaultConfig& config, const std::string& flag) {
  const auto colon = spec.find(':');
  auto fail = [&](const std::string& what) {
    throw InputError(flag + " '" + spec + "': " + what +
                     " (expected TOPIC:key=value,..., TOPIC pose|cmd|status|phase, keys loss, delay, jitter)");
  };
  if (colon == std::string::npos) fail("missing ':'");
  const std::string topic = spec.substr(0, colon);
  LinkFaults* f = topic == "pose"     ? &config.pose
                  : topic == "cmd"    ? &config.cmd
                  : topic == "status" ? &config.status
                  : topic == "phase"  ? &config.phase
                                      : nullptr;
  if (!f) fail("unknown topic '" + topic + "'");
  std::size_t pos = colon + 1;
  if (pos >= spec.size()) fail("no key=value");
  while (pos < spec.size()) {
    std::size_t end = spec.find(',', pos);
    if (end == std::string::npos) end = spec.size();
    const std::string item = spec.substr(pos, end - pos);
    const auto eq = item.find('=');
    if (eq == std::string::npos) fail("'" + item + "' is not key=value");
    const std::string key = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    double v = 0;
    const auto r = std::from_chars(value.data(), value.data() + value.size(), v);
    if (r.ec != std::errc() || r.ptr != value.data() + value.size() || !std::isfinite(v)) {
      fail(key + ": expected a number, got '" + value + "'");
    }
    if (key == "loss") {
      if (v < 0 || v >= 1) fail("loss: expected a probability in [0, 1), got " + value);
      f->loss = v;
    } else if (key == "delay" || key == "jitter") {
      if (v < 0) fail(key + ": expected seconds >= 0, got " + value);
      (key == "delay" ? f->delay : f->jitter) = v;
    } else {
      fail("unknown key '" + key + "'");
    }
    pos = end + 1;
  }
}

std::string fault_spec(const char* topic, const LinkFaults& f) {
  return std::string(topic) + ":loss=" + format::general(f.loss, 17) + ",delay=" + format::general(f.delay, 17) +
         ",jitter=" + format::general(f.jitter, 17);
}

}  // namespace perimeter::runtime
