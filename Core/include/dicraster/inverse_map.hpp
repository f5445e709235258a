// Inverse mapping by the projected residual (sec. 2.3, eq. 24–28): given an ideal normalised
// sensor point x_n and an element's nodes in clip (camera) space, find the parent coordinate xi
// with pi(x_e(xi)) = x_n by Newton–Raphson on
//   R(xi) = sum_i N_i(xi) (x_n W_i - X_i, y_n W_i - Y_i),
// a polynomial in xi: no perspective divide inside the iteration.
#pragma once

#include <dicraster/element.hpp>
#include <dicraster/math.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace dicraster {

struct NewtonSettings {
    double step_tolerance = 1e-13;        // stop when max |delta xi| is below this (parent units)
    double target_residual_px = 1e-11;    // stop when |R| / W * f is below this (pixels)
    double residual_tolerance_px = 1e-8;  // accept when |R| / W * f is below this (pixels)
    double det_tolerance = 1e-12;         // reject |det J| (pixels^2 per parent unit^2) below this
    double max_step = 0.5;                // damping: longest Newton step (parent units)
    // An iterate this far (parent units) outside the parent domain is heading for a root that is
    // not on the element: stop there (escaped) instead of iterating on. <= 0 disables.
    double escape_margin = 1.0;
    // Newton that is still this far (pixels) from a root after stall_iterations has stalled at a
    // minimum of |R| where the map has no preimage (a point inside the hull but off the element,
    // typically near a silhouette): stop there too (escaped). A converging solve from the affine
    // seed is below 1e-6 px after three or four steps.
    int stall_iterations = 10;
    double stall_residual_px = 0.1;
    int max_iterations = 24;
    double focal = 1.0;                   // max(fx, fy): converts normalised residuals to pixels
};

struct InverseMapResult {
    double xi = 0.0, eta = 0.0;
    int iterations = 0;
    bool converged = false;    // residual and determinant criteria met (domain not checked)
    bool escaped = false;      // stopped: the iterate left the domain by escape_margin, or stalled
    double residual_px = 0.0;  // |R| / W * focal at the solution
    double depth = 0.0;        // W (camera-space z) of x_e(xi)
};

// Element data the solver needs: clip-space coordinates of its nodes, structure of arrays.
template <ElementType T>
struct ClipNodes {
    static constexpr int kNodes = ElementTraits<T>::kNodes;
    double X[kNodes], Y[kNodes], W[kNodes];
};

// d(x_n, y_n) / d(xi, eta) of the projection x_n = (X / W, Y / W) of an element's surface at a
// parent point: J[r][c], r the image axis, c the parent axis. False (J unset) where W <= 0.
template <ElementType T>
inline bool projectedJacobian(const ClipNodes<T>& c, double xi, double eta, double J[2][2]) {
    constexpr int n = ElementTraits<T>::kNodes;
    double N[n], dxi[n], deta[n];
    ElementTraits<T>::shape(xi, eta, N);
    ElementTraits<T>::shapeDerivatives(xi, eta, dxi, deta);
    double X = 0, Y = 0, W = 0, Xa = 0, Ya = 0, Wa = 0, Xb = 0, Yb = 0, Wb = 0;
    for (int i = 0; i < n; ++i) {
        X += N[i] * c.X[i], Y += N[i] * c.Y[i], W += N[i] * c.W[i];
        Xa += dxi[i] * c.X[i], Ya += dxi[i] * c.Y[i], Wa += dxi[i] * c.W[i];
        Xb += deta[i] * c.X[i], Yb += deta[i] * c.Y[i], Wb += deta[i] * c.W[i];
    }
    if (!(W > 0.0)) return false;
    // d(X/W) = (dX W - X dW) / W^2
    J[0][0] = (Xa * W - X * Wa) / (W * W), J[1][0] = (Ya * W - Y * Wa) / (W * W);
    J[0][1] = (Xb * W - X * Wb) / (W * W), J[1][1] = (Yb * W - Y * Wb) / (W * W);
    return true;
}

// Monomial coefficients of a nodal field: c_m = sum_i v_i kN[i][m] (Monomials<T>, element.hpp).
template <ElementType T>
constexpr void monomialCoefficients(const double* v, double* c) {
    using Mo = Monomials<T>;
    for (int m = 0; m < Mo::kCount; ++m) {
        c[m] = 0.0;
        for (int i = 0; i < ElementTraits<T>::kNodes; ++i) c[m] += Mo::kN[i][m] * v[i];
    }
}

