// The five surface elements (sec. 2.3, eq. 19–21) with VTK's node ordering, so that connectivity
// from VTK passes through unchanged:
//   tri3  VTK_TRIANGLE            corners 0 (0,0), 1 (1,0), 2 (0,1)
//   tri6  VTK_QUADRATIC_TRIANGLE  + midsides 3 (0-1), 4 (1-2), 5 (2-0)
//   quad4 VTK_QUAD                corners 0 (-1,-1), 1 (1,-1), 2 (1,1), 3 (-1,1)
//   quad8 VTK_QUADRATIC_QUAD      + midsides 4 (0-1), 5 (1-2), 6 (2-3), 7 (3-0)
//   quad9 VTK_BIQUADRATIC_QUAD    + centre 8
// Parent domains: triangles xi, eta >= 0, xi + eta <= 1; quadrilaterals [-1, 1]^2.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace dicraster {

enum class ElementType : std::uint8_t { Tri3, Tri6, Quad4, Quad8, Quad9 };

constexpr int nodeCount(ElementType type) {
    switch (type) {
        case ElementType::Tri3: return 3;
        case ElementType::Tri6: return 6;
        case ElementType::Quad4: return 4;
        case ElementType::Quad8: return 8;
        case ElementType::Quad9: return 9;
    }
    return 0;
}

std::string_view elementName(ElementType type);

template <ElementType T>
struct ElementTraits;

namespace detail {
// 1D quadratic Lagrange basis on [-1, 1] at nodes -1, 1, 0 (the quad9 tensor product).
constexpr void lagrange2(double x, double n[3], double d[3]) {
    n[0] = 0.5 * x * (x - 1.0);
    n[1] = 0.5 * x * (x + 1.0);
    n[2] = 1.0 - x * x;
    d[0] = x - 0.5;
    d[1] = x + 0.5;
    d[2] = -2.0 * x;
}
}  // namespace detail

template <>
struct ElementTraits<ElementType::Tri3> {
    static constexpr int kNodes = 3;
    static constexpr int kCorners = 3;
    static constexpr bool kTriangle = true;
    static constexpr bool kQuadratic = false;
    static constexpr std::array<double, 2> kCentroid{1.0 / 3.0, 1.0 / 3.0};
    static constexpr void shape(double xi, double eta, double* n) {
        n[0] = 1.0 - xi - eta;
        n[1] = xi;
        n[2] = eta;
    }
    static constexpr void shapeDerivatives(double, double, double* dxi, double* deta) {
        dxi[0] = -1.0, dxi[1] = 1.0, dxi[2] = 0.0;
        deta[0] = -1.0, deta[1] = 0.0, deta[2] = 1.0;
    }
};

template <>
struct ElementTraits<ElementType::Tri6> {
    static constexpr int kNodes = 6;
    static constexpr int kCorners = 3;
    static constexpr bool kTriangle = true;
    static constexpr bool kQuadratic = true;
    static constexpr std::array<double, 2> kCentroid{1.0 / 3.0, 1.0 / 3.0};
    static constexpr void shape(double xi, double eta, double* n) {
        const double l0 = 1.0 - xi - eta;
        n[0] = l0 * (2.0 * l0 - 1.0);
        n[1] = xi * (2.0 * xi - 1.0);
        n[2] = eta * (2.0 * eta - 1.0);
        n[3] = 4.0 * l0 * xi;
        n[4] = 4.0 * xi * eta;
        n[5] = 4.0 * eta * l0;
    }
    static constexpr void shapeDerivatives(double xi, double eta, double* dxi, double* deta) {
        const double l0 = 1.0 - xi - eta;
        dxi[0] = 1.0 - 4.0 * l0;
        dxi[1] = 4.0 * xi - 1.0;
        dxi[2] = 0.0;
        dxi[3] = 4.0 * (l0 - xi);
        dxi[4] = 4.0 * eta;
        dxi[5] = -4.0 * eta;
        deta[0] = 1.0 - 4.0 * l0;
        deta[1] = 0.0;
        deta[2] = 4.0 * eta - 1.0;
        deta[3] = -4.0 * xi;
        deta[4] = 4.0 * xi;
        deta[5] = 4.0 * (l0 - eta);
    }
};

template <>
struct ElementTraits<ElementType::Quad4> {
    static constexpr int kNodes = 4;
    static constexpr int kCorners = 4;
    static constexpr bool kTriangle = false;
    static constexpr bool kQuadratic = false;
    static constexpr std::array<double, 2> kCentroid{0.0, 0.0};
    static constexpr void shape(double xi, double eta, double* n) {
        n[0] = 0.25 * (1.0 - xi) * (1.0 - eta);
        n[1] = 0.25 * (1.0 + xi) * (1.0 - eta);
        n[2] = 0.25 * (1.0 + xi) * (1.0 + eta);
        n[3] = 0.25 * (1.0 - xi) * (1.0 + eta);
    }
    static constexpr void shapeDerivatives(double xi, double eta, double* dxi, double* deta) {
        dxi[0] = -0.25 * (1.0 - eta);
        dxi[1] = 0.25 * (1.0 - eta);
        dxi[2] = 0.25 * (1.0 + eta);
        dxi[3] = -0.25 * (1.0 + eta);
        deta[0] = -0.25 * (1.0 - xi);
        deta[1] = -0.25 * (1.0 + xi);
        deta[2] = 0.25 * (1.0 + xi);
        deta[3] = 0.25 * (1.0 - xi);
    }
};

