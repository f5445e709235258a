// Texture images, reconstruction kernels and the sampler (sec. 2.5, 3.4; eq. 33).
//
// Border handling. Plain textures are extended by clamping tap indices to the edge texel. A
// prefiltered texture holds B-spline coefficients computed with mirror (whole-sample symmetric)
// boundaries, i.e. coefficients of the mirror-extended image; clamping its indices would sample a
// different extension and miss the outermost texels badly (by up to half the range of a random
// [0, 1] texture for the cubic; the quintic misses by more, and on the second ring too). The
// sampler therefore mirrors tap indices for prefiltered textures, which makes the spline pass
// through every texel centre including the border ones, and clamps the continuous coordinate to
// the texel-centre range so that outside it the image is the edge texel, as for plain textures.
// A prefiltered texture may only be sampled with the kernel it was prefiltered for.
//
// Lanczos-3 weights are renormalised per axis to sum to one (texture_kernels.hpp); kernelWeight
// returns the raw sinc(x) sinc(x/3).
#include <dicraster/texture.hpp>

#include "simd/texture_cubic_batch.hpp"

#include "texture_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace dicraster {

namespace {

using namespace texture_detail;

// Kernel tables hold this many entries per texel of distance, a power of two so that the four taps
// of a sample (distances |f + 1 - m|) sit at the same fraction of their table cells and the lerp of
// all four is one lerp between two rows of the tap table (TextureSampler::tap_table_).
constexpr int kTablePerTexel = 512;

std::string sizeText(int w, int h) { return std::to_string(w) + " x " + std::to_string(h); }

// Whole-sample symmetric reflection of index i into [0, n): ... 2 1 | 0 1 2 ... n-1 | n-2 ...
int mirrorIndex(int i, int n) {
    if (n == 1) return 0;
    const int period = 2 * (n - 1);
    int k = std::abs(i) % period;
    return k < n ? k : period - k;
}

// ---- Prefilter (Unser 1993; Thevenaz, Blu & Unser 2000, mirror boundaries) ---------------------

// Exact causal initial value for the mirror-extended line: the full geometric sum folded over the
// symmetric period, so the result matches the infinite-signal filter to rounding.
double initialCausal(const double* c, int n, double z) {
    double zn = z;
    const double iz = 1.0 / z;
    double z2n = std::pow(z, n - 1);
    double sum = c[0] + z2n * c[n - 1];
    z2n *= z2n * iz;
    for (int k = 1; k <= n - 2; ++k) {
        sum += (zn + z2n) * c[k];
        zn *= z;
        z2n *= iz;
    }
    return sum / (1.0 - zn * zn);
}

double initialAntiCausal(const double* c, int n, double z) {
    return (z / (z * z - 1.0)) * (z * c[n - 2] + c[n - 1]);
}

void prefilterLine(double* c, int n, const double* poles, int npoles) {
    if (n == 1) return;  // a single sample is its own coefficient (constant line)
    double gain = 1.0;
    for (int p = 0; p < npoles; ++p) gain *= (1.0 - poles[p]) * (1.0 - 1.0 / poles[p]);
    for (int k = 0; k < n; ++k) c[k] *= gain;
    for (int p = 0; p < npoles; ++p) {
        const double z = poles[p];
        c[0] = initialCausal(c, n, z);
        for (int k = 1; k < n; ++k) c[k] += z * c[k - 1];
        c[n - 1] = initialAntiCausal(c, n, z);
        for (int k = n - 2; k >= 0; --k) c[k] = z * (c[k + 1] - c[k]);
    }
}

// ---- Separable accumulation --------------------------------------------------------------------

struct Grid {
    const double* data;
    int w, h, channels;
    bool mirror;
};

// Tap positions along one axis: `offsets` are element offsets (index * stride) of the 2R taps
// starting at index `first`. The common case (all taps inside) needs no per-tap fold.
template <int R>
void tapOffsets(int first, int n, bool mirror, std::ptrdiff_t stride, std::ptrdiff_t* offsets) {
    if (first >= 0 && first + 2 * R <= n) {
        for (int m = 0; m < 2 * R; ++m) offsets[m] = (first + m) * stride;
        return;
    }
    for (int m = 0; m < 2 * R; ++m) {
        const int i = first + m;
        const int k = mirror ? mirrorIndex(i, n) : std::clamp(i, 0, n - 1);
        offsets[m] = k * stride;
    }
}

// Clamp written with comparisons so that NaN maps to `lo` and no libm call is emitted (std::fmin,
// std::fmax and std::floor are out-of-line calls on baseline x86-64).
inline double clampCoordinate(double x, double lo, double hi) {
    x = x > lo ? x : lo;
    return x < hi ? x : hi;
}

// Bounded coordinate: keeps floor() representable as int and every tap within R of the image.
// Prefiltered textures clamp to the texel-centre range (see the file comment).
inline double boundCoordinate(double x, int n, int R, bool mirror) {
    return mirror ? clampCoordinate(x, 0.0, n - 1.0) : clampCoordinate(x, -R - 1.0, n + R + 0.0);
}

// floor for x >= -(R + 1): truncation of a shifted, positive value. The shift can round x just
// below an integer up to it, so a negative fraction is moved back by one texel; for x within
// 1e-16 below zero that yields frac == 1, which the weights handle by continuity (and the tables
// by their trailing guard entry).
template <int R>
inline int floorBounded(double x, double& frac) {
    int i = static_cast<int>(x + (R + 2.0)) - (R + 2);
    frac = x - i;
    if (frac < 0.0) {
        --i;
        frac += 1.0;
    }
    return i;
}

// The weight generator is called once per axis; Args carries the table for the lookup forms.
template <class Gen, int C, class... Args>
void sampleSeparable(const Grid& g, double s, double t, double* out, Args... args) {
    constexpr int R = Gen::radius;
    const double x = boundCoordinate(s * g.w - 0.5, g.w, R, g.mirror);
    const double y = boundCoordinate(t * g.h - 0.5, g.h, R, g.mirror);
    double fx, fy;
    const int ix = floorBounded<R>(x, fx), iy = floorBounded<R>(y, fy);

    double wx[2 * R], wy[2 * R];
    Gen::weights(fx, wx, args...);
    Gen::weights(fy, wy, args...);
    std::ptrdiff_t cols[2 * R], rows[2 * R];
    tapOffsets<R>(ix - R + 1, g.w, g.mirror, C, cols);
    tapOffsets<R>(iy - R + 1, g.h, g.mirror, static_cast<std::ptrdiff_t>(g.w) * C, rows);

    double acc[C] = {};
    for (int b = 0; b < 2 * R; ++b) {
        const double* row = g.data + rows[b];
        double racc[C] = {};
        for (int a = 0; a < 2 * R; ++a) {
            const double* p = row + cols[a];
            for (int c = 0; c < C; ++c) racc[c] += wx[a] * p[c];
        }
        for (int c = 0; c < C; ++c) acc[c] += wy[b] * racc[c];
    }
    for (int c = 0; c < C; ++c) out[c] = acc[c];
}

template <int C>
void sampleNearest(const Grid& g, double s, double t, double* out) {
    // floor(x + 1/2): ties go up, matching kernelWeight(Nearest) on [-1/2, 1/2).
    const double x = clampCoordinate(s * g.w, 0.0, g.w - 0.5);
    const double y = clampCoordinate(t * g.h, 0.0, g.h - 0.5);
    const int i = static_cast<int>(x), j = static_cast<int>(y);
    const double* p = g.data + (static_cast<std::ptrdiff_t>(j) * g.w + i) * C;
    for (int c = 0; c < C; ++c) out[c] = p[c];
}

template <int C, class Direct, bool Normalise>
void sampleWithEvaluation(const Grid& g, double s, double t, double* out, KernelEvaluation ev,
                          const double* table) {
    constexpr int R = Direct::radius;
    constexpr double scale = kTablePerTexel;
    switch (ev) {
        case KernelEvaluation::Direct: sampleSeparable<Direct, C>(g, s, t, out); return;
        case KernelEvaluation::Lookup:
            sampleSeparable<TableWeights<R, false, Normalise>, C>(g, s, t, out, table, scale);
            return;
        case KernelEvaluation::LookupLerp:
            sampleSeparable<TableWeights<R, true, Normalise>, C>(g, s, t, out, table, scale);
            return;
    }
}

template <int C>
void sampleChannels(const Grid& g, TextureKernel kernel, KernelEvaluation ev, const double* table,
                    double s, double t, double* out) {
    using CR = CubicWeights<catmullRomInner, catmullRomOuter>;
    using MN = CubicWeights<mitchellInner, mitchellOuter>;
    using B3 = CubicWeights<cubicBInner, cubicBOuter>;
    switch (kernel) {
        case TextureKernel::Nearest: sampleNearest<C>(g, s, t, out); return;
        case TextureKernel::Linear: sampleSeparable<LinearWeights, C>(g, s, t, out); return;
        case TextureKernel::CatmullRom:
            sampleWithEvaluation<C, CR, false>(g, s, t, out, ev, table);
            return;
        case TextureKernel::MitchellNetravali:
            sampleWithEvaluation<C, MN, false>(g, s, t, out, ev, table);
            return;
        case TextureKernel::CubicBSpline:
            sampleWithEvaluation<C, B3, false>(g, s, t, out, ev, table);
            return;
        case TextureKernel::Lanczos3:
            sampleWithEvaluation<C, Lanczos3Weights, true>(g, s, t, out, ev, table);
            return;
        case TextureKernel::QuinticBSpline:
            sampleWithEvaluation<C, QuinticWeights, false>(g, s, t, out, ev, table);
            return;
    }
}

bool usesTable(TextureKernel kernel) {
    return kernel != TextureKernel::Nearest && kernel != TextureKernel::Linear;
}

}  // namespace

