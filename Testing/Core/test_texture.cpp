// Texture kernels and sampler checked against analytic facts: kernel values and partition of
// unity, interpolation at texel centres, polynomial reproduction, table accuracy, the coordinate
// convention and input validation.
#include <dicraster/texture.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace {

using dicraster::InputError;
using dicraster::KernelEvaluation;
using dicraster::Texture;
using dicraster::TextureKernel;
using dicraster::TextureSampler;

const std::vector<TextureKernel> kAllKernels(dicraster::kTextureKernels.begin(), dicraster::kTextureKernels.end());
const std::vector<TextureKernel> kTableKernels = {
    TextureKernel::CatmullRom, TextureKernel::MitchellNetravali, TextureKernel::CubicBSpline,
    TextureKernel::Lanczos3, TextureKernel::QuinticBSpline,
};

std::string name(TextureKernel k) { return dicraster::textureKernelName(k); }

std::vector<double> randomValues(std::size_t n, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> v(n);
    for (double& x : v) x = u(rng);
    return v;
}

Texture textureOf(int w, int h, const std::function<double(int, int)>& f) {
    std::vector<double> v(static_cast<std::size_t>(w) * h);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) v[static_cast<std::size_t>(j) * w + i] = f(i, j);
    return Texture(w, h, 1, std::move(v));
}

double sample1(const TextureSampler& s, double u, double v) {
    double out = 0.0;
    s.sample(u, v, &out);
    return out;
}

// Sample at continuous texel coordinates (x, y) rather than (s, t).
double sampleAtTexel(const TextureSampler& s, double x, double y) {
    const Texture& t = s.texture();
    return sample1(s, (x + 0.5) / t.width(), (y + 0.5) / t.height());
}

bool isBSpline(TextureKernel k) {
    return k == TextureKernel::CubicBSpline || k == TextureKernel::QuinticBSpline;
}

// ---- Kernel functions --------------------------------------------------------------------------

TEST(TextureKernels, KnownValuesSymmetryAndSupport) {
    struct Expect { TextureKernel k; int radius; double at0, at1, atHalf; };
    // Values from the closed forms: Keys a = -1/2 at 1/2 is 9/16; Mitchell (1/6)(7/8 - 3 + 16/3);
    // cubic B-spline 23/48; quintic B-spline 1/2 is 1682/3840; Lanczos3 sinc(1/2) sinc(1/6).
    const double pi = 3.14159265358979323846;
    const double lanczosHalf = (std::sin(pi / 2) / (pi / 2)) * (std::sin(pi / 6) / (pi / 6));
    const std::vector<Expect> expects = {
        {TextureKernel::Linear, 1, 1.0, 0.0, 0.5},
        {TextureKernel::CatmullRom, 2, 1.0, 0.0, 9.0 / 16.0},
        {TextureKernel::MitchellNetravali, 2, 8.0 / 9.0, 1.0 / 18.0,
         (7.0 / 8.0 - 3.0 + 16.0 / 3.0) / 6.0},
        {TextureKernel::CubicBSpline, 2, 2.0 / 3.0, 1.0 / 6.0, 23.0 / 48.0},
        {TextureKernel::Lanczos3, 3, 1.0, 0.0, lanczosHalf},
        {TextureKernel::QuinticBSpline, 3, 66.0 / 120.0, 26.0 / 120.0, 1682.0 / 3840.0},
    };
    for (const Expect& e : expects) {
        SCOPED_TRACE(name(e.k));
        EXPECT_EQ(dicraster::kernelRadius(e.k), e.radius);
        EXPECT_NEAR(dicraster::kernelWeight(e.k, 0.0), e.at0, 1e-15);
        EXPECT_NEAR(dicraster::kernelWeight(e.k, 1.0), e.at1, 1e-15);
        EXPECT_NEAR(dicraster::kernelWeight(e.k, -1.0), e.at1, 1e-15);
        EXPECT_NEAR(dicraster::kernelWeight(e.k, 0.5), e.atHalf, 1e-15);
        for (double x = 0.0; x < e.radius + 1.0; x += 0.0371)
            EXPECT_EQ(dicraster::kernelWeight(e.k, x), dicraster::kernelWeight(e.k, -x));
        EXPECT_EQ(dicraster::kernelWeight(e.k, e.radius), 0.0);
        EXPECT_EQ(dicraster::kernelWeight(e.k, e.radius + 0.3), 0.0);
        // Continuity across the piece boundaries.
        for (int b = 1; b <= e.radius; ++b)
            EXPECT_NEAR(dicraster::kernelWeight(e.k, b - 1e-9),
                        dicraster::kernelWeight(e.k, b + 1e-9), 1e-8);
    }
    EXPECT_EQ(dicraster::kernelRadius(TextureKernel::Nearest), 1);
    EXPECT_EQ(dicraster::kernelWeight(TextureKernel::Nearest, 0.49), 1.0);
    EXPECT_EQ(dicraster::kernelWeight(TextureKernel::Nearest, -0.5), 1.0);
    EXPECT_EQ(dicraster::kernelWeight(TextureKernel::Nearest, 0.5), 0.0);
}

