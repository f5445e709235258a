// Polynomials over an element's parent domain in Bernstein form: the tool behind every bound the
// geometry stage proves about an element (admissibility, folds, the camera plane, the error of a
// linear subdivision). A polynomial in Bernstein form lies between the smallest and the largest
// of its coefficients (they are weights of a partition of unity that is >= 0 on the domain), and
// the coefficients at the domain's corners are its values there. Products, derivatives and linear
// combinations of Bernstein forms are again Bernstein forms with explicit coefficients, so bounds
// of x_xi x x_eta or x . (x_xi x x_eta) follow from the nodes without sampling.
//
// Quadrilaterals: tensor product of degree (p, q) in t = (xi + 1) / 2, u = (eta + 1) / 2,
//   f = sum c[i][j] B^p_i(t) B^q_j(u).
// Triangles: total degree p in the barycentrics (lambda1 = xi, lambda2 = eta, lambda0 = 1 - xi - eta),
//   f = sum_{i + j <= p} c[i][j] p! / (i! j! k!) xi^i eta^j lambda0^k, k = p - i - j.
#pragma once

#include <dicraster/element.hpp>

#include <algorithm>
#include <cmath>

namespace dicraster::detail::bern {

struct Poly {
    static constexpr int kMax = 6;  // degree 5 per axis: x . (x_xi x x_eta) of a quad9
    bool tri = false;
    int p = 0, q = 0;  // q unused for triangles
    double c[kMax][kMax];  // only [0..p][0..q] (triangles: i + j <= p) are meaningful

