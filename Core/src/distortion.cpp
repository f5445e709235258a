#include <dicraster/distortion.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <utility>

namespace dicraster {
namespace {

using Coefficients = std::array<double, 14>;
constexpr double kEps = std::numeric_limits<double>::epsilon();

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

// ------------------------------------------------------------------------------------------------
// Forward models. Each evaluates the map and, when J is given, its Jacobian (row-major).

// Eq. 9-10, the 5-coefficient path: no rational, prism or tilt terms are evaluated at all.
struct BrownConrady {
    double k1, k2, p1, p2, k3;
    explicit BrownConrady(const Coefficients& c) : k1(c[0]), k2(c[1]), p1(c[2]), p2(c[3]), k3(c[4]) {}

    Vec2 operator()(const Vec2& q, double* J) const {
        const double x = q.x(), y = q.y();
        const double r2 = x * x + y * y;  // eq. 8
        const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
        const double xy2 = 2.0 * x * y;
        if (J) {
            const double dradial_dr2 = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);
            // d(r^2)/dx = 2x, so the radial factor contributes 2 x^2 R', 2 x y R', 2 y^2 R'.
            const double cross = xy2 * dradial_dr2 + 2.0 * (p1 * x + p2 * y);
            J[0] = radial + 2.0 * x * x * dradial_dr2 + 2.0 * p1 * y + 6.0 * p2 * x;
            J[1] = cross;
            J[2] = cross;
            J[3] = radial + 2.0 * y * y * dradial_dr2 + 6.0 * p1 * y + 2.0 * p2 * x;
        }
        return {x * radial + p1 * xy2 + p2 * (r2 + 2.0 * x * x),   // eq. 9
                y * radial + p1 * (r2 + 2.0 * y * y) + p2 * xy2};  // eq. 10
    }
    // rho(r) = r R(r^2) along a ray, and d rho / dr.
    double radial(double r, double& slope) const {
        const double u = r * r;
        const double R = 1.0 + u * (k1 + u * (k2 + u * k3));
        slope = R + 2.0 * u * (k1 + u * (2.0 * k2 + 3.0 * u * k3));
        return r * R;
    }
    // The largest term summed in eq. 9-10 at q: their rounding bounds how small a residual gets.
    double magnitude(const Vec2& q) const {
        const double u = q.squaredNorm();
        return std::sqrt(u) * (1.0 + u * (std::abs(k1) + u * (std::abs(k2) + u * std::abs(k3)))) +
               3.0 * (std::abs(p1) + std::abs(p2)) * u;
    }
};

// OpenCV's rational, tangential and thin-prism terms (the point before the tilt), written in
// cv::projectPoints' order of operations.
struct Untilted {
    const Coefficients& c;