TEST(TextureKernels, PartitionOfUnity) {
    double lanczosMaxDev = 0.0;
    for (TextureKernel k : kAllKernels) {
        SCOPED_TRACE(name(k));
        const int r = dicraster::kernelRadius(k);
        for (int n = 0; n <= 200; ++n) {
            const double x = -3.0 + 6.0 * n / 200.0 + 1e-3 * std::sin(n);
            double sum = 0.0;
            for (int i = static_cast<int>(std::floor(x)) - r - 1; i <= std::floor(x) + r + 1; ++i)
                sum += dicraster::kernelWeight(k, x - i);
            if (k == TextureKernel::Lanczos3)
                lanczosMaxDev = std::max(lanczosMaxDev, std::abs(sum - 1.0));
            else
                EXPECT_NEAR(sum, 1.0, 1e-12) << "x = " << x;
        }
    }
    // The raw Lanczos-3 sum ripples, which is why the sampler renormalises each axis.
    std::cout << "[ info ] raw Lanczos3 max |sum - 1| = " << lanczosMaxDev << "\n";
    EXPECT_GT(lanczosMaxDev, 1e-4);
    EXPECT_LT(lanczosMaxDev, 2e-2);
}

TEST(TextureSampler, ConstantTextureIsReproduced) {
    // Partition of unity as seen through the sampler, including the normalised Lanczos-3 weights
    // and the border (clamped indices still sum the full weight onto edge texels).
    const Texture tex = textureOf(9, 7, [](int, int) { return 3.25; });
    for (TextureKernel k : kAllKernels) {
        for (KernelEvaluation ev : {KernelEvaluation::Direct, KernelEvaluation::LookupLerp,
                                    KernelEvaluation::Lookup}) {
            SCOPED_TRACE(name(k) + " evaluation " + std::to_string(static_cast<int>(ev)));
            const bool exact = ev == KernelEvaluation::Direct || k == TextureKernel::Lanczos3 ||
                               k == TextureKernel::Nearest || k == TextureKernel::Linear;
            const TextureSampler smp(tex, k, ev);
            for (double s = -0.2; s < 1.2; s += 0.0173)
                for (double t = -0.2; t < 1.2; t += 0.0191)
                    EXPECT_NEAR(sample1(smp, s, t), 3.25, exact ? 1e-12 : 3.25 * 1e-2);
        }
    }
}

// ---- Interpolation at texel centres ------------------------------------------------------------

TEST(TextureSampler, InterpolatingKernelsReproduceTexelCentres) {
    const int w = 8, h = 6;
    const Texture tex(w, h, 1, randomValues(w * h, 1));
    for (TextureKernel k : {TextureKernel::Nearest, TextureKernel::Linear,
                            TextureKernel::CatmullRom, TextureKernel::Lanczos3}) {
        SCOPED_TRACE(name(k));
        const TextureSampler smp(tex, k);
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i)
                EXPECT_NEAR(sample1(smp, (i + 0.5) / w, (j + 0.5) / h), tex.texel(i, j, 0), 1e-12);
    }
}

