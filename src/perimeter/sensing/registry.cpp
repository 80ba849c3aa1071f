// SPDX-License-Identifier: MIT
#include "perimeter/sensing/registry.hpp"

#include "perimeter/core/error.hpp"

namespace perimeter::sensing {

// Each model's factory, defined in its own file.
std::unique_ptr<Model> make_gaussian(const config::SensingConfig& config);

namespace {

// The registration table: one line per model.
constexpr Registration kModels[] = {
    {"gaussian", &make_gaussian},
};

}  // namespace

std::span<const Registration> models() noexcept { return kModels; }

bool has_model(const std::string& name) noexcept {
  for (const Registration& r : kModels) {
    if (name == r.name) return true;
  }
  return false;
}

std::string model_names() {
  std::string s;
  for (const Registration& r : kModels) s += (s.empty() ? "" : ", ") + std::string(r.name);
  return s;
}

std::unique_ptr<Model> make_model(const config::SensingConfig& config) {
  for (const Registration& r : kModels) {
    if (config.model == r.name) return r.make(config);
  }
  throw InputError("sensing.model: unknown model '" + config.model + "' (expected " + model_names() + ")");
}

}  // namespace perimeter::sensing