    Vec2 operator()(const Vec2& q, double* J) const {
        const double x = q.x(), y = q.y();
        const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
        const double cdist = 1.0 + c[0] * r2 + c[1] * r4 + c[4] * r6;
        const double icdist2 = 1.0 / (1.0 + c[5] * r2 + c[6] * r4 + c[7] * r6);
        const double a1 = 2.0 * x * y, a2 = r2 + 2.0 * x * x, a3 = r2 + 2.0 * y * y;
        if (J) {
            const double R = cdist * icdist2;
            const double dN = c[0] + 2.0 * c[1] * r2 + 3.0 * c[4] * r4;
            const double dD = c[5] + 2.0 * c[6] * r2 + 3.0 * c[7] * r4;
            const double dR = (dN - R * dD) * icdist2;  // d(N/D)/d(r^2)
            const double sx = c[8] + 2.0 * c[9] * r2, sy = c[10] + 2.0 * c[11] * r2;  // prism'
            const double cross = a1 * dR + 2.0 * (c[2] * x + c[3] * y);
            J[0] = R + 2.0 * x * x * dR + 2.0 * c[2] * y + 6.0 * c[3] * x + 2.0 * x * sx;
            J[1] = cross + 2.0 * y * sx;
            J[2] = cross + 2.0 * x * sy;
            J[3] = R + 2.0 * y * y * dR + 6.0 * c[2] * y + 2.0 * c[3] * x + 2.0 * y * sy;
        }
        return {x * cdist * icdist2 + c[2] * a1 + c[3] * a2 + c[8] * r2 + c[9] * r4,
                y * cdist * icdist2 + c[2] * a3 + c[3] * a1 + c[10] * r2 + c[11] * r4};
    }
    double radial(double r, double& slope) const {
        const double u = r * r;
        const double N = 1.0 + u * (c[0] + u * (c[1] + u * c[4]));
        const double D = 1.0 + u * (c[5] + u * (c[6] + u * c[7]));
        const double dN = c[0] + u * (2.0 * c[1] + 3.0 * u * c[4]);
        const double dD = c[5] + u * (2.0 * c[6] + 3.0 * u * c[7]);
        const double R = N / D;
        slope = R + 2.0 * u * (dN - R * dD) / D;
        return r * R;
    }
    // N / D rounds by a few ulps of (|N| terms + |R| |D| terms) / |D|.
    double magnitude(const Vec2& q) const {
        const double u = q.squaredNorm();
        const double nAbs = 1.0 + u * (std::abs(c[0]) + u * (std::abs(c[1]) + u * std::abs(c[4])));
        const double dAbs = 1.0 + u * (std::abs(c[5]) + u * (std::abs(c[6]) + u * std::abs(c[7])));
        const double N = 1.0 + u * (c[0] + u * (c[1] + u * c[4]));
        const double D = 1.0 + u * (c[5] + u * (c[6] + u * c[7]));
        return std::sqrt(u) * (nAbs + std::abs(N / D) * dAbs) / std::abs(D) +
               3.0 * (std::abs(c[2]) + std::abs(c[3])) * u +
               (std::abs(c[8]) + std::abs(c[10])) * u + (std::abs(c[9]) + std::abs(c[11])) * u * u;
    }
};

// The tilted sensor: x_d = (M p)_{0,1} / (M p)_2 for p = (x'', y'', 1), cv::projectPoints'
// convention included (a zero divisor divides by 1). With J given on entry as d x''/d x_n it
// leaves the chain rule's product there.
Vec2 applyTilt(const std::array<double, 9>& M, const Vec2& p, double* J) {
    const double v0 = M[0] * p.x() + M[1] * p.y() + M[2];
    const double v1 = M[3] * p.x() + M[4] * p.y() + M[5];
    const double v2 = M[6] * p.x() + M[7] * p.y() + M[8];
    const double inv = v2 != 0.0 ? 1.0 / v2 : 1.0;
    const Vec2 out(inv * v0, inv * v1);
    if (J) {
        const double T[4] = {inv * (M[0] - out.x() * M[6]), inv * (M[1] - out.x() * M[7]),
                             inv * (M[3] - out.y() * M[6]), inv * (M[4] - out.y() * M[7])};
        const double F[4] = {J[0], J[1], J[2], J[3]};
        J[0] = T[0] * F[0] + T[1] * F[2];
        J[1] = T[0] * F[1] + T[1] * F[3];
        J[2] = T[2] * F[0] + T[3] * F[2];
        J[3] = T[2] * F[1] + T[3] * F[3];
    }
    return out;
}

// ------------------------------------------------------------------------------------------------
// The first radial fold.

double polynomial(const double* a, int n, double u) {
    double v = 0.0;
    for (int i = n - 1; i >= 0; --i) v = v * u + a[i];
    return v;
}

// Cauchy's bounds on the moduli of the roots of a[0] + a[1] u + ... with a[0] != 0: every root
// has lower <= |u| <= upper (upper = 0, lower = inf for a constant).
void rootBounds(const double* a, int n, double& lower, double& upper) {
    int degree = n - 1;
    while (degree > 0 && a[degree] == 0.0) --degree;
    lower = std::numeric_limits<double>::infinity(), upper = 0.0;
    if (degree == 0) return;
    double top = 0.0, bottom = 0.0;
    for (int i = 0; i < degree; ++i) top = std::max(top, std::abs(a[i] / a[degree]));
    for (int i = 1; i <= degree; ++i) bottom = std::max(bottom, std::abs(a[i] / a[0]));
    upper = 1.0 + top;
    lower = 1.0 / (1.0 + bottom);
}

// Smallest u = r^2 > 0 where rho(r) = r N(u) / D(u) stops being increasing and finite: the first
// root of P = N D + 2u (N' D - N D') (the numerator of d rho/dr; for D = 1 it is
// 1 + 3 k1 u + 5 k2 u^2 + 7 k3 u^3) or of D (a pole), or +inf. A geometric scan in 1 % steps
// between Cauchy's bounds on the roots brackets the first sign change (the bounds, not a fixed
// range: k3 = -3e-288 puts the upper one at 1e288 while the first root is below 1); only a pair of
// roots closer together than one step could be missed, and between such a pair the lens folds back
// on itself by a negligible amount. `pole` tells which of the two ends the unfolded branch.
double firstFoldRadius2(const Coefficients& c, bool& pole) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const double N[4] = {1.0, c[0], c[1], c[4]}, D[4] = {1.0, c[5], c[6], c[7]};
    double P[7] = {};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) P[i + j] += N[i] * D[j];
    for (int i = 1; i < 4; ++i)  // 2u (N' D - N D'): u^i from the derivative times u^j
        for (int j = 0; j < 4; ++j) P[i + j] += 2.0 * i * (N[i] * D[j] - N[j] * D[i]);
    const auto admissible = [&](double u) { return polynomial(P, 7, u) > 0.0 && polynomial(D, 4, u) > 0.0; };
    double lowerP, upperP, lowerD, upperD;
    rootBounds(P, 7, lowerP, upperP);
    rootBounds(D, 4, lowerD, upperD);
    pole = false;
    // No root at all, or none below u = 1e300 (r = 1e150): no fold that any ray could reach.
    const double hi = std::min(2.0 * std::max(upperP, upperD), 1e300);
    const double lo = 0.5 * std::min(lowerP, lowerD);
    if (!(lo < hi)) return kInf;

    constexpr double kRatio = 1.01;
    double below = 0.0;
    for (double above = lo; above <= hi * kRatio; above *= kRatio) {
        if (!admissible(above)) {
            double left = below, right = above;  // admissible(left), !admissible(right)
            for (int j = 0; j < 200; ++j) {
                const double mid = 0.5 * (left + right);
                if (mid <= left || mid >= right) break;
                (admissible(mid) ? left : right) = mid;
            }
            pole = polynomial(P, 7, right) > 0.0;
            return left;
        }
        below = above;
    }
    return kInf;
}