TEST(TextureSampler, SmoothingKernelsBlurADelta) {
    // A unit delta sampled at its own centre gives w(0)^2, and one texel over w(1) w(0).
    const int n = 9, c = 4;
    const Texture delta = textureOf(n, n, [](int i, int j) { return i == c && j == c ? 1. : 0.; });
    struct Expect { TextureKernel k; double w0, w1; };
    for (const Expect& e : {Expect{TextureKernel::MitchellNetravali, 8.0 / 9.0, 1.0 / 18.0},
                            Expect{TextureKernel::CubicBSpline, 2.0 / 3.0, 1.0 / 6.0},
                            Expect{TextureKernel::QuinticBSpline, 11.0 / 20.0, 13.0 / 60.0}}) {
        SCOPED_TRACE(name(e.k));
        const TextureSampler smp(delta, e.k);
        EXPECT_NEAR(sampleAtTexel(smp, c, c), e.w0 * e.w0, 1e-14);
        EXPECT_NEAR(sampleAtTexel(smp, c + 1, c), e.w1 * e.w0, 1e-14);
        EXPECT_NEAR(sampleAtTexel(smp, c + 1, c - 1), e.w1 * e.w1, 1e-14);
        EXPECT_LT(sampleAtTexel(smp, c, c), 0.9);  // not interpolating
    }
}

TEST(TextureSampler, PrefilteredBSplinesInterpolateAllTexelsIncludingBorder) {
    // Small sizes exercise the mirror fold repeatedly (taps reach 3 texels beyond a 1- or 2-wide
    // image); the delta shows the coefficients are not the texels themselves.
    const std::vector<std::pair<int, int>> sizes = {{1, 1}, {1, 5}, {2, 2},
                                                    {3, 2}, {4, 7}, {13, 11}};
    for (TextureKernel k : {TextureKernel::CubicBSpline, TextureKernel::QuinticBSpline}) {
        for (auto [w, h] : sizes) {
            SCOPED_TRACE(name(k) + " " + std::to_string(w) + "x" + std::to_string(h));
            const Texture tex(w, h, 1, randomValues(w * h, 10 + w * h));
            const Texture coeffs = tex.prefiltered(k);
            EXPECT_TRUE(coeffs.isPrefiltered());
            EXPECT_FALSE(tex.isPrefiltered());
            for (KernelEvaluation ev : {KernelEvaluation::Direct, KernelEvaluation::LookupLerp}) {
                const TextureSampler smp(coeffs, k, ev);
                const double tol = ev == KernelEvaluation::Direct ? 1e-12 : 1e-5;
                double maxErr = 0.0;
                for (int j = 0; j < h; ++j)
                    for (int i = 0; i < w; ++i)
                        maxErr = std::max(maxErr, std::abs(sampleAtTexel(smp, i, j) -
                                                           tex.texel(i, j, 0)));
                EXPECT_LT(maxErr, tol);
            }
            // Outside the texel-centre range the image is the edge texel, as for clamping.
            const TextureSampler smp(coeffs, k);
            EXPECT_NEAR(sample1(smp, -0.3, -0.2), tex.texel(0, 0, 0), 1e-12);
            EXPECT_NEAR(sample1(smp, 1.4, 1.1), tex.texel(w - 1, h - 1, 0), 1e-12);
        }
    }
    const Texture delta = textureOf(9, 9, [](int i, int j) { return i == 0 && j == 4 ? 1. : 0.; });
    for (TextureKernel k : {TextureKernel::CubicBSpline, TextureKernel::QuinticBSpline}) {
        const Texture coeffs = delta.prefiltered(k);
        EXPECT_GT(coeffs.texel(0, 4, 0), 1.5);  // sharpening: coefficient exceeds the texel
        const TextureSampler smp(coeffs, k);
        for (int j = 0; j < 9; ++j)
            for (int i = 0; i < 9; ++i)
                EXPECT_NEAR(sampleAtTexel(smp, i, j), delta.texel(i, j, 0), 1e-12) << i << "," << j;
    }
}

// ---- Polynomial reproduction -------------------------------------------------------------------

