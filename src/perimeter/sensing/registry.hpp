// SPDX-License-Identifier: MIT
// The sensing models by name (`sensing.model` in a scenario). Adding one:
// docs/architecture.md, "A new sensing model".
#pragma once

#include <memory>
#include <span>
#include <string>

#include "perimeter/config/sensing_config.hpp"
#include "perimeter/sensing/model.hpp"

namespace perimeter::sensing {

using Factory = std::unique_ptr<Model> (*)(const config::SensingConfig&);

struct Registration {
  const char* name;
  Factory make;
};

/// Every registered model, in registration order.
std::span<const Registration> models() noexcept;

/// True when `name` is a registered model.
bool has_model(const std::string& name) noexcept;

/// "gaussian, ..." (for messages).
std::string model_names();

/// The model `config.model`, configured; throws perimeter::InputError
/// ("sensing.model: unknown model ...") when there is none of that name.
std::unique_ptr<Model> make_model(const config::SensingConfig& config);

}  // namespace perimeter::sensing