const char* textureKernelName(TextureKernel kernel) {
    switch (kernel) {
        case TextureKernel::Nearest: return "Nearest";
        case TextureKernel::Linear: return "Linear";
        case TextureKernel::CatmullRom: return "CatmullRom";
        case TextureKernel::MitchellNetravali: return "MitchellNetravali";
        case TextureKernel::CubicBSpline: return "CubicBSpline";
        case TextureKernel::Lanczos3: return "Lanczos3";
        case TextureKernel::QuinticBSpline: return "QuinticBSpline";
    }
    return "unknown";
}

// ---- Texture -----------------------------------------------------------------------------------

Texture::Texture(int width, int height, int channels, std::vector<double> texels) {
    if (width <= 0 || height <= 0)
        throw InputError("Texture: size must be positive, got " + sizeText(width, height));
    if (channels != 1 && channels != 3)
        throw InputError("Texture: channels must be 1 or 3, got " + std::to_string(channels));
    const std::size_t expected =
        static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * channels;
    if (texels.size() != expected)
        throw InputError("Texture: texel count mismatch: expected " + std::to_string(expected) +
                         " (" + sizeText(width, height) + " x " + std::to_string(channels) +
                         " channels), got " + std::to_string(texels.size()));
    for (std::size_t k = 0; k < texels.size(); ++k) {
        // Above 1e300 the kernel's weighted sums and the resolve's mean could overflow to +-inf.
        if (!(std::abs(texels[k]) <= 1e300)) {
            const std::size_t px = k / channels;
            throw InputError(std::string("Texture: ") + (std::isfinite(texels[k]) ? "texel above 1e300 in magnitude" : "non-finite texel") +
                             " at index " + std::to_string(k) +
                             " (column " + std::to_string(px % width) + ", row " +
                             std::to_string(px / width) + ", channel " +
                             std::to_string(k % channels) + ")");
        }
    }
    width_ = width;
    height_ = height;
    channels_ = channels;
    texels_ = std::move(texels);
}

