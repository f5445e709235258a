// Shape functions (eq. 19) checked against their defining properties, not against themselves:
// Kronecker delta at the nodes, partition of unity, derivatives by central differences, and the
// projected-residual solver against a forward map built from those properties.
#include <dicraster/element.hpp>
#include <dicraster/inverse_map.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

using namespace dicraster;

namespace {

template <ElementType T>
std::vector<std::array<double, 2>> nodeCoordinates() {
    if constexpr (ElementTraits<T>::kTriangle) {
        std::vector<std::array<double, 2>> c{{0, 0}, {1, 0}, {0, 1}};
        if (ElementTraits<T>::kNodes == 6) c.insert(c.end(), {{0.5, 0}, {0.5, 0.5}, {0, 0.5}});
        return c;
    } else {
        std::vector<std::array<double, 2>> c{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
        if (ElementTraits<T>::kNodes >= 8) c.insert(c.end(), {{0, -1}, {1, 0}, {0, 1}, {-1, 0}});
        if (ElementTraits<T>::kNodes == 9) c.push_back({0, 0});
        return c;
    }
}

template <ElementType T>
void checkShapeFunctions() {
    constexpr int n = ElementTraits<T>::kNodes;
    const auto nodes = nodeCoordinates<T>();
    ASSERT_EQ(static_cast<int>(nodes.size()), n);
    double N[n], dxi[n], deta[n];
    for (int j = 0; j < n; ++j) {
        ElementTraits<T>::shape(nodes[j][0], nodes[j][1], N);
        for (int i = 0; i < n; ++i) EXPECT_NEAR(N[i], i == j ? 1.0 : 0.0, 1e-15) << elementName(T);
    }
    const double h = 1e-6;
    for (double xi : {-0.7, 0.1, 0.3}) {
        for (double eta : {-0.2, 0.15, 0.4}) {
            ElementTraits<T>::shape(xi, eta, N);
            double sum = 0;
            for (int i = 0; i < n; ++i) sum += N[i];
            EXPECT_NEAR(sum, 1.0, 1e-14);
            ElementTraits<T>::shapeDerivatives(xi, eta, dxi, deta);
            double Np[n], Nm[n];
            for (int axis = 0; axis < 2; ++axis) {
                ElementTraits<T>::shape(xi + (axis == 0 ? h : 0), eta + (axis == 1 ? h : 0), Np);
                ElementTraits<T>::shape(xi - (axis == 0 ? h : 0), eta - (axis == 1 ? h : 0), Nm);
                for (int i = 0; i < n; ++i)
                    EXPECT_NEAR((Np[i] - Nm[i]) / (2 * h), axis == 0 ? dxi[i] : deta[i], 1e-8)
                        << elementName(T) << " node " << i << " axis " << axis;
            }
        }
    }
}

}  // namespace

TEST(Elements, ShapeFunctionsTri3) { checkShapeFunctions<ElementType::Tri3>(); }
TEST(Elements, ShapeFunctionsTri6) { checkShapeFunctions<ElementType::Tri6>(); }
TEST(Elements, ShapeFunctionsQuad4) { checkShapeFunctions<ElementType::Quad4>(); }
TEST(Elements, ShapeFunctionsQuad8) { checkShapeFunctions<ElementType::Quad8>(); }
TEST(Elements, ShapeFunctionsQuad9) { checkShapeFunctions<ElementType::Quad9>(); }

TEST(Elements, ParentDomain) {
    EXPECT_TRUE((insideParentDomain<ElementType::Tri6>(0.5, 0.5, 0.0)));
    EXPECT_FALSE((insideParentDomain<ElementType::Tri6>(0.51, 0.5, 1e-12)));
    EXPECT_TRUE((insideParentDomain<ElementType::Quad8>(-1.0, 1.0, 0.0)));
    EXPECT_FALSE((insideParentDomain<ElementType::Quad8>(-1.001, 0.0, 1e-10)));
}

// The solver recovers xi for a curved quad8 seen in perspective: the forward map here divides by
// W explicitly (eq. 6), unlike the solver, which never divides inside its iteration.
TEST(InverseMap, RecoversParentCoordinatesQuad8) {
    using Tr = ElementTraits<ElementType::Quad8>;
    ClipNodes<ElementType::Quad8> c{};
    const double px[8] = {-1, 1, 1, -1, 0, 1.2, 0, -1};
    const double py[8] = {-1, -1, 1, 1, -1.1, 0, 1, 0};
    for (int i = 0; i < 8; ++i) {
        c.X[i] = px[i];
        c.Y[i] = py[i];
        c.W[i] = 8.0 + 0.5 * px[i] - 0.3 * py[i] + (i == 6 ? 0.4 : 0.0);
    }
    const NewtonSettings settings{.focal = 1000.0};
    for (double xi = -1.0; xi <= 1.0; xi += 0.25) {
        for (double eta = -1.0; eta <= 1.0; eta += 0.25) {
            double N[8];
            Tr::shape(xi, eta, N);
            double X = 0, Y = 0, W = 0;
            for (int i = 0; i < 8; ++i) X += N[i] * c.X[i], Y += N[i] * c.Y[i], W += N[i] * c.W[i];
            const auto r = solveProjectedResidual<ElementType::Quad8>(c, X / W, Y / W, 0, 0, settings);
            ASSERT_TRUE(r.converged) << xi << " " << eta;
            EXPECT_NEAR(r.xi, xi, 1e-11);
            EXPECT_NEAR(r.eta, eta, 1e-11);
            EXPECT_NEAR(r.depth, W, 1e-9);
        }
    }
}

// Where a projection folds, several parent points map to one sensor point and the nearest must
// win (self-occlusion). A bilinear quad4 twisted into the hyperbolic paraboloid
// z = tau x y and seen edge-on is hit twice by many view rays. The reference intersects each ray
// with the bilinear patch exactly: p(u, v) = a + b u + c v + e u v, and the projected residual's
// two components g(p) = 0 are bilinear in (u, v), so eliminating v leaves a quadratic in u.
TEST(InverseMap, NearestRootOfAFoldedProjection) {
    constexpr auto Q4 = ElementType::Quad4;
    const double tau = 0.8;
    const double kTilt = 60.0 * 3.14159265358979323846 / 180.0;
    // Corners (x, y, tau x y) rotated by 60 deg about x (near grazing), at depth 6.
    ClipNodes<Q4> c{};
    const double cx[4] = {-1, 1, 1, -1}, cy[4] = {-1, -1, 1, 1};
    Vec3 P[4];
    for (int i = 0; i < 4; ++i) {
        const Vec3 local(cx[i], cy[i], tau * cx[i] * cy[i]);
        const double ca = std::cos(kTilt), sa = std::sin(kTilt);
        const Vec3 r(local.x(), ca * local.y() - sa * local.z(), sa * local.y() + ca * local.z());  // about x
        P[i] = Vec3(r.x(), r.y(), r.z() + 6.0);
        c.X[i] = P[i].x(), c.Y[i] = P[i].y(), c.W[i] = P[i].z();
    }
    const Vec3 a = 0.25 * (P[0] + P[1] + P[2] + P[3]), b = 0.25 * (-P[0] + P[1] + P[2] - P[3]);
    const Vec3 cc = 0.25 * (-P[0] - P[1] + P[2] + P[3]), e = 0.25 * (P[0] - P[1] + P[2] - P[3]);
    const ElementInverse<Q4> inverse(c, NewtonSettings{.focal = 1000.0});
    EXPECT_TRUE(inverse.subdivided());
    int two_roots = 0, checked = 0;
    for (double xn = -0.3; xn <= 0.3; xn += 0.004)
        for (double yn = -0.3; yn <= 0.3; yn += 0.004) {
            auto g1 = [&](const Vec3& v) { return v.x() - xn * v.z(); };
            auto g2 = [&](const Vec3& v) { return v.y() - yn * v.z(); };
            const double A1 = g1(a), B1 = g1(b), C1 = g1(cc), E1 = g1(e);
            const double A2 = g2(a), B2 = g2(b), C2 = g2(cc), E2 = g2(e);
            const double qa = B2 * E1 - E2 * B1, qb = A2 * E1 + B2 * C1 - C2 * B1 - E2 * A1, qc = A2 * C1 - C2 * A1;
            std::vector<double> us;
            if (std::fabs(qa) < 1e-14) {
                if (std::fabs(qb) > 1e-14) us.push_back(-qc / qb);
            } else {
                const double disc = qb * qb - 4 * qa * qc;
                if (disc < 0) continue;
                if (disc < 1e-10) continue;  // at the fold itself the two roots merge: ambiguous
                us.push_back((-qb + std::sqrt(disc)) / (2 * qa));
                us.push_back((-qb - std::sqrt(disc)) / (2 * qa));
            }
            double best_depth = INFINITY, bu = 0, bv = 0;
            int roots = 0;
            bool near_edge = false;
            for (double u : us) {
                const double den = C1 + E1 * u;
                const double v = std::fabs(den) > 1e-12 ? -(A1 + B1 * u) / den : -(A2 + B2 * u) / (C2 + E2 * u);
                if (std::fabs(u) > 1.0 + 1e-6 || std::fabs(v) > 1.0 + 1e-6) continue;
                near_edge |= std::fabs(u) > 1.0 - 1e-6 || std::fabs(v) > 1.0 - 1e-6;
                const double depth = (a + b * u + cc * v + e * u * v).z();
                if (depth <= 0) continue;
                ++roots;
                if (depth < best_depth) best_depth = depth, bu = u, bv = v;
            }
            if (roots == 0 || near_edge) continue;
            two_roots += roots == 2;
            const auto r = inverse.solve(xn, yn);
            ASSERT_TRUE(r.converged) << xn << " " << yn;
            EXPECT_NEAR(r.xi, bu, 1e-7) << xn << " " << yn << " (" << roots << " roots)";
            EXPECT_NEAR(r.eta, bv, 1e-7);
            EXPECT_NEAR(r.depth, best_depth, 1e-9 * best_depth);
            ++checked;
        }
    EXPECT_GT(checked, 2000);
    EXPECT_GT(two_roots, 20);  // the fold is really exercised
}

// NewtonRemainderWeights (inverse_map.hpp) bounds the second derivatives of the projected residual
// R of a sample over the box the iterates can reach (|xi|, |eta| <= 2 with the escape margin of 1;
// the triangle grown by 1): checked against central differences of R's derivatives, computed from
// the shape functions (not the monomials), on random curved elements and sample rays.
template <ElementType T>
void checkRemainderBound() {
    constexpr int n = ElementTraits<T>::kNodes;
    constexpr double h = 1e-5, margin = 1.0;
    const double lo = ElementTraits<T>::kTriangle ? -margin : -1.0 - margin, hi = 1.0 + margin;
    const NewtonRemainderWeights<T> weights(margin);
    std::mt19937 rng(11 + static_cast<int>(T));
    std::uniform_real_distribution<double> jitter(-0.3, 0.3);
    double tightest = 1e300;
    for (int trial = 0; trial < 20; ++trial) {
        double a[n], b[n];
        for (int i = 0; i < n; ++i) a[i] = jitter(rng), b[i] = jitter(rng);
        double ca[Monomials<T>::kCount], cb[Monomials<T>::kCount];
        monomialCoefficients<T>(a, ca);
        monomialCoefficients<T>(b, cb);
        const double bound = weights.remainder(ca, cb);
        double largest_x = 0.0, largest_y = 0.0;
        for (double xi = lo; xi <= hi + 1e-12; xi += 0.125)
            for (double eta = lo; eta <= hi + 1e-12; eta += 0.125) {
                if (ElementTraits<T>::kTriangle && xi + eta > 1.0 + margin) continue;
                double dp[2][n], dm[2][n], ep[2][n], em[2][n];
                ElementTraits<T>::shapeDerivatives(xi + h, eta, dp[0], dp[1]);
                ElementTraits<T>::shapeDerivatives(xi - h, eta, dm[0], dm[1]);
                ElementTraits<T>::shapeDerivatives(xi, eta + h, ep[0], ep[1]);
                ElementTraits<T>::shapeDerivatives(xi, eta - h, em[0], em[1]);
                for (int k = 0; k < 2; ++k) {
                    const double* c = k == 0 ? a : b;
                    double xx = 0, xe = 0, ee = 0;
                    for (int i = 0; i < n; ++i) {
                        xx += c[i] * (dp[0][i] - dm[0][i]) / (2 * h);
                        xe += c[i] * (ep[0][i] - em[0][i]) / (2 * h);
                        ee += c[i] * (ep[1][i] - em[1][i]) / (2 * h);
                    }
                    double& largest = k == 0 ? largest_x : largest_y;
                    largest = std::max({largest, std::fabs(xx), std::fabs(xe), std::fabs(ee)});
                }
            }
        const double measured = 0.5 * (largest_x + largest_y);
        ASSERT_LE(measured, bound * (1.0 + 1e-6) + 1e-9) << elementName(T) << " trial " << trial;
        tightest = std::min(tightest, bound / measured);
    }
    // Not loose by more than the monomials' maxima falling at different points can make it.
    EXPECT_LE(tightest, 4.0) << elementName(T);
}

TEST(InverseMap, RemainderBoundHoldsOverTheReach) {
    checkRemainderBound<ElementType::Tri6>();
    checkRemainderBound<ElementType::Quad4>();
    checkRemainderBound<ElementType::Quad8>();
    checkRemainderBound<ElementType::Quad9>();
}

// The solver stops without evaluating the last Newton step when its remainder bound is below the
// target (inverse_map.hpp). The residual it then reports must bound the true one at the point it
// returns, which the forward map here measures; and the point must be the root the solver finds
// when the prediction is off (an escape margin above 1 turns it off).
TEST(InverseMap, PredictedStopBoundsTheResidual) {
    using Tr = ElementTraits<ElementType::Quad9>;
    ClipNodes<ElementType::Quad9> c{};
    const double px[9] = {-1, 1, 1, -1, 0.1, 1.3, -0.1, -1.2, 0.15};
    const double py[9] = {-1, -1, 1, 1, -1.25, 0.1, 1.2, -0.1, 0.1};
    for (int i = 0; i < 9; ++i) {
        c.X[i] = 0.02 * px[i];
        c.Y[i] = 0.02 * py[i];
        c.W[i] = 1.0 + 0.01 * px[i] - 0.02 * py[i];
    }
    const NewtonSettings predicted{.focal = 2000.0};
    NewtonSettings full = predicted;
    full.escape_margin = 1.5;
    int early = 0;
    for (double xi = -0.95; xi <= 0.95; xi += 0.1)
        for (double eta = -0.95; eta <= 0.95; eta += 0.1) {
            double N[9];
            Tr::shape(xi, eta, N);
            double X = 0, Y = 0, W = 0;
            for (int i = 0; i < 9; ++i) X += N[i] * c.X[i], Y += N[i] * c.Y[i], W += N[i] * c.W[i];
            const double xn = X / W, yn = Y / W;
            const auto r = solveProjectedResidual<ElementType::Quad9>(c, xn, yn, xi + 0.04, eta - 0.03, predicted);
            const auto f = solveProjectedResidual<ElementType::Quad9>(c, xn, yn, xi + 0.04, eta - 0.03, full);
            ASSERT_TRUE(r.converged && f.converged) << xi << " " << eta;
            // Stopped on the bound (it reports the bound, not a measured residual), one step as early.
            early += r.residual_px != f.residual_px && r.iterations == f.iterations;
            // The true residual at the returned point, in pixels, from the forward map.
            Tr::shape(r.xi, r.eta, N);
            double Xr = 0, Yr = 0, Wr = 0;
            for (int i = 0; i < 9; ++i) Xr += N[i] * c.X[i], Yr += N[i] * c.Y[i], Wr += N[i] * c.W[i];
            const double true_px = std::hypot(Xr / Wr - xn, Yr / Wr - yn) * predicted.focal;
            EXPECT_LE(true_px, r.residual_px + 1e-12) << xi << " " << eta;
            EXPECT_NEAR(r.xi, f.xi, 1e-12);
            EXPECT_NEAR(r.eta, f.eta, 1e-12);
            EXPECT_NEAR(r.depth, Wr, 1e-15);
            EXPECT_NEAR(r.depth, f.depth, 1e-13);
        }
    EXPECT_GT(early, 100);  // of 400 (about half here): the prediction did skip evaluations
}