// ------------------------------------------------------------------------------------------------
// The inverse.

struct Branch {
    double rStar;  // fold radius
    double reach;  // bound on |x''| over |x_n| < r*
};

// Damped Newton on f(q) = target from q, staying inside r*. Accepts a root only where the
// residual is at the rounding level of evaluating f (a small step alone is no proof: where |J| is
// huge it is tiny while the residual is not, fuzz finding 3), |q| < r* and det J > 0.
// A point without a preimage costs at most `budget` model evaluations, often fewer: Newton stops
// once it has crawled for kMaxSlow iterations (|g| falling by less than 10 % each), the sign of a
// non-zero minimum of |g| rather than of a root.
template <class Model>
bool newton(const Model& f, const Vec2& target, Vec2 q, const Branch& branch, int budget, Vec2& root) {
    constexpr int kMaxIterations = 40;
    constexpr int kMaxHalvings = 30;
    constexpr int kMaxSlow = 8;
    constexpr double kStepTolerance = 1e-15;
    // A hair inside r*, so that |q| < r* holds for the rounded norm too, not only q.q < r*^2.
    const double rLimit = branch.rStar * (1.0 - 4.0 * kEps), r2Limit = rLimit * rLimit;
    const double targetNorm = target.norm();
    const auto inside = [&](const Vec2& v) { return v.squaredNorm() < r2Limit; };
    const auto converged = [&](const Vec2& at, const Vec2& residual) {
        return residual.norm() <= 16.0 * kEps * (1.0 + at.norm() + targetNorm + f.magnitude(at));
    };
    const auto accept = [&](const Vec2& at, const double (&jac)[4]) {
        if (!inside(at) || !(jac[0] * jac[3] - jac[1] * jac[2] > 0.0)) return false;
        root = at;
        return true;
    };

    double J[4];
    Vec2 g = f(q, J) - target;  // eq. 16
    int evaluations = 1, slow = 0;
    for (int iteration = 0; iteration < kMaxIterations && evaluations < budget && slow < kMaxSlow; ++iteration) {
        const double det = J[0] * J[3] - J[1] * J[2];
        if (!(std::abs(det) > 0.0) || !std::isfinite(det)) return false;
        const Vec2 step((J[3] * g.x() - J[1] * g.y()) / det, (J[0] * g.y() - J[2] * g.x()) / det);
        if (!step.allFinite()) return false;
        if (step.norm() < kStepTolerance * (1.0 + q.norm()) && converged(q, g)) return accept(q, J);

        // Backtracking keeps a far-off start (strong distortion near the sensor corners) from
        // being thrown past the fold onto the other branch by one overlong Newton step.
        double scale = 1.0;
        Vec2 trial = q - step;
        double trialJ[4];
        Vec2 trialG = f(trial, trialJ) - target;
        ++evaluations;
        const double gNorm = g.norm();
        const auto better = [&] { return inside(trial) && trialG.norm() < gNorm; };
        for (int h = 0; h < kMaxHalvings && evaluations < budget && !better(); ++h) {
            scale *= 0.5;
            trial = q - scale * step;
            trialG = f(trial, trialJ) - target;
            ++evaluations;
        }
        // No step reduces the residual: convergence only at the rounding level, otherwise
        // Newton is stuck away from a root (no preimage on this branch from here).
        if (!better()) return converged(q, g) && accept(q, J);
        slow = trialG.norm() > 0.9 * gNorm ? slow + 1 : 0;
        q = trial;
        g = trialG;
        std::copy(trialJ, trialJ + 4, J);
    }
    return converged(q, g) && accept(q, J);
}