Texture Texture::prefiltered(TextureKernel kernel) const {
    double poles[2];
    int npoles = 0;
    if (kernel == TextureKernel::CubicBSpline) {
        poles[npoles++] = std::sqrt(3.0) - 2.0;
    } else if (kernel == TextureKernel::QuinticBSpline) {
        poles[npoles++] = std::sqrt(135.0 / 2.0 - std::sqrt(17745.0 / 4.0)) +
                          std::sqrt(105.0 / 4.0) - 13.0 / 2.0;
        poles[npoles++] = std::sqrt(135.0 / 2.0 + std::sqrt(17745.0 / 4.0)) -
                          std::sqrt(105.0 / 4.0) - 13.0 / 2.0;
    } else {
        throw InputError(std::string("Texture::prefiltered: kernel ") + textureKernelName(kernel) +
                         " is not a B-spline (use CubicBSpline or QuinticBSpline)");
    }
    if (prefiltered_)
        throw InputError("Texture::prefiltered: texture already holds B-spline coefficients");
    if (width_ == 0) throw InputError("Texture::prefiltered: empty texture");

    Texture out = *this;
    std::vector<double>& c = out.texels_;
    const int C = channels_;
    std::vector<double> line(std::max(width_, height_));
    for (int ch = 0; ch < C; ++ch) {
        for (int j = 0; j < height_; ++j) {
            double* row = c.data() + static_cast<std::size_t>(j) * width_ * C + ch;
            for (int i = 0; i < width_; ++i) line[i] = row[static_cast<std::size_t>(i) * C];
            prefilterLine(line.data(), width_, poles, npoles);
            for (int i = 0; i < width_; ++i) row[static_cast<std::size_t>(i) * C] = line[i];
        }
        const std::size_t rowStride = static_cast<std::size_t>(width_) * C;
        for (int i = 0; i < width_; ++i) {
            double* col = c.data() + static_cast<std::size_t>(i) * C + ch;
            for (int j = 0; j < height_; ++j) line[j] = col[j * rowStride];
            prefilterLine(line.data(), height_, poles, npoles);
            for (int j = 0; j < height_; ++j) col[j * rowStride] = line[j];
        }
    }
    out.prefiltered_ = true;
    out.prefilter_kernel_ = kernel;
    return out;
}

