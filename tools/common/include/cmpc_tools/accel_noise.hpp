// What a plant node does to the accelerometers it publishes (plant.noise, plant.bias0..3,
// plant.dropout): one generator for the LIP node (tools/sil) and the MuJoCo node (tools/physics), so
// that the same seed gives the same readings in both. The draws per reading, in order: one uniform
// for the dropout (only when dropout > 0), then two Gaussians (x, y; only when noise > 0), each from
// two uniforms (Box-Muller).
#pragma once
#include <cmath>
#include <cstdint>

#include "cmpc_tools/splitmix64.hpp"

namespace cmpc::tools {

class AccelNoise {
 public:
  // noise_mps2: standard deviation of the Gaussian noise (m/s^2); dropout: probability in [0, 1]
  // that a sensor skips a period.
  AccelNoise(double noise_mps2, double dropout, std::uint64_t seed) : noise_(noise_mps2), dropout_(dropout), rng_(seed) {}

  // False when the sensor skips this period; else adds bias (m/s^2) and the noise to the reading.
  bool apply(double bias_mps2, double& ax_mps2, double& ay_mps2) {
    if (dropout_ > 0.0 && rng_.chance(dropout_)) return false;
    ax_mps2 += bias_mps2;
    ay_mps2 += bias_mps2;
    if (noise_ > 0.0) {
      ax_mps2 += noise_ * gaussian();
      ay_mps2 += noise_ * gaussian();
    }
    return true;
  }

 private:
  double gaussian() {
    // Box-Muller on two uniforms in (0, 1].
    const double u1 = 1.0 - rng_.unit(), u2 = rng_.unit();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

  double noise_, dropout_;
  SplitMix64 rng_;
};

}  // namespace cmpc::tools