// The root of rho(r) = rho_d on [0, r*), where rho increases: Newton safeguarded by bisection.
// Where rho_d is beyond rho(r*) it ends just inside r*.
template <class Model>
double radialRoot(const Model& f, double rhoD, double rStar) {
    double lo = 0.0, hi = rStar, slope = 0.0;
    if (!std::isfinite(hi)) {  // no fold: rho grows without bound, so doubling brackets the root
        hi = std::max(rhoD, 1e-300);
        for (int i = 0; i < 2100 && f.radial(hi, slope) < rhoD; ++i) hi *= 2.0;
    }
    double r = std::min(rhoD, hi);
    for (int i = 0; i < 200 && hi - lo > 2.0 * kEps * hi; ++i) {
        const double v = f.radial(r, slope) - rhoD;
        if (v == 0.0) break;
        (v < 0.0 ? lo : hi) = r;  // a NaN (overflow far out) counts as too far
        double next = r - v / slope;
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        const bool done = std::abs(next - r) <= 2.0 * kEps * r;
        r = next;
        if (done) break;
    }
    return std::min(r, rStar * (1.0 - 1e-12));
}

template <class Model>
bool solve(const Model& f, const Vec2& target, const Branch& branch, Vec2& normalised) {
    // Nothing inside r* maps beyond the reach: refuse without a solve (fuzz finding 4: these points
    // cost Newton its full budget, tens of seconds per Renderer on a folding lens).
    const double rhoD = target.norm();
    if (!(rhoD <= branch.reach)) return false;

    // q0 = x_d (eq. 17); a start beyond the fold would lead Newton onto the folded branch, so it is
    // pulled inside, where the radial map is one-to-one and the residual only falls towards our root.
    Vec2 q0 = target;
    if (!(q0.squaredNorm() < branch.rStar * branch.rStar)) q0 *= 0.5 * branch.rStar / q0.norm();
    // A realistic lens converges in 3-8 evaluations from here; the budget only bounds the cost of
    // points without a preimage (half the old 30 x 30 in all), the second start is the robust one.
    if (newton(f, target, q0, branch, 60, normalised)) return true;

    // Where the lens stretches x_n a lot, Newton from x_d crawls (|q| shrinks by ~6/7 a step where
    // k3 r^6 dominates) or stalls near the fold (fuzz finding 2; the hard suite's strong
    // pincushion). The radial equation along x_d, solved exactly, starts it next to the root.
    if (!(rhoD > 0.0)) return false;
    const double r1 = radialRoot(f, rhoD, branch.rStar);
    const Vec2 q1 = target * (r1 / rhoD);
    if (!q1.allFinite() || q1 == q0) return false;
    return newton(f, target, q1, branch, 100, normalised);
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
        c_[i] = coefficients_[i];
    }
    // cos(tau_x) cos(tau_y) is the tilt's projective scale; at |tau| = pi/2 the sensor is edge-on.
    for (std::size_t i = 12; i < n; ++i) {
        if (!(std::abs(coefficients_[i]) < 0.5 * std::numbers::pi)) {
            throw InputError(describe(i, coefficients_[i]) +
                             " is a sensor tilt of 90 degrees or more (|tau| must be < pi/2)");
        }
    }
    const bool any = std::any_of(c_.begin(), c_.end(), [](double v) { return v != 0.0; });
    const bool beyondK3 = std::any_of(c_.begin() + 5, c_.end(), [](double v) { return v != 0.0; });
    model_ = !any ? Model::None : beyondK3 ? Model::Full : Model::BrownConrady;
    tilted_ = c_[12] != 0.0 || c_[13] != 0.0;
    if (tilted_) {
        // cv::computeTiltProjectionMatrix: R = R_y(tau_y) R_x(tau_x), M = P_z R with P_z the
        // projection back onto the untilted image plane; M^-1 = R^T P_z^-1.
        const double ctx = std::cos(c_[12]), stx = std::sin(c_[12]);
        const double cty = std::cos(c_[13]), sty = std::sin(c_[13]);
        Mat3 rotX, rotY, projZ, invProjZ;
        rotX << 1, 0, 0, 0, ctx, stx, 0, -stx, ctx;
        rotY << cty, 0, -sty, 0, 1, 0, sty, 0, cty;
        const Mat3 rotXY = rotY * rotX;
        projZ << rotXY(2, 2), 0, -rotXY(0, 2), 0, rotXY(2, 2), -rotXY(1, 2), 0, 0, 1;
        const double inv = 1.0 / rotXY(2, 2);
        invProjZ << inv, 0, inv * rotXY(0, 2), 0, inv, inv * rotXY(1, 2), 0, 0, 1;
        const Mat3 M = projZ * rotXY, invM = rotXY.transpose() * invProjZ;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) tilt_[3 * i + j] = M(i, j), invTilt_[3 * i + j] = invM(i, j);
    }
    bool pole = false;
    const double u = firstFoldRadius2(c_, pole);
    foldRadius_ = std::sqrt(u);
    // Towards a pole rho grows without bound (it increases up to it): no reach to refuse beyond.
    if (std::isfinite(u) && !pole) {
        double slope = 0.0;
        const double rho = Untilted{c_}.radial(foldRadius_, slope);
        const double tangential = 3.0 * (std::abs(c_[2]) + std::abs(c_[3])) * u;
        const double prism = std::hypot(std::abs(c_[8]) * u + std::abs(c_[9]) * u * u,
                                        std::abs(c_[10]) * u + std::abs(c_[11]) * u * u);
        // A relative margin for the rounding of rho near r*, where it is flat.
        reach_ = std::isfinite(rho) ? (rho + tangential + prism) * (1.0 + 1e-9) + 1e-300
                                    : std::numeric_limits<double>::infinity();
    }
}