// ---- Kernels -----------------------------------------------------------------------------------

int kernelRadius(TextureKernel kernel) {
    switch (kernel) {
        case TextureKernel::Nearest:
        case TextureKernel::Linear: return 1;
        case TextureKernel::CatmullRom:
        case TextureKernel::MitchellNetravali:
        case TextureKernel::CubicBSpline: return 2;
        case TextureKernel::Lanczos3:
        case TextureKernel::QuinticBSpline: return 3;
    }
    return 0;
}

double kernelWeight(TextureKernel kernel, double x) {
    if (kernel == TextureKernel::Nearest) return (x >= -0.5 && x < 0.5) ? 1.0 : 0.0;
    const double a = std::abs(x);
    switch (kernel) {
        case TextureKernel::Nearest: break;
        case TextureKernel::Linear: return a < 1.0 ? 1.0 - a : 0.0;
        case TextureKernel::CatmullRom:
            return a < 1.0 ? catmullRomInner(a) : a < 2.0 ? catmullRomOuter(a) : 0.0;
        case TextureKernel::MitchellNetravali:
            return a < 1.0 ? mitchellInner(a) : a < 2.0 ? mitchellOuter(a) : 0.0;
        case TextureKernel::CubicBSpline:
            return a < 1.0 ? cubicBInner(a) : a < 2.0 ? cubicBOuter(a) : 0.0;
        case TextureKernel::Lanczos3: {
            if (a >= 3.0) return 0.0;
            const double u = std::numbers::pi / 3.0 * a;
            return lanczos3FromSin(u, std::sin(u));
        }
        case TextureKernel::QuinticBSpline:
            return a < 1.0 ? quinticB0(a) : a < 2.0 ? quinticB1(a) : a < 3.0 ? quinticB2(a) : 0.0;
    }
    return 0.0;
}