// Samples at scattered points whose taps stay `margin` texels away from the border.
double maxErrorVsPolynomial(const TextureSampler& smp, int n, double margin,
                            const std::function<double(double, double)>& p) {
    double maxErr = 0.0;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(margin, n - 1 - margin);
    for (int k = 0; k < 300; ++k) {
        const double x = u(rng), y = u(rng);
        maxErr = std::max(maxErr, std::abs(sampleAtTexel(smp, x, y) - p(x, y)));
    }
    return maxErr;
}

TEST(TextureSampler, PolynomialReproduction) {
    // The prefiltered splines are exact only where the mirror boundary's influence, decaying like
    // |z|^distance (|z| = 0.27 cubic, 0.43 quintic), is below the tolerance: ~35 texels in.
    const int n = 100;
    const double margin = 36.0;
    auto ramp = [](double x, double y) { return 1.5 + 0.25 * x - 0.125 * y; };
    auto quad = [](double x, double y) {
        return 2.0 + 0.1 * x - 0.05 * y + 0.01 * x * x - 0.003 * x * y + 0.002 * y * y;
    };
    auto cubic = [](double x, double y) {
        return 1.0 + 0.01 * x * x - 0.0002 * x * x * x + 0.0001 * x * y * y - 0.00015 * y * y * y;
    };
    const Texture rampTex = textureOf(n, n, [&](int i, int j) { return ramp(i, j); });
    const Texture quadTex = textureOf(n, n, [&](int i, int j) { return quad(i, j); });
    const Texture cubicTex = textureOf(n, n, [&](int i, int j) { return cubic(i, j); });

    // Linear functions: every kernel with first-order accuracy, including the approximating ones
    // (B-spline and Mitchell with B + 2C = 1 have zero first moment error).
    for (TextureKernel k : {TextureKernel::Linear, TextureKernel::CatmullRom,
                            TextureKernel::MitchellNetravali, TextureKernel::CubicBSpline,
                            TextureKernel::QuinticBSpline}) {
        SCOPED_TRACE(name(k));
        EXPECT_LT(maxErrorVsPolynomial(TextureSampler(rampTex, k), n, 3.0, ramp), 1e-10);
    }
    for (TextureKernel k : {TextureKernel::CubicBSpline, TextureKernel::QuinticBSpline}) {
        SCOPED_TRACE(name(k) + " prefiltered");
        const Texture rc = rampTex.prefiltered(k), cc = cubicTex.prefiltered(k);
        EXPECT_LT(maxErrorVsPolynomial(TextureSampler(rc, k), n, margin, ramp), 1e-10);
        EXPECT_LT(maxErrorVsPolynomial(TextureSampler(cc, k), n, margin, cubic), 1e-10);
    }
    using K = TextureKernel;
    EXPECT_LT(maxErrorVsPolynomial(TextureSampler(quadTex, K::CatmullRom), n, 3.0, quad), 1e-10);
    // Negative controls: the tests can tell an approximating kernel from an exact one.
    EXPECT_GT(maxErrorVsPolynomial(TextureSampler(quadTex, K::CubicBSpline), n, 3.0, quad), 1e-3);
    EXPECT_GT(maxErrorVsPolynomial(TextureSampler(cubicTex, K::CatmullRom), n, 3.0, cubic), 1e-6);
    EXPECT_GT(maxErrorVsPolynomial(TextureSampler(rampTex, K::Lanczos3), n, 3.0, ramp), 1e-6);
}

// ---- Lookup tables -----------------------------------------------------------------------------

TEST(TextureSampler, LookupTablesApproximateDirectEvaluation) {
    // Texels in [0, 1], so absolute errors are relative to the full range. Expected scale for a
    // table of 512 entries per texel: nearest entry ~ h/2 |w'|, lerp ~ h^2/8 |w''|, h = 1 / 512.
    const int w = 24, h = 20;
    const Texture tex(w, h, 1, randomValues(w * h, 3));
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<std::pair<double, double>> pts(4000);
    for (auto& p : pts) p = {u(rng), u(rng)};
    for (TextureKernel k : kTableKernels) {
        SCOPED_TRACE(name(k));
        const TextureSampler direct(tex, k, KernelEvaluation::Direct);
        const TextureSampler lookup(tex, k, KernelEvaluation::Lookup);
        const TextureSampler lerp(tex, k, KernelEvaluation::LookupLerp);
        double eLookup = 0.0, eLerp = 0.0;
        for (auto [s, t] : pts) {
            const double d = sample1(direct, s, t);
            eLookup = std::max(eLookup, std::abs(sample1(lookup, s, t) - d));
            eLerp = std::max(eLerp, std::abs(sample1(lerp, s, t) - d));
        }
        std::cout << "[ info ] " << name(k) << ": max |Lookup - Direct| = " << eLookup
                  << ", max |LookupLerp - Direct| = " << eLerp << "\n";
        EXPECT_LT(eLookup, 5e-3);
        EXPECT_LT(eLerp, 1.5e-5);
        EXPECT_GT(eLookup, 100.0 * eLerp);  // the lerp form really interpolates
    }
}

