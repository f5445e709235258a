// Reconstruction kernels of texture.hpp as piecewise polynomials, plus per-axis weight generators
// for the sampler. Private to texture.cpp.
//
// The sampler splits a continuous texel coordinate x into ix = floor(x) and f = x - ix in [0, 1)
// and uses the 2R taps ix - R + 1 ... ix + R, whose offsets are x - k = f + R - 1 - m for tap m.
// Because f is confined to [0, 1), each tap's |offset| lies in a known polynomial piece, so the
// direct weights need no per-tap branch: tap m of a radius-2 kernel sees |d| = 1 + f, f, 1 - f,
// 2 - f (outer, inner, inner, outer pieces). Piece boundaries are only reached at f = 0, where
// the adjacent polynomials agree (the kernels are continuous and vanish at their radius).
#pragma once

#include <cmath>
#include <numbers>

namespace dicraster::texture_detail {

// Keys cubic convolution, a = -1/2 (Catmull-Rom).
inline double catmullRomInner(double x) { return (1.5 * x - 2.5) * x * x + 1.0; }
inline double catmullRomOuter(double x) { return ((-0.5 * x + 2.5) * x - 4.0) * x + 2.0; }

// Mitchell-Netravali with B = C = 1/3: (1/6)(7x^3 - 12x^2 + 16/3) and
// (1/6)(-7/3 x^3 + 12x^2 - 20x + 32/3).
inline double mitchellInner(double x) {
    return ((7.0 / 6.0 * x - 2.0) * x) * x + 8.0 / 9.0;
}
inline double mitchellOuter(double x) {
    return ((-7.0 / 18.0 * x + 2.0) * x - 10.0 / 3.0) * x + 16.0 / 9.0;
}

// Centred cubic B-spline.
inline double cubicBInner(double x) { return (0.5 * x - 1.0) * x * x + 2.0 / 3.0; }
inline double cubicBOuter(double x) {
    const double u = 2.0 - x;
    return u * u * u / 6.0;
}

// Centred quintic B-spline, pieces [0, 1), [1, 2), [2, 3).
inline double quinticB0(double x) {
    const double x2 = x * x;
    return ((-x / 12.0 + 0.25) * x2 - 0.5) * x2 + 11.0 / 20.0;
}
inline double quinticB1(double x) {
    return ((((x / 24.0 - 0.375) * x + 1.25) * x - 1.75) * x + 0.625) * x + 17.0 / 40.0;
}
inline double quinticB2(double x) {
    const double u = 3.0 - x, u2 = u * u;
    return u2 * u2 * u / 120.0;
}

// sinc(x) sinc(x/3) with u = pi x / 3 equals sin(3u) sin(u) / (3u^2); as sin(3u) =
// sin(u)(3 - 4 sin^2 u), a single sine suffices. `sinU` is passed in so that the sampler can
// generate all six taps from one sin/cos pair by angle addition.
inline double lanczos3FromSin(double u, double sinU) {
    if (u == 0.0) return 1.0;
    const double s2 = sinU * sinU;
    return s2 * (3.0 - 4.0 * s2) / (3.0 * u * u);
}

// Per-axis weight generators: fill w[0 .. 2R) for fractional position f in [0, 1).
struct LinearWeights {
    static constexpr int radius = 1;
    static void weights(double f, double* w) {
        w[0] = 1.0 - f;
        w[1] = f;
    }
};

template <double (*Inner)(double), double (*Outer)(double)>
struct CubicWeights {
    static constexpr int radius = 2;
    static void weights(double f, double* w) {
        w[0] = Outer(1.0 + f);
        w[1] = Inner(f);
        w[2] = Inner(1.0 - f);
        w[3] = Outer(2.0 - f);
    }
};

struct QuinticWeights {
    static constexpr int radius = 3;
    static void weights(double f, double* w) {
        w[0] = quinticB2(2.0 + f);
        w[1] = quinticB1(1.0 + f);
        w[2] = quinticB0(f);
        w[3] = quinticB0(1.0 - f);
        w[4] = quinticB1(2.0 - f);
        w[5] = quinticB2(3.0 - f);
    }
};

// Lanczos-3 weights do not sum to one (the raw sum ripples by up to ~1e-2), so a constant texture
// would come back modulated at the texel frequency; each axis is renormalised to sum to one.
inline void normalise6(double* w) {
    const double inv = 1.0 / (w[0] + w[1] + w[2] + w[3] + w[4] + w[5]);
    for (int m = 0; m < 6; ++m) w[m] *= inv;
}

struct Lanczos3Weights {
    static constexpr int radius = 3;
    static void weights(double f, double* w) {
        // Tap m has offset d = f + 2 - m, i.e. u = a + (2 - m) pi/3 with a = pi f / 3.
        constexpr double h = std::numbers::sqrt3 / 2.0;
        constexpr double cosK[6] = {-0.5, 0.5, 1.0, 0.5, -0.5, -1.0};
        constexpr double sinK[6] = {h, h, 0.0, -h, -h, 0.0};
        const double a = std::numbers::pi / 3.0 * f;
        const double sa = std::sin(a), ca = std::cos(a);
        for (int m = 0; m < 6; ++m) {
            const double u = std::numbers::pi / 3.0 * (f + 2.0 - m);
            w[m] = lanczos3FromSin(u, sa * cosK[m] + ca * sinK[m]);
        }
        normalise6(w);
    }
};

// Table forms: `table` holds kernelWeight at |x| = k * radius / (N - 1), k = 0 .. N - 1, followed
// by one zero so that the interpolating form may read entry k + 1 at |x| = radius.
template <int R, bool Lerp, bool Normalise>
struct TableWeights {
    static constexpr int radius = R;
    static void weights(double f, double* w, const double* table, double scale) {
        for (int m = 0; m < 2 * R; ++m) {
            const double pos = std::abs(f + (R - 1 - m)) * scale;
            if constexpr (Lerp) {
                const int k = static_cast<int>(pos);
                const double t = pos - k;
                w[m] = table[k] + t * (table[k + 1] - table[k]);
            } else {
                w[m] = table[static_cast<int>(pos + 0.5)];
            }
        }
        if constexpr (Normalise) normalise6(w);
    }
};

}  // namespace dicraster::texture_detail
