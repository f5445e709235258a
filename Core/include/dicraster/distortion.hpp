// Lens distortion stored exactly as OpenCV's distCoeffs vector:
//   (k1, k2, p1, p2[, k3[, k4, k5, k6[, s1, s2, s3, s4[, tau_x, tau_y]]]])
// with OpenCV's model (cv::projectPoints), for a normalised point (x, y), r^2 = x^2 + y^2:
//   R   = (1 + k1 r^2 + k2 r^4 + k3 r^6) / (1 + k4 r^2 + k5 r^4 + k6 r^6)        rational radial
//   x'' = x R + 2 p1 x y + p2 (r^2 + 2 x^2) + s1 r^2 + s2 r^4                   tangential, thin
//   y'' = y R + p1 (r^2 + 2 y^2) + 2 p2 x y + s3 r^2 + s4 r^4                   prism
//   (x_d, y_d) = tilt(x'', y''): the projective map of cv::computeTiltProjectionMatrix(tau_x, tau_y)
// (eq. 9-10 are the case k4..tau_y = 0). The model is picked once per lens: Brown-Conrady when
// every coefficient beyond k3 is zero (the 5-coefficient path, with no rational, prism or tilt
// work), the full model otherwise. A vector of another length than 0, 4, 5, 8, 12 or 14, a
// non-finite coefficient, or |tau| >= pi/2 (the tilted sensor would be edge-on) is refused with
// InputError.
#pragma once

#include <dicraster/math.hpp>

#include <array>
#include <limits>
#include <vector>

namespace dicraster {

class Distortion {
public:
    // None: the identity (no solve anywhere). BrownConrady: k1, k2, p1, p2, k3 only. Full: any of
    // k4..tau_y is non-zero.
    enum class Model { None, BrownConrady, Full };

    Distortion() = default;
    explicit Distortion(std::vector<double> opencv_coefficients);  // throws InputError

    static Distortion brownConrady(double k1, double k2, double p1, double p2, double k3 = 0.0);

    const std::vector<double>& coefficients() const { return coefficients_; }
    bool isIdentity() const { return model_ == Model::None; }
    Model model() const { return model_; }

    // Forward model: ideal normalised -> distorted normalised.
    Vec2 distort(const Vec2& normalised) const;
    // The forward model and its Jacobian d(x_d, y_d)/d(x_n, y_n), row-major.
    Vec2 distort(const Vec2& normalised, double jacobian[4]) const;

    // Inverse (eq. 16-17). The tilt is undone in closed form; the rest by damped Newton from
    // q0 = x_d and, where that fails, from the root of the radial equation along x_d. Returns
    // false, leaving `normalised` unspecified, when no root is found on the unfolded branch:
    // |x_n| < foldRadius(), det J > 0 and a residual at the rounding level of the model. A tilted
    // lens also refuses points behind its sensor and those so near its horizon (|x_d| beyond about
    // 1e6) that the forward map could not reproduce them.
    bool undistort(const Vec2& distorted, Vec2& normalised) const;

    // OpenCV's coefficients by name (0 where the vector is shorter).
    double coefficient(int index) const { return c_.at(index); }  // index 0..13
    double k1() const { return c_[0]; }
    double k2() const { return c_[1]; }
    double p1() const { return c_[2]; }
    double p2() const { return c_[3]; }
    double k3() const { return c_[4]; }
    double k4() const { return c_[5]; }
    double k5() const { return c_[6]; }
    double k6() const { return c_[7]; }
    double tauX() const { return c_[12]; }
    double tauY() const { return c_[13]; }

    // Radius r* of the first radial fold: the smallest r > 0 where the radial image
    // rho(r) = r R(r^2) stops increasing, i.e. d rho / dr = 0, or where the denominator of R
    // reaches 0 (a pole: beyond it rays land on the opposite side). +inf if neither happens.
    // Brown-Conrady: d rho/dr = 1 + 3 k1 r^2 + 5 k2 r^4 + 7 k3 r^6. Rational, R = N/D with u = r^2:
    // d rho/dr = (N D + 2 u (N' D - N D')) / D^2, whose numerator is a degree-6 polynomial in u.
    // Inside r* the radial model is one-to-one; undistort only returns roots with |x_n| < r*.
    double foldRadius() const { return foldRadius_; }

    // An upper bound on |x''| (the point before the tilt) over the disc |x_n| < r*: rho(r*) plus
    // the largest tangential and prism term there. A sensor point whose untilted distorted
    // coordinate lies beyond it has no admissible preimage and is refused without a solve. +inf
    // when r* is (the lens does not fold).
    double unfoldedReach() const { return reach_; }

private:
    std::vector<double> coefficients_;
    std::array<double, 14> c_{};  // zero-padded copy of coefficients_
    Model model_ = Model::None;
    bool tilted_ = false;
    std::array<double, 9> tilt_{}, invTilt_{};  // row-major; forward and inverse projective maps
    double foldRadius_ = std::numeric_limits<double>::infinity();
    double reach_ = std::numeric_limits<double>::infinity();
};

}  // namespace dicraster