TEST(TextureSampler, LookupTableWeightError) {
    // A delta sampled along its own row returns w_table(dx) w_table(0), and entry 0 is exact, so
    // this isolates the per-weight table error (not for Lanczos3: its weights are renormalised).
    const int n = 9, c = 4;
    const Texture delta = textureOf(n, n, [](int i, int j) { return i == c && j == c ? 1. : 0.; });
    for (TextureKernel k : kTableKernels) {
        if (k == TextureKernel::Lanczos3) continue;
        SCOPED_TRACE(name(k));
        const int r = dicraster::kernelRadius(k);
        const double w0 = dicraster::kernelWeight(k, 0.0);
        const TextureSampler lookup(delta, k, KernelEvaluation::Lookup);
        const TextureSampler lerp(delta, k, KernelEvaluation::LookupLerp);
        double eLookup = 0.0, eLerp = 0.0;
        for (double d = -r; d <= r; d += 0.000731) {
            const double exact = dicraster::kernelWeight(k, d);
            eLookup = std::max(eLookup, std::abs(sampleAtTexel(lookup, c + d, c) / w0 - exact));
            eLerp = std::max(eLerp, std::abs(sampleAtTexel(lerp, c + d, c) / w0 - exact));
        }
        std::cout << "[ info ] " << name(k) << ": max weight error Lookup = " << eLookup
                  << ", LookupLerp = " << eLerp << "\n";
        // Interpolation error bounds for table spacing h = R / 1023: nearest entry h/2 sup|w'|,
        // lerp h^2/8 sup|w''|, with the derivatives estimated by finite differences of w.
        double d1 = 0.0, d2 = 0.0;
        const double e = 1e-4;
        for (double x = e; x < r - e; x += 1e-3) {
            const double wm = dicraster::kernelWeight(k, x - e), wc = dicraster::kernelWeight(k, x),
                         wp = dicraster::kernelWeight(k, x + e);
            d1 = std::max(d1, std::abs(wp - wm) / (2 * e));
            d2 = std::max(d2, std::abs(wp - 2 * wc + wm) / (e * e));
        }
        const double h = r / 1023.0;
        EXPECT_LT(eLookup, 0.5 * h * d1 * 1.02);
        EXPECT_LT(eLerp, 0.125 * h * h * d2 * 1.02);
        EXPECT_GT(eLerp, 0.125 * h * h * d2 * 0.3);  // a table, not direct evaluation
    }
}

// ---- Channels, coordinates, input --------------------------------------------------------------

TEST(TextureSampler, RgbChannelsMatchGreyTextures) {
    const int w = 7, h = 5;
    std::vector<Texture> grey;
    for (int c = 0; c < 3; ++c) grey.emplace_back(w, h, 1, randomValues(w * h, 20 + c));
    std::vector<double> rgb(w * h * 3);
    for (int p = 0; p < w * h; ++p)
        for (int c = 0; c < 3; ++c) rgb[p * 3 + c] = grey[c].texels()[p];
    const Texture colour(w, h, 3, rgb);
    for (TextureKernel k : kAllKernels) {
        for (bool pre : {false, true}) {
            if (pre && !isBSpline(k)) continue;
            SCOPED_TRACE(name(k) + (pre ? " prefiltered" : ""));
            const Texture col = pre ? colour.prefiltered(k) : colour;
            std::vector<Texture> g;
            for (int c = 0; c < 3; ++c) g.push_back(pre ? grey[c].prefiltered(k) : grey[c]);
            std::vector<TextureSampler> sg;
            for (int c = 0; c < 3; ++c) sg.emplace_back(g[c], k, KernelEvaluation::LookupLerp);
            const TextureSampler sc(col, k, KernelEvaluation::LookupLerp);
            for (double s = -0.1; s < 1.1; s += 0.037)
                for (double t = -0.1; t < 1.1; t += 0.041) {
                    double out[3];
                    sc.sample(s, t, out);
                    for (int c = 0; c < 3; ++c)
                        EXPECT_NEAR(out[c], sample1(sg[c], s, t), 1e-14);
                }
        }
    }
}

