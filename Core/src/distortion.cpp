#include <dicraster/distortion.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace dicraster {
namespace {

// OpenCV's distCoeffs order; a name per index so a refusal says which coefficient it was.
constexpr std::array<const char*, 14> kCoefficientNames = {
    "k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6", "s1", "s2", "s3", "s4", "tau_x", "tau_y"};

// Shortest round-tripping text, so a message shows the value the caller typed ("0.1").
std::string shortest(double value) {
    std::array<char, 64> buffer{};
    const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
    return std::string(buffer.data(), result.ptr);
}

std::string describe(std::size_t index, double value) {
    return std::string("distortion coefficient ") + kCoefficientNames[index] + " (index " +
           std::to_string(index) + ") = " + shortest(value);
}

// Smallest u = r^2 > 0 with 1 + 3 k1 u + 5 k2 u^2 + 7 k3 u^3 = 0 (d(r)/dr of the radial part of
// eq. 9-10), or +inf. A geometric scan brackets the first sign change; only a pair of roots closer
// together than one scan step (2 %) could be missed, and between such a pair the lens folds back
// on itself by a negligible amount.
double firstFoldRadius2(double k1, double k2, double k3) {
    const auto slope = [&](double u) { return 1.0 + u * (3.0 * k1 + u * (5.0 * k2 + u * 7.0 * k3)); };
    // Cauchy's bound on the roots of the cubic (or lower degree) polynomial in u.
    const double a[3] = {3.0 * k1, 5.0 * k2, 7.0 * k3};
    int degree = 3;
    while (degree > 0 && a[degree - 1] == 0.0) --degree;
    if (degree == 0) return std::numeric_limits<double>::infinity();
    double bound = 1.0 / std::abs(a[degree - 1]);
    for (int i = 0; i < degree - 1; ++i) bound = std::max(bound, std::abs(a[i] / a[degree - 1]));
    bound += 1.0;

    constexpr int kSteps = 2000;
    const double lo = 1e-12 * bound;
    const double ratio = std::pow(bound / lo, 1.0 / kSteps);
    double below = 0.0;
    for (int i = 0; i <= kSteps; ++i) {
        const double above = lo * std::pow(ratio, i);
        if (slope(above) <= 0.0) {
            double left = below, right = above;  // slope(left) > 0 >= slope(right)
            for (int j = 0; j < 200; ++j) {
                const double mid = 0.5 * (left + right);
                if (mid <= left || mid >= right) break;
                (slope(mid) > 0.0 ? left : right) = mid;
            }
            return left;
        }
        below = above;
    }
    return std::numeric_limits<double>::infinity();
}

}  // namespace

Distortion::Distortion(std::vector<double> opencv_coefficients)
    : coefficients_(std::move(opencv_coefficients)) {
    const std::size_t n = coefficients_.size();
    if (n != 0 && n != 4 && n != 5 && n != 8 && n != 12 && n != 14) {
        throw InputError("distortion coefficient vector has " + std::to_string(n) +
                         " entries; OpenCV's models have 0, 4, 5, 8, 12 or 14");
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (!std::isfinite(coefficients_[i])) {
            throw InputError(describe(i, coefficients_[i]) + " is not finite");
        }
    }
    // Silently dropping k4..tau_y would render a different lens than the calibration describes.
    for (std::size_t i = 5; i < n; ++i) {
        if (coefficients_[i] != 0.0) {
            throw InputError(describe(i, coefficients_[i]) + " is not implemented");
        }
    }
    const auto at = [&](std::size_t i) { return i < n ? coefficients_[i] : 0.0; };
    k1_ = at(0);
    k2_ = at(1);
    p1_ = at(2);
    p2_ = at(3);
    k3_ = at(4);
    identity_ = k1_ == 0.0 && k2_ == 0.0 && k3_ == 0.0 && p1_ == 0.0 && p2_ == 0.0;
    foldRadius_ = std::sqrt(firstFoldRadius2(k1_, k2_, k3_));
}

Distortion Distortion::brownConrady(double k1, double k2, double p1, double p2, double k3) {
    return Distortion({k1, k2, p1, p2, k3});
}

Vec2 Distortion::distort(const Vec2& normalised) const {
    const double x = normalised.x(), y = normalised.y();
    const double r2 = x * x + y * y;  // eq. 8
    const double radial = 1.0 + r2 * (k1_ + r2 * (k2_ + r2 * k3_));
    const double xy2 = 2.0 * x * y;
    return {x * radial + p1_ * xy2 + p2_ * (r2 + 2.0 * x * x),   // eq. 9
            y * radial + p1_ * (r2 + 2.0 * y * y) + p2_ * xy2};  // eq. 10
}