    template <class F>
    void forEach(F&& f) const {
        for (int i = 0; i <= p; ++i)
            for (int j = 0; j <= (tri ? p - i : q); ++j) f(i, j, c[i][j]);
    }
    double min() const {
        double m = c[0][0];
        forEach([&](int, int, double v) { m = std::min(m, v); });
        return m;
    }
    double max() const {
        double m = c[0][0];
        forEach([&](int, int, double v) { m = std::max(m, v); });
        return m;
    }
    // Values at the domain's corners (exact, not bounds).
    double cornerMin() const {
        if (tri) return std::min({c[0][0], c[p][0], c[0][p]});
        return std::min({c[0][0], c[p][0], c[0][q], c[p][q]});
    }
};

// Binomial coefficients and factorials up to 10 (products of degree-5 forms), as constants.
inline constexpr int kTable = 11;
struct BinomialTable {
    double c[kTable][kTable] = {};
    double inv[kTable][kTable] = {};
    double fact[kTable] = {};
    constexpr BinomialTable() {
        for (int n = 0; n < kTable; ++n) {
            c[n][0] = 1.0;
            for (int k = 1; k <= n; ++k) c[n][k] = c[n][k - 1] * (n - k + 1) / k;
            for (int k = 0; k <= n; ++k) inv[n][k] = 1.0 / c[n][k];
            fact[n] = n == 0 ? 1.0 : fact[n - 1] * n;
        }
    }
};
inline constexpr BinomialTable kBinomial{};

// Trinomial coefficients n! / (i! j! (n - i - j)!) and their inverses, as constants: the
// triangle products below scale every coefficient by them, and computing them there was most of
// a product's time.
struct MultinomialTable {
    double c[kTable][kTable][kTable] = {};
    double inv[kTable][kTable][kTable] = {};
    constexpr MultinomialTable() {
        for (int n = 0; n < kTable; ++n)
            for (int i = 0; i <= n; ++i)
                for (int j = 0; i + j <= n; ++j) {
                    c[n][i][j] = kBinomial.fact[n] / (kBinomial.fact[i] * kBinomial.fact[j] * kBinomial.fact[n - i - j]);
                    inv[n][i][j] = 1.0 / c[n][i][j];
                }
    }
};
inline constexpr MultinomialTable kMultinomial{};

inline double binomial(int n, int k) { return kBinomial.c[n][k]; }
inline double multinomial(int n, int i, int j) { return kMultinomial.c[n][i][j]; }

inline Poly zeroLike(bool tri, int p, int q) {
    Poly r;
    r.tri = tri, r.p = p, r.q = q;
    r.forEach([&](int i, int j, double) { r.c[i][j] = 0.0; });
    return r;
}

// a f + b g, same degrees.
inline Poly combine(double a, const Poly& f, double b, const Poly& g) {
    Poly r = zeroLike(f.tri, f.p, f.q);
    f.forEach([&](int i, int j, double v) { r.c[i][j] = a * v + b * g.c[i][j]; });
    return r;
}

// d/dxi (tensor: d/dt = 2 d/dxi; triangle: d/dlambda1 - d/dlambda0).
inline Poly derivXi(const Poly& f) {
    if (f.tri) {
        Poly r = zeroLike(true, std::max(f.p - 1, 0), 0);
        if (f.p == 0) return r;
        r.forEach([&](int i, int j, double) { r.c[i][j] = f.p * (f.c[i + 1][j] - f.c[i][j]); });
        return r;
    }
    Poly r = zeroLike(false, std::max(f.p - 1, 0), f.q);
    if (f.p == 0) return r;
    r.forEach([&](int i, int j, double) { r.c[i][j] = 0.5 * f.p * (f.c[i + 1][j] - f.c[i][j]); });
    return r;
}
inline Poly derivEta(const Poly& f) {
    if (f.tri) {
        Poly r = zeroLike(true, std::max(f.p - 1, 0), 0);
        if (f.p == 0) return r;
        r.forEach([&](int i, int j, double) { r.c[i][j] = f.p * (f.c[i][j + 1] - f.c[i][j]); });
        return r;
    }
    Poly r = zeroLike(false, f.p, std::max(f.q - 1, 0));
    if (f.q == 0) return r;
    r.forEach([&](int i, int j, double) { r.c[i][j] = 0.5 * f.q * (f.c[i][j + 1] - f.c[i][j]); });
    return r;
}

// f g: the product of Bernstein bases is a Bernstein basis of the summed degree with the
// binomial (multinomial) weights below.
// In the scaled basis (coefficients times their binomial or multinomial weight) the product is a
// plain convolution; the result is scaled back once per coefficient.
inline Poly multiply(const Poly& f, const Poly& g) {
    if (f.tri) {
        const int n = f.p + g.p;
        double fs[Poly::kMax][Poly::kMax], gs[Poly::kMax][Poly::kMax];
        f.forEach([&](int a, int b, double v) { fs[a][b] = v * multinomial(f.p, a, b); });
        g.forEach([&](int a, int b, double v) { gs[a][b] = v * multinomial(g.p, a, b); });
        Poly r = zeroLike(true, n, 0);
        for (int a = 0; a <= f.p; ++a)
            for (int b = 0; a + b <= f.p; ++b)
                for (int c = 0; c <= g.p; ++c)
                    for (int d = 0; c + d <= g.p; ++d) r.c[a + c][b + d] += fs[a][b] * gs[c][d];
        r.forEach([&](int i, int j, double v) { r.c[i][j] = v * kMultinomial.inv[n][i][j]; });
        return r;
    }
    double fs[Poly::kMax][Poly::kMax], gs[Poly::kMax][Poly::kMax];
    for (int a = 0; a <= f.p; ++a)
        for (int b = 0; b <= f.q; ++b) fs[a][b] = f.c[a][b] * kBinomial.c[f.p][a] * kBinomial.c[f.q][b];
    for (int a = 0; a <= g.p; ++a)
        for (int b = 0; b <= g.q; ++b) gs[a][b] = g.c[a][b] * kBinomial.c[g.p][a] * kBinomial.c[g.q][b];
    Poly r = zeroLike(false, f.p + g.p, f.q + g.q);
    for (int a = 0; a <= f.p; ++a)
        for (int b = 0; b <= f.q; ++b)
            for (int c = 0; c <= g.p; ++c)
                for (int d = 0; d <= g.q; ++d) r.c[a + c][b + d] += fs[a][b] * gs[c][d];
    for (int i = 0; i <= r.p; ++i)
        for (int j = 0; j <= r.q; ++j) r.c[i][j] *= kBinomial.inv[r.p][i] * kBinomial.inv[r.q][j];
    return r;
}

// The element's isoparametric field with nodal values v (VTK order) in Bernstein form: exact,
// degree 1 (tri3), 2 (tri6), (1, 1) (quad4), (2, 2) (quad8: the serendipity space lies in the
// biquadratic one; its centre value is that of the serendipity functions; quad9).
template <ElementType T>
Poly fromNodes(const double* v) {
    Poly r;
    if constexpr (T == ElementType::Tri3) {
        r.tri = true, r.p = 1;
        r.c[0][0] = v[0], r.c[1][0] = v[1], r.c[0][1] = v[2];
    } else if constexpr (T == ElementType::Tri6) {
        r.tri = true, r.p = 2;
        r.c[0][0] = v[0], r.c[2][0] = v[1], r.c[0][2] = v[2];
        r.c[1][0] = 2.0 * v[3] - 0.5 * (v[0] + v[1]);
        r.c[1][1] = 2.0 * v[4] - 0.5 * (v[1] + v[2]);
        r.c[0][1] = 2.0 * v[5] - 0.5 * (v[2] + v[0]);
    } else if constexpr (T == ElementType::Quad4) {
        r.p = r.q = 1;
        r.c[0][0] = v[0], r.c[1][0] = v[1], r.c[1][1] = v[2], r.c[0][1] = v[3];
    } else {
        // Values on the 3 x 3 grid, index 0/1/2 = parent coordinate -1/0/+1.
        double g[3][3];
        g[0][0] = v[0], g[2][0] = v[1], g[2][2] = v[2], g[0][2] = v[3];
        g[1][0] = v[4], g[2][1] = v[5], g[1][2] = v[6], g[0][1] = v[7];
        if constexpr (T == ElementType::Quad9)
            g[1][1] = v[8];
        else
            g[1][1] = -0.25 * (v[0] + v[1] + v[2] + v[3]) + 0.5 * (v[4] + v[5] + v[6] + v[7]);
        // 1D quadratic: values at -1, 0, 1 -> Bernstein f(-1), 2 f(0) - (f(-1) + f(1)) / 2, f(1).
        double h[3][3];
        for (int b = 0; b < 3; ++b) {
            h[0][b] = g[0][b], h[2][b] = g[2][b];
            h[1][b] = 2.0 * g[1][b] - 0.5 * (g[0][b] + g[2][b]);
        }
        r.p = r.q = 2;
        for (int a = 0; a < 3; ++a) {
            r.c[a][0] = h[a][0], r.c[a][2] = h[a][2];
            r.c[a][1] = 2.0 * h[a][1] - 0.5 * (h[a][0] + h[a][2]);
        }
    }
    return r;
}

// Direct evaluation (tests, and the definite-sign checks at interior points).
inline double evaluate(const Poly& f, double xi, double eta) {
    double s = 0.0;
    if (f.tri) {
        const double l0 = 1.0 - xi - eta;
        f.forEach([&](int i, int j, double v) {
            s += v * multinomial(f.p, i, j) * std::pow(xi, i) * std::pow(eta, j) * std::pow(l0, f.p - i - j);
        });
        return s;
    }
    const double t = 0.5 * (xi + 1.0), u = 0.5 * (eta + 1.0);
    f.forEach([&](int i, int j, double v) {
        s += v * binomial(f.p, i) * std::pow(t, i) * std::pow(1.0 - t, f.p - i) * binomial(f.q, j) * std::pow(u, j) *
             std::pow(1.0 - u, f.q - j);
    });
    return s;
}

// A vector field (camera-space X, Y, W) and its partial derivatives' cross product.
struct Poly3 {
    Poly x, y, w;
};

inline Poly3 cross(const Poly3& a, const Poly3& b) {
    return {combine(1.0, multiply(a.y, b.w), -1.0, multiply(a.w, b.y)),
            combine(1.0, multiply(a.w, b.x), -1.0, multiply(a.x, b.w)),
            combine(1.0, multiply(a.x, b.y), -1.0, multiply(a.y, b.x))};
}
inline Poly3 derivXi(const Poly3& f) { return {derivXi(f.x), derivXi(f.y), derivXi(f.w)}; }
inline Poly3 derivEta(const Poly3& f) { return {derivEta(f.x), derivEta(f.y), derivEta(f.w)}; }
inline Poly dot(const Poly3& a, const Poly3& b) {
    const Poly xx = multiply(a.x, b.x), yy = multiply(a.y, b.y), ww = multiply(a.w, b.w);
    Poly r = xx;
    r.forEach([&](int i, int j, double v) { r.c[i][j] = v + yy.c[i][j] + ww.c[i][j]; });
    return r;
}
inline Poly dot(double ax, double ay, double aw, const Poly3& b) {
    Poly r = b.x;
    r.forEach([&](int i, int j, double v) { r.c[i][j] = ax * v + ay * b.y.c[i][j] + aw * b.w.c[i][j]; });
    return r;
}
// Largest Euclidean norm of a control vector: bounds |f| over the domain (convex hull).
inline double maxNorm(const Poly3& f) {
    double m = 0.0;
    f.x.forEach([&](int i, int j, double v) { m = std::max(m, std::sqrt(v * v + f.y.c[i][j] * f.y.c[i][j] + f.w.c[i][j] * f.w.c[i][j])); });
    return m;
}

}  // namespace dicraster::detail::bern
