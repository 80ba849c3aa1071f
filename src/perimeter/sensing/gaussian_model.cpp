// SPDX-License-Identifier: MIT
// The built-in sensing model `gaussian`: each detection is lost with
// probability `dropout`; a kept one reports j's position plus independent
// N(0, noise^2) on each axis.
#include <memory>

#include "perimeter/sensing/model.hpp"

namespace perimeter::sensing {

namespace {

class Gaussian final : public Model {
 public:
  explicit Gaussian(const config::SensingConfig& c) : noise_(c.noise), dropout_(c.dropout), seed_(c.seed) {}

  bool measure(const Query& q, Vec3& reported) const noexcept override {
    random::Stream s = detection_stream(seed_, q.step, q.observer, q.target);
    // Draw 0 decides the dropout, draws 1-4 the noise (normal3): the same
    // numbers whatever the other parameter is.
    const double u = s.uniform();
    if (u < dropout_) return false;  // dropout 1: every detection lost
    reported = q.position;
    if (noise_ > 0.0) reported += noise_ * s.normal3();  // N(0, noise^2) per axis
    return true;
  }

 private:
  double noise_, dropout_;
  std::uint64_t seed_;
};

}  // namespace

std::unique_ptr<Model> make_gaussian(const config::SensingConfig& config) {
  return std::make_unique<Gaussian>(config);
}

}  // namespace perimeter::sensing