// The predicted stop (solveProjectedResidual, the SIMD Newton batch): a full Newton step (dx, dy)
// from a point leaves R(new) = R + J delta + E = E, the Taylor remainder, and each component obeys
// |E_k| <= 1/2 max|d2 R_k| (|dx| + |dy|)^2, the maximum of |R_k,xixi|, |R_k,xieta|, |R_k,etaeta|
// taken over where the iterates can be: the parent domain grown by the escape margin, inside
// |xi|, |eta| <= reach. R is a polynomial, so per monomial xi^p eta^q with coefficient c those
// second derivatives are at most weight * |c| (NewtonRemainderWeights), and
// |E| <= 1/2 (M_x + M_y) (|dx| + |dy|)^2. From the sample's own coefficients this bound is
// 10-100 times tighter than the element-wide kSecondDerivativeBound x max nodal coefficient for a
// mildly curved element, so most points stop one evaluation earlier.
template <ElementType T>
struct NewtonRemainderWeights {
    static constexpr int kCount = Monomials<T>::kCount;
    double xx[kCount] = {}, xy[kCount] = {}, yy[kCount] = {};
    explicit NewtonRemainderWeights(double escape_margin) {
        const double reach = ElementTraits<T>::kTriangle ? 1.0 + 2.0 * escape_margin : 1.0 + escape_margin;
        for (int m = 0; m < kCount; ++m) {
            const int p = Monomials<T>::kP[m], q = Monomials<T>::kQ[m];
            double r = 1.0;  // reach^(p + q - 2), the largest |xi^a eta^b| with a + b = p + q - 2
            for (int k = 2; k < p + q; ++k) r *= reach;
            xx[m] = p >= 2 ? p * (p - 1) * r : 0.0;
            xy[m] = p >= 1 && q >= 1 ? p * q * r : 0.0;
            yy[m] = q >= 2 ? q * (q - 1) * r : 0.0;
        }
    }
    // 1/2 (M_x + M_y) from the monomial coefficients of R's two components.
    double remainder(const double* ca, const double* cb) const {
        auto largest = [&](const double* c) {
            double hxx = 0.0, hxy = 0.0, hyy = 0.0;
            for (int m = 0; m < kCount; ++m) {
                const double a = std::fabs(c[m]);
                hxx += xx[m] * a, hxy += xy[m] * a, hyy += yy[m] * a;
            }
            return std::max(hxx, std::max(hxy, hyy));
        };
        return 0.5 * (largest(ca) + largest(cb));
    }
};