template <>
struct ElementTraits<ElementType::Quad8> {
    static constexpr int kNodes = 8;
    static constexpr int kCorners = 4;
    static constexpr bool kTriangle = false;
    static constexpr bool kQuadratic = true;
    static constexpr std::array<double, 2> kCentroid{0.0, 0.0};
    // Serendipity functions: corners 1/4 (1+xi xi_i)(1+eta eta_i)(xi xi_i + eta eta_i - 1).
    static constexpr void shape(double xi, double eta, double* n) {
        const double xm = 1.0 - xi, xp = 1.0 + xi, em = 1.0 - eta, ep = 1.0 + eta;
        n[0] = 0.25 * xm * em * (-xi - eta - 1.0);
        n[1] = 0.25 * xp * em * (xi - eta - 1.0);
        n[2] = 0.25 * xp * ep * (xi + eta - 1.0);
        n[3] = 0.25 * xm * ep * (-xi + eta - 1.0);
        n[4] = 0.5 * (1.0 - xi * xi) * em;
        n[5] = 0.5 * xp * (1.0 - eta * eta);
        n[6] = 0.5 * (1.0 - xi * xi) * ep;
        n[7] = 0.5 * xm * (1.0 - eta * eta);
    }
    static constexpr void shapeDerivatives(double xi, double eta, double* dxi, double* deta) {
        const double xm = 1.0 - xi, xp = 1.0 + xi, em = 1.0 - eta, ep = 1.0 + eta;
        dxi[0] = 0.25 * em * (2.0 * xi + eta);
        dxi[1] = 0.25 * em * (2.0 * xi - eta);
        dxi[2] = 0.25 * ep * (2.0 * xi + eta);
        dxi[3] = 0.25 * ep * (2.0 * xi - eta);
        dxi[4] = -xi * em;
        dxi[5] = 0.5 * (1.0 - eta * eta);
        dxi[6] = -xi * ep;
        dxi[7] = -0.5 * (1.0 - eta * eta);
        deta[0] = 0.25 * xm * (xi + 2.0 * eta);
        deta[1] = 0.25 * xp * (-xi + 2.0 * eta);
        deta[2] = 0.25 * xp * (xi + 2.0 * eta);
        deta[3] = 0.25 * xm * (-xi + 2.0 * eta);
        deta[4] = -0.5 * (1.0 - xi * xi);
        deta[5] = -eta * xp;
        deta[6] = 0.5 * (1.0 - xi * xi);
        deta[7] = -eta * xm;
    }
};

template <>
struct ElementTraits<ElementType::Quad9> {
    static constexpr int kNodes = 9;
    static constexpr int kCorners = 4;
    static constexpr bool kTriangle = false;
    static constexpr bool kQuadratic = true;
    static constexpr std::array<double, 2> kCentroid{0.0, 0.0};
    // Tensor-product Lagrange; (a, b) index into lagrange2's nodes (-1, 1, 0) per node.
    static constexpr int kA[9] = {0, 1, 1, 0, 2, 1, 2, 0, 2};
    static constexpr int kB[9] = {0, 0, 1, 1, 0, 2, 1, 2, 2};
    static constexpr void shape(double xi, double eta, double* n) {
        double nx[3], dx[3], ny[3], dy[3];
        detail::lagrange2(xi, nx, dx);
        detail::lagrange2(eta, ny, dy);
        for (int i = 0; i < 9; ++i) n[i] = nx[kA[i]] * ny[kB[i]];
    }
    static constexpr void shapeDerivatives(double xi, double eta, double* dxi, double* deta) {
        double nx[3], dx[3], ny[3], dy[3];
        detail::lagrange2(xi, nx, dx);
        detail::lagrange2(eta, ny, dy);
        for (int i = 0; i < 9; ++i) {
            dxi[i] = dx[kA[i]] * ny[kB[i]];
            deta[i] = nx[kA[i]] * dy[kB[i]];
        }
    }
};