Vec2 Distortion::distort(const Vec2& normalised, double jacobian[4]) const {
    const double x = normalised.x(), y = normalised.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1_ + r2 * (k2_ + r2 * k3_));
    const double dradial_dr2 = k1_ + r2 * (2.0 * k2_ + 3.0 * r2 * k3_);
    const double xy2 = 2.0 * x * y;
    // d(r^2)/dx = 2x, so the radial factor contributes 2 x^2 R', 2 x y R', 2 y^2 R'.
    const double cross = xy2 * dradial_dr2 + 2.0 * (p1_ * x + p2_ * y);
    jacobian[0] = radial + 2.0 * x * x * dradial_dr2 + 2.0 * p1_ * y + 6.0 * p2_ * x;
    jacobian[1] = cross;
    jacobian[2] = cross;
    jacobian[3] = radial + 2.0 * y * y * dradial_dr2 + 6.0 * p1_ * y + 2.0 * p2_ * x;
    return {x * radial + p1_ * xy2 + p2_ * (r2 + 2.0 * x * x),
            y * radial + p1_ * (r2 + 2.0 * y * y) + p2_ * xy2};
}

bool Distortion::undistort(const Vec2& distorted, Vec2& normalised) const {
    if (!distorted.allFinite()) return false;
    if (identity_) {
        normalised = distorted;
        return true;
    }
    constexpr int kMaxIterations = 30;
    constexpr int kMaxHalvings = 30;
    constexpr double kStepTolerance = 1e-15;
    constexpr double kEps = std::numeric_limits<double>::epsilon();
    // Only the unfolded branch counts: beyond r* (or where det J <= 0, which tangential terms can
    // move slightly) a sensor point also receives rays that the lens has folded over, and e.g. a
    // strong barrel even maps some far rays through the axis to the opposite side with det J > 0.
    const double r2Limit = foldRadius_ * foldRadius_;
    const auto inside = [&](const Vec2& q) { return q.squaredNorm() < r2Limit; };
    const auto accept = [&](const Vec2& root, const double (&jac)[4], Vec2& out) {
        if (!inside(root) || !(jac[0] * jac[3] - jac[1] * jac[2] > 0.0)) return false;
        out = root;
        return true;
    };

    // q0 = x_d (eq. 17); a start beyond the fold would lead Newton onto the folded branch, so it is
    // pulled inside, where d is one-to-one and the residual can only be reduced towards our root.
    Vec2 q = distorted;
    if (!inside(q)) q *= 0.5 * foldRadius_ / q.norm();
    double J[4];
    Vec2 g = distort(q, J) - distorted;  // eq. 16
    for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
        const double det = J[0] * J[3] - J[1] * J[2];
        if (!(std::abs(det) > 0.0) || !std::isfinite(det)) return false;
        const Vec2 step((J[3] * g.x() - J[1] * g.y()) / det, (J[0] * g.y() - J[2] * g.x()) / det);
        if (!step.allFinite()) return false;
        if (step.norm() < kStepTolerance * (1.0 + q.norm())) {
            q -= step;
            return accept(q, J, normalised);
        }

        // Backtracking keeps a far-off start (strong distortion near the sensor corners) from
        // being thrown past the fold onto the other branch by one overlong Newton step.
        double scale = 1.0;
        Vec2 trial = q - step;
        double trialJ[4];
        Vec2 trialG = distort(trial, trialJ) - distorted;
        const auto better = [&] { return inside(trial) && trialG.norm() < g.norm(); };
        for (int h = 0; h < kMaxHalvings && !better(); ++h) {
            scale *= 0.5;
            trial = q - scale * step;
            trialG = distort(trial, trialJ) - distorted;
        }
        if (!better()) {
            // No step reduces the residual. That is convergence only when the residual is already
            // at the rounding level of evaluating eq. 9-10 (a few ulps of |q|); otherwise Newton
            // is stuck away from a root (no preimage on this branch).
            if (g.norm() <= 16.0 * kEps * (1.0 + q.norm())) return accept(q, J, normalised);
            return false;
        }
        q = trial;
        g = trialG;
        std::copy(trialJ, trialJ + 4, J);
    }
    return false;
}

}  // namespace dicraster