// Newton on eq. 26 from `seed`. Damped (step length capped at max_step) so that a seed far from the
// root cannot jump across the element. Stops as soon as the residual is below target_residual_px
// (so the returned point reprojects to within that distance), or when the step falls below
// step_tolerance; then accepts by residual_tolerance_px and det_tolerance. Failures are results,
// not errors.
template <ElementType T>
inline InverseMapResult solveProjectedResidual(const ClipNodes<T>& nodes, double xn, double yn,
                                               double seed_xi, double seed_eta,
                                               const NewtonSettings& s) {
    constexpr int n = ElementTraits<T>::kNodes;
    double a[n], b[n];
    for (int i = 0; i < n; ++i) {
        a[i] = xn * nodes.W[i] - nodes.X[i];
        b[i] = yn * nodes.W[i] - nodes.Y[i];
    }
    // Every iterate stays within the escape margin of the domain, where the remainder bound holds.
    const bool predict = s.escape_margin > 0.0 && s.escape_margin <= 1.0;
    double remainder = 0.0;  // 1/2 (M_x + M_y): NewtonRemainderWeights
    if (predict) {
        double ca[Monomials<T>::kCount], cb[Monomials<T>::kCount];
        monomialCoefficients<T>(a, ca);
        monomialCoefficients<T>(b, cb);
        remainder = NewtonRemainderWeights<T>(s.escape_margin).remainder(ca, cb);
    }
    InverseMapResult r;
    double xi = seed_xi, eta = seed_eta;
    double N[n], dxi[n], deta[n];
    bool last = false;
    for (int it = 0;; ++it) {
        ElementTraits<T>::shape(xi, eta, N);
        ElementTraits<T>::shapeDerivatives(xi, eta, dxi, deta);
        double rx = 0, ry = 0, w = 0, j00 = 0, j01 = 0, j10 = 0, j11 = 0;
        for (int i = 0; i < n; ++i) {
            rx += N[i] * a[i];
            ry += N[i] * b[i];
            w += N[i] * nodes.W[i];
            j00 += dxi[i] * a[i];
            j01 += deta[i] * a[i];
            j10 += dxi[i] * b[i];
            j11 += deta[i] * b[i];
        }
        const double det = j00 * j11 - j01 * j10;
        r.xi = xi;
        r.eta = eta;
        r.iterations = it;
        r.depth = w;
        if (!(w > 0.0)) return r;  // behind the camera: no valid projection
        // J_R = -W d(x_n)/d(xi) at a root, so |R| / W and det J_R / W^2 are image-plane
        // quantities; times the focal length they are pixels. (sqrt, not hypot: hypot's overflow
        // guard costs more than the whole Newton step, and these values are far from overflow.)
        const double r2 = rx * rx + ry * ry;
        const double target = s.target_residual_px * w;
        const double to_px = s.focal / w;
        const double det_px = det * to_px * to_px;
        if (last || r2 * (s.focal * s.focal) <= target * target || it >= s.max_iterations) {
            r.residual_px = std::sqrt(r2) * to_px;
            r.converged = r.residual_px < s.residual_tolerance_px && std::fabs(det_px) > s.det_tolerance &&
                          std::isfinite(xi) && std::isfinite(eta);
            return r;
        }
        if (!(det != 0.0) || !std::isfinite(det)) return r;
        if (it >= s.stall_iterations && r2 * (s.focal * s.focal) > (s.stall_residual_px * w) * (s.stall_residual_px * w)) {
            r.escaped = true;
            return r;
        }
        const double inv_det = 1.0 / det;
        double dx = (j11 * rx - j01 * ry) * inv_det;
        double dy = (j00 * ry - j10 * rx) * inv_det;
        const double len = std::fabs(dx) > std::fabs(dy) ? std::fabs(dx) : std::fabs(dy);
        const bool clamped = len > s.max_step;
        if (clamped) {
            dx *= s.max_step / len;
            dy *= s.max_step / len;
        }
        xi -= dx;
        eta -= dy;
        if (s.escape_margin > 0.0 && !insideParentDomain<T>(xi, eta, s.escape_margin)) {
            r.xi = xi, r.eta = eta, r.iterations = it + 1, r.escaped = true;
            return r;
        }
        // A full Newton step leaves R(xi - delta) = R(xi) - J delta + remainder = the remainder,
        // at most 1/2 (M_x + M_y) (|dx| + |dy|)^2 (NewtonRemainderWeights). When that is already below the target the
        // evaluation at the new point, which would only confirm it, is skipped: from the affine
        // seed it is the last of about four.
        const double step1 = std::fabs(dx) + std::fabs(dy);
        const double predicted_px = remainder * step1 * step1 * to_px;
        if (predict && !clamped && predicted_px <= s.target_residual_px) {
            r.xi = xi, r.eta = eta, r.iterations = it + 1;
            double w_new = 0.0;  // W at the new point
            ElementTraits<T>::shape(xi, eta, N);
            for (int i = 0; i < n; ++i) w_new += N[i] * nodes.W[i];
            r.depth = w_new;
            r.residual_px = predicted_px;
            r.converged = std::fabs(det_px) > s.det_tolerance && std::isfinite(xi) && std::isfinite(eta);
            return r;
        }
        last = len < s.step_tolerance;  // evaluate once more at the final point, then stop
    }
}

// The renderer's whole inverse map for one element (geometry.cpp), for use outside the raster
// loop: the same affine seed, centroid and fallback seeds, and — for an element that reaches the
// camera plane or whose projection may fold — the same sub-cells, each with its own seed (several
// where a cell may still fold). solve() runs Newton from each and returns the root nearest the
// camera inside the parent domain enlarged by domain_tolerance (converged = false: none), in
// the element's parent coordinates. For tri6, quad4, quad8 and quad9.
template <ElementType T>
class ElementInverse {
public:
    ElementInverse(const ClipNodes<T>& nodes, const NewtonSettings& settings, double domain_tolerance = 1e-10);
    InverseMapResult solve(double xn, double yn) const;
    bool subdivided() const { return !cells_.empty(); }

private:
    struct Cell {
        ClipNodes<T> clip;
        double seed[6];  // affine inverse in normalised coordinates
        double map[6];   // cell -> element parent coordinates
        bool folded;
    };
    ClipNodes<T> nodes_;
    NewtonSettings settings_;
    double domain_tolerance_;
    double seed_[6];
    std::vector<Cell> cells_;
};

}  // namespace dicraster