Distortion Distortion::brownConrady(double k1, double k2, double p1, double p2, double k3) {
    return Distortion({k1, k2, p1, p2, k3});
}

Vec2 Distortion::distort(const Vec2& normalised) const {
    if (model_ != Model::Full) return BrownConrady(c_)(normalised, nullptr);
    const Vec2 p = Untilted{c_}(normalised, nullptr);
    return tilted_ ? applyTilt(tilt_, p, nullptr) : p;
}

Vec2 Distortion::distort(const Vec2& normalised, double jacobian[4]) const {
    if (model_ != Model::Full) return BrownConrady(c_)(normalised, jacobian);
    const Vec2 p = Untilted{c_}(normalised, jacobian);
    return tilted_ ? applyTilt(tilt_, p, jacobian) : p;
}

bool Distortion::undistort(const Vec2& distorted, Vec2& normalised) const {
    if (!distorted.allFinite()) return false;
    const Branch branch{foldRadius_, reach_};
    switch (model_) {
        case Model::None: normalised = distorted; return true;
        case Model::BrownConrady: return solve(BrownConrady(c_), distorted, branch, normalised);
        case Model::Full: break;
    }
    Vec2 target = distorted;
    if (tilted_) {
        // The tilt is a homography: undone exactly. Its divisor w = (M x'')_2 is 1 / (M^-1 x_d)_2;
        // only w > 0 is a ray in front of the tilted sensor (cv::projectPoints never yields the
        // rest from a point inside r*, where |x''| is bounded).
        const auto& N = invTilt_;
        const double h = N[6] * distorted.x() + N[7] * distorted.y() + N[8];
        if (!(h > 0.0)) return false;
        target = Vec2((N[0] * distorted.x() + N[1] * distorted.y() + N[2]) / h,
                      (N[3] * distorted.x() + N[4] * distorted.y() + N[5]) / h);
        if (!target.allFinite()) return false;
        // Towards the tilt's horizon (|x_d| of 1e6 focal lengths and more) w = 1 / h falls to the
        // rounding of its own sum in the forward map, which then no longer reproduces x_d (or
        // even puts the root behind the sensor): such points are refused, none is on a sensor.
        const auto& M = tilt_;
        const double wRounding = kEps * (std::abs(M[6] * target.x()) + std::abs(M[7] * target.y()) + std::abs(M[8]));
        if (!(1.0 / h > 1e9 * wRounding)) return false;
        if (!solve(Untilted{c_}, target, branch, normalised)) return false;
        double J[4];
        distort(normalised, J);
        return J[0] * J[3] - J[1] * J[2] > 0.0;
    }
    return solve(Untilted{c_}, target, branch, normalised);
}

}  // namespace dicraster