// ---- Sampler -----------------------------------------------------------------------------------

TextureSampler::TextureSampler(const Texture& texture, TextureKernel kernel,
                               KernelEvaluation evaluation)
    : texture_(&texture), kernel_(kernel), evaluation_(evaluation) {
    if (texture.width() <= 0) throw InputError("TextureSampler: empty texture");
    if (texture.isPrefiltered() && texture.prefilterKernel() != kernel)
        throw InputError(std::string("TextureSampler: texture is prefiltered for ") +
                         textureKernelName(texture.prefilterKernel()) + " but sampled with " +
                         textureKernelName(kernel));
    if (evaluation_ != KernelEvaluation::Direct && usesTable(kernel_)) {
        const int r = kernelRadius(kernel_);
        table_.assign(static_cast<std::size_t>(r) * kTablePerTexel + 2, 0.0);  // + trailing guard entry
        for (int k = 0; k <= r * kTablePerTexel; ++k)
            table_[k] = kernelWeight(kernel_, k / static_cast<double>(kTablePerTexel));
    }
    if (texture.channels() == 1) {
        if (kernel_ == TextureKernel::CatmullRom) cubic_b_ = 0.0, cubic_c_ = 0.5;
        if (kernel_ == TextureKernel::MitchellNetravali) cubic_b_ = cubic_c_ = 1.0 / 3.0;
        if (kernel_ == TextureKernel::CubicBSpline) cubic_b_ = 1.0, cubic_c_ = 0.0;
    }
    if (cubic_b_ >= 0.0 && evaluation_ != KernelEvaluation::Direct) {
        // Row k: the table weights of taps -1, 0, 1, 2 (distances 1 + f, f, 1 - f, 2 - f) for a
        // sample at fraction f = k / kTablePerTexel, read from table_ so both forms agree.
        tap_table_.resize(4 * (kTablePerTexel + 1));
        for (int k = 0; k <= kTablePerTexel; ++k)
            for (int m = 0; m < 4; ++m) tap_table_[4 * k + m] = table_[std::abs(k + (1 - m) * kTablePerTexel)];
    }
}

void TextureSampler::sampleBatch(const double* s, const double* t, std::size_t n, double* out) const {
    const int channels = texture_->channels();
    if (cubic_b_ < 0.0) {
        for (std::size_t k = 0; k < n; ++k) sample(s[k], t[k], out + k * channels);
        return;
    }
    const double* texels = texture_->texels().data();
    const int w = texture_->width(), h = texture_->height();
    const detail::CubicBatchTexture batch =
        evaluation_ == KernelEvaluation::Direct
            ? detail::cubicBatchTexture(texels, w, h, cubic_b_, cubic_c_)
            : detail::cubicBatchTableTexture(texels, w, h, evaluation_ == KernelEvaluation::LookupLerp,
                                             tap_table_.data(), kTablePerTexel);
    constexpr std::size_t kChunk = 256;
    std::uint8_t handled[kChunk];
    for (std::size_t k0 = 0; k0 < n; k0 += kChunk) {
        const std::size_t m = std::min(kChunk, n - k0);
        detail::sampleCubicBatch(batch, s + k0, t + k0, m, out + k0, handled);
        for (std::size_t k = 0; k < m; ++k)
            if (!handled[k]) sample(s[k0 + k], t[k0 + k], out + k0 + k);
    }
}

void TextureSampler::sample(double s, double t, double* out) const {
    const Texture& tex = *texture_;
    const Grid g{tex.texels().data(), tex.width(), tex.height(), tex.channels(),
                 tex.isPrefiltered()};
    if (g.channels == 1)
        sampleChannels<1>(g, kernel_, evaluation_, table_.data(), s, t, out);
    else
        sampleChannels<3>(g, kernel_, evaluation_, table_.data(), s, t, out);
}

}  // namespace dicraster