TEST(TextureSampler, CoordinateConvention) {
    const int w = 5, h = 3;
    const Texture tex = textureOf(w, h, [](int i, int j) { return 10.0 * j + i; });
    const TextureSampler nearest(tex, TextureKernel::Nearest);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
            EXPECT_EQ(sample1(nearest, (i + 0.5) / w, (j + 0.5) / h), 10.0 * j + i);
    // Nearest changes texel exactly at the texel edge s = i / w.
    EXPECT_EQ(sample1(nearest, 2.0 / w - 1e-9, 0.5), 11.0);
    EXPECT_EQ(sample1(nearest, 2.0 / w + 1e-9, 0.5), 12.0);

    const Texture t2(2, 2, 1, {1.0, 2.0, 3.0, 4.0});  // row 0 = {1, 2}
    const TextureSampler n2(t2, TextureKernel::Nearest);
    EXPECT_EQ(sample1(n2, 0.25, 0.25), 1.0);
    EXPECT_EQ(sample1(n2, 0.75, 0.25), 2.0);
    EXPECT_EQ(sample1(n2, 0.25, 0.75), 3.0);
    const TextureSampler l2(t2, TextureKernel::Linear);
    EXPECT_NEAR(sample1(l2, 0.5, 0.25), 1.5, 1e-15);   // halfway between (0,0) and (1,0)
    EXPECT_NEAR(sample1(l2, 0.5, 0.5), 2.5, 1e-15);
    EXPECT_NEAR(sample1(l2, 0.0, 0.0), 1.0, 1e-15);    // clamped to the edge texel
    EXPECT_NEAR(sample1(l2, -3.0, 7.0), 3.0, 1e-15);

    // Coordinates far outside, or not numbers, must not index out of bounds.
    for (TextureKernel k : kAllKernels) {
        const TextureSampler smp(tex, k);
        for (double s : {-1e300, 1e300, std::nan(""), -std::numeric_limits<double>::infinity()})
            EXPECT_TRUE(std::isfinite(sample1(smp, s, s)));
    }
}

void expectInputError(const std::function<void()>& f, const std::vector<std::string>& parts) {
    try {
        f();
        ADD_FAILURE() << "no InputError thrown";
    } catch (const InputError& e) {
        const std::string msg = e.what();
        for (const std::string& p : parts) EXPECT_NE(msg.find(p), std::string::npos) << msg;
    }
}

TEST(Texture, RejectsBadInput) {
    expectInputError([] { Texture(0, 4, 1, {}); }, {"size", "0 x 4"});
    expectInputError([] { Texture(3, -1, 1, {}); }, {"size", "3 x -1"});
    expectInputError([] { Texture(2, 2, 2, std::vector<double>(8)); }, {"channels", "2"});
    expectInputError([] { Texture(2, 2, 4, std::vector<double>(16)); }, {"channels", "4"});
    expectInputError([] { Texture(3, 2, 3, std::vector<double>(17)); },
                     {"mismatch", "expected 18", "got 17"});
    std::vector<double> v(12, 1.0);
    v[7] = std::nan("");
    expectInputError([&] { Texture(2, 2, 3, v); },
                     {"non-finite", "index 7", "column 0", "row 1", "channel 1"});
    v[7] = std::numeric_limits<double>::infinity();
    expectInputError([&] { Texture(2, 2, 3, v); }, {"non-finite", "index 7"});
    v[7] = -std::numeric_limits<double>::max();  // finite, but its weighted sums overflow
    expectInputError([&] { Texture(2, 2, 3, v); }, {"above 1e300", "index 7", "channel 1"});
    v[7] = 1e300;
    EXPECT_NO_THROW(Texture(2, 2, 3, v));

    const Texture ok(2, 2, 1, {1, 2, 3, 4});
    for (TextureKernel k : kAllKernels) {
        if (isBSpline(k)) continue;
        expectInputError([&] { (void)ok.prefiltered(k); }, {"not a B-spline", name(k)});
    }
    const Texture pre = ok.prefiltered(TextureKernel::CubicBSpline);
    expectInputError([&] { (void)pre.prefiltered(TextureKernel::CubicBSpline); }, {"already"});
    expectInputError([&] { TextureSampler(pre, TextureKernel::QuinticBSpline); },
                     {"prefiltered for CubicBSpline", "QuinticBSpline"});
    expectInputError([&] { TextureSampler(Texture(), TextureKernel::Linear); }, {"empty"});
}

