// Helpers shared by the camera and distortion-model tests.
#pragma once

#include <dicraster/distortion.hpp>

#include <gtest/gtest.h>

namespace dicraster::testing {

// det of the forward distortion's Jacobian d(x_d)/d(x_n) at q: where it reaches zero the model
// folds over, and the inverse has no unique branch beyond.
inline double detJacobian(const Distortion& d, const Vec2& q) {
    double J[4];
    d.distort(q, J);
    return J[0] * J[3] - J[1] * J[2];
}

// The analytic Jacobian of Distortion::distort against central differences (step 1e-6) at three
// normalised points spread over the field, and the value it returns with it against distort(q).
inline void expectJacobianMatchesFiniteDifferences(const Distortion& d) {
    const double h = 1e-6;
    for (const Vec2& q : {Vec2(0.3, -0.2), Vec2(-0.6, 0.45), Vec2(0.05, 0.7)}) {
        double J[4];
        const Vec2 value = d.distort(q, J);
        EXPECT_EQ(value, d.distort(q));
        const Vec2 dx = (d.distort(q + Vec2(h, 0)) - d.distort(q - Vec2(h, 0))) / (2 * h);
        const Vec2 dy = (d.distort(q + Vec2(0, h)) - d.distort(q - Vec2(0, h))) / (2 * h);
        EXPECT_NEAR(J[0], dx.x(), 1e-8);
        EXPECT_NEAR(J[1], dy.x(), 1e-8);
        EXPECT_NEAR(J[2], dx.y(), 1e-8);
        EXPECT_NEAR(J[3], dy.y(), 1e-8);
    }
}

}  // namespace dicraster::testing
