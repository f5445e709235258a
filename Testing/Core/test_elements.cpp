// Shape functions (eq. 19) checked against their defining properties, not against themselves:
// Kronecker delta at the nodes, partition of unity, derivatives by central differences, and the
// projected-residual solver against a forward map built from those properties.
#include <dicraster/element.hpp>
#include <dicraster/inverse_map.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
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