TEST(Texture, FromPixelsKeepsIntegerUnits) {
    const std::vector<std::uint8_t> p8 = {0, 1, 128, 255};
    const Texture t8 = Texture::fromPixels<std::uint8_t>(2, 2, 1, p8);
    EXPECT_EQ(t8.texel(0, 0, 0), 0.0);
    EXPECT_EQ(t8.texel(1, 0, 0), 1.0);
    EXPECT_EQ(t8.texel(0, 1, 0), 128.0);
    EXPECT_EQ(t8.texel(1, 1, 0), 255.0);
    const std::vector<std::uint16_t> p16 = {0, 1000, 65535, 4095, 7, 65534};
    const Texture t16 = Texture::fromPixels<std::uint16_t>(1, 2, 3, p16);
    EXPECT_EQ(t16.width(), 1);
    EXPECT_EQ(t16.height(), 2);
    EXPECT_EQ(t16.channels(), 3);
    EXPECT_EQ(t16.texel(0, 0, 2), 65535.0);
    EXPECT_EQ(t16.texel(0, 1, 0), 4095.0);
    EXPECT_EQ(t16.texel(0, 1, 2), 65534.0);
    double out[3];
    TextureSampler(t16, TextureKernel::Nearest).sample(0.5, 0.75, out);
    EXPECT_EQ(out[0], 4095.0);
    EXPECT_EQ(out[1], 7.0);
    EXPECT_EQ(out[2], 65534.0);
}

}  // namespace

// The batched sampler (SIMD for grey BC-cubics away from the border) against sample() itself,
// over the whole texture including the border bands and outside [0, 1].
TEST(TextureBatch, AgreesWithSampleForEveryKernel) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> grey(0.0, 255.0), coord(-0.05, 1.05);
    for (int channels : {1, 3}) {
        std::vector<double> texels(37 * 23 * channels);
        for (auto& v : texels) v = grey(rng);
        const dicraster::Texture tex(37, 23, channels, texels);
        for (auto kernel : {dicraster::TextureKernel::Nearest, dicraster::TextureKernel::Linear,
                            dicraster::TextureKernel::CatmullRom, dicraster::TextureKernel::MitchellNetravali,
                            dicraster::TextureKernel::CubicBSpline, dicraster::TextureKernel::Lanczos3,
                            dicraster::TextureKernel::QuinticBSpline}) {
            for (auto ev : {dicraster::KernelEvaluation::Direct, dicraster::KernelEvaluation::Lookup,
                            dicraster::KernelEvaluation::LookupLerp}) {
                const dicraster::TextureSampler sampler(tex, kernel, ev);
                std::vector<double> s(1000), t(1000), batch(1000 * channels), one(channels);
                for (std::size_t k = 0; k < s.size(); ++k) s[k] = coord(rng), t[k] = coord(rng);
                sampler.sampleBatch(s.data(), t.data(), s.size(), batch.data());
                for (std::size_t k = 0; k < s.size(); ++k) {
                    sampler.sample(s[k], t[k], one.data());
                    for (int c = 0; c < channels; ++c)
                        ASSERT_NEAR(batch[k * channels + c], one[c], 1e-12 * 255.0)
                            << "kernel " << static_cast<int>(kernel) << " at " << s[k] << ", " << t[k];
                }
            }
        }
    }
}