// The shape functions as polynomials: N_i = sum_m kN[i][m] xi^kP[m] eta^kQ[m] (expanding
// ElementTraits<T>::shape). The SIMD Newton batch evaluates the residual from these monomials, and
// both Newton solvers bound its second derivatives with them (newtonRemainder, inverse_map.hpp).
template <ElementType T>
struct Monomials;
template <>
struct Monomials<ElementType::Tri3> {
    static constexpr int kCount = 3;
    static constexpr int kP[kCount] = {0, 1, 0}, kQ[kCount] = {0, 0, 1};
    static constexpr double kN[3][kCount] = {{1, -1, -1}, {0, 1, 0}, {0, 0, 1}};
};
template <>
struct Monomials<ElementType::Tri6> {
    static constexpr int kCount = 6;
    static constexpr int kP[kCount] = {0, 1, 0, 2, 1, 0}, kQ[kCount] = {0, 0, 1, 0, 1, 2};
    static constexpr double kN[6][kCount] = {{1, -3, -3, 2, 4, 2}, {0, -1, 0, 2, 0, 0}, {0, 0, -1, 0, 0, 2},
                                             {0, 4, 0, -4, -4, 0}, {0, 0, 0, 0, 4, 0},  {0, 0, 4, 0, -4, -4}};
};
template <>
struct Monomials<ElementType::Quad4> {
    static constexpr int kCount = 4;
    static constexpr int kP[kCount] = {0, 1, 0, 1}, kQ[kCount] = {0, 0, 1, 1};
    static constexpr double kN[4][kCount] = {
        {0.25, -0.25, -0.25, 0.25}, {0.25, 0.25, -0.25, -0.25}, {0.25, 0.25, 0.25, 0.25}, {0.25, -0.25, 0.25, -0.25}};
};
template <>
struct Monomials<ElementType::Quad8> {
    static constexpr int kCount = 8;
    static constexpr int kP[kCount] = {0, 1, 0, 2, 1, 0, 2, 1}, kQ[kCount] = {0, 0, 1, 0, 1, 2, 1, 2};
    static constexpr double kN[8][kCount] = {
        {-0.25, 0, 0, 0.25, 0.25, 0.25, -0.25, -0.25}, {-0.25, 0, 0, 0.25, -0.25, 0.25, -0.25, 0.25},
        {-0.25, 0, 0, 0.25, 0.25, 0.25, 0.25, 0.25},   {-0.25, 0, 0, 0.25, -0.25, 0.25, 0.25, -0.25},
        {0.5, 0, -0.5, -0.5, 0, 0, 0.5, 0},            {0.5, 0.5, 0, 0, 0, -0.5, 0, -0.5},
        {0.5, 0, 0.5, -0.5, 0, 0, -0.5, 0},            {0.5, -0.5, 0, 0, 0, -0.5, 0, 0.5}};
};
template <>
struct Monomials<ElementType::Quad9> {
    static constexpr int kCount = 9;
    static constexpr int kP[kCount] = {0, 1, 0, 2, 1, 0, 2, 1, 2}, kQ[kCount] = {0, 0, 1, 0, 1, 2, 1, 2, 2};
    static constexpr double kN[9][kCount] = {
        {0, 0, 0, 0, 0.25, 0, -0.25, -0.25, 0.25},  {0, 0, 0, 0, -0.25, 0, -0.25, 0.25, 0.25},
        {0, 0, 0, 0, 0.25, 0, 0.25, 0.25, 0.25},    {0, 0, 0, 0, -0.25, 0, 0.25, -0.25, 0.25},
        {0, 0, -0.5, 0, 0, 0.5, 0.5, 0, -0.5},      {0, 0.5, 0, 0.5, 0, 0, 0, -0.5, -0.5},
        {0, 0, 0.5, 0, 0, 0.5, -0.5, 0, -0.5},      {0, -0.5, 0, 0.5, 0, 0, 0, 0.5, -0.5},
        {1, 0, 0, -1, 0, -1, 0, 0, 1}};
};


// Parent-domain membership with tolerance `eps` in parent units (eq. 20–21).
template <ElementType T>
constexpr bool insideParentDomain(double xi, double eta, double eps) {
    if constexpr (ElementTraits<T>::kTriangle) {
        return xi >= -eps && eta >= -eps && xi + eta <= 1.0 + eps;
    } else {
        return xi >= -1.0 - eps && xi <= 1.0 + eps && eta >= -1.0 - eps && eta <= 1.0 + eps;
    }
}

// Corner a and b and midside node m of boundary edge e, in winding order.
template <ElementType T>
constexpr std::array<int, 3> edgeNodes(int e) {
    constexpr int c = ElementTraits<T>::kCorners;
    return {e, (e + 1) % c, c + e};
}

// Runtime dispatch over element types, used outside hot loops only.
template <class F>
decltype(auto) dispatchElement(ElementType type, F&& f) {
    switch (type) {
        case ElementType::Tri3: return f.template operator()<ElementType::Tri3>();
        case ElementType::Tri6: return f.template operator()<ElementType::Tri6>();
        case ElementType::Quad4: return f.template operator()<ElementType::Quad4>();
        case ElementType::Quad8: return f.template operator()<ElementType::Quad8>();
        case ElementType::Quad9: return f.template operator()<ElementType::Quad9>();
    }
    return f.template operator()<ElementType::Tri3>();
}

}  // namespace dicraster
