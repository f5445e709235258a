// Helpers shared by the camera and distortion-model tests.
#pragma once

#include <dicraster/distortion.hpp>

namespace dicraster::testing {

// det of the forward distortion's Jacobian d(x_d)/d(x_n) at q: where it reaches zero the model
// folds over, and the inverse has no unique branch beyond.
inline double detJacobian(const Distortion& d, const Vec2& q) {
    double J[4];
    d.distort(q, J);
    return J[0] * J[3] - J[1] * J[2];
}

}  // namespace dicraster::testing
