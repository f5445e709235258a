// Lens distortion stored exactly as OpenCV's distCoeffs vector:
//   (k1, k2, p1, p2[, k3[, k4, k5, k6[, s1, s2, s3, s4[, tau_x, tau_y]]]])
// so that every OpenCV model fits the type. Implemented: the 5-coefficient Brown–Conrady model
// (eq. 9–10). A vector of another length than 0, 4, 5, 8, 12 or 14, or one carrying a non-zero
// coefficient beyond k3, is refused with InputError rather than silently ignored.
#pragma once

#include <dicraster/math.hpp>

#include <limits>
#include <vector>

namespace dicraster {

class Distortion {
public:
    Distortion() = default;
    explicit Distortion(std::vector<double> opencv_coefficients);  // throws InputError

    static Distortion brownConrady(double k1, double k2, double p1, double p2, double k3 = 0.0);

    const std::vector<double>& coefficients() const { return coefficients_; }
    bool isIdentity() const { return identity_; }

    // Forward model (eq. 9–10): ideal normalised -> distorted normalised.
    Vec2 distort(const Vec2& normalised) const;
    // The forward model and its Jacobian d(x_d, y_d)/d(x_n, y_n), row-major.
    Vec2 distort(const Vec2& normalised, double jacobian[4]) const;

    // Inverse (eq. 16–17) by Newton from q0 = x_d. Returns false, leaving `normalised` unspecified,
    // when it does not converge or the Jacobian's determinant is <= 0 at the solution (the model
    // folds over there and the inverse is not unique).
    bool undistort(const Vec2& distorted, Vec2& normalised) const;

    double k1() const { return k1_; }
    double k2() const { return k2_; }
    double k3() const { return k3_; }
    double p1() const { return p1_; }
    double p2() const { return p2_; }

    // Radius r* of the first radial fold, where d(r x_hat)/dr = 1 + 3 k1 r^2 + 5 k2 r^4 + 7 k3 r^6
    // first reaches 0 (+inf if never). Inside it the radial model is one-to-one; undistort only
    // returns roots with |x_n| < r*, so a ray from beyond the fold is never reported as valid.
    double foldRadius() const { return foldRadius_; }

private:
    std::vector<double> coefficients_;
    double k1_ = 0, k2_ = 0, k3_ = 0, p1_ = 0, p2_ = 0;
    bool identity_ = true;
    double foldRadius_ = std::numeric_limits<double>::infinity();
};

}  // namespace dicraster
