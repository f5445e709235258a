// Texture images and their reconstruction kernels (sec. 2.5, 3.4; eq. 33).
//
// Texture coordinates follow VTK/OpenGL: (0, 0) is the first texel of the first row, s runs along a
// row, t across rows, and texel (i, j) has its centre at ((i + 1/2) / w, (j + 1/2) / h). Outside the
// texel centres the image is extended by clamping to the edge texel.
//
// B-spline kernels (cubic, quintic) smooth: they approximate rather than interpolate the texels.
// Prefiltering replaces the texels by their B-spline coefficients (Unser's recursive filter, mirror
// boundaries) so that the spline interpolates the original texels; `prefiltered()` returns such a
// copy and SampleMode says which the sampler should assume.
#pragma once

#include <dicraster/math.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace dicraster {

enum class TextureKernel {
    Nearest,
    Linear,
    CatmullRom,
    MitchellNetravali,  // B = C = 1/3
    CubicBSpline,
    Lanczos3,
    QuinticBSpline,
};

// How a cubic/quintic/Lanczos kernel weight is evaluated: directly (Horner), from a table of 512
// entries per texel of distance (nearest entry), or from the table with linear interpolation.
enum class KernelEvaluation { Direct, Lookup, LookupLerp };

// Every kernel, in the enum's order, and each one's name ("CatmullRom", ...): the one table of
// them, for messages, tests and benchmarks.
inline constexpr std::array<TextureKernel, 7> kTextureKernels = {
    TextureKernel::Nearest,      TextureKernel::Linear,   TextureKernel::CatmullRom,    TextureKernel::MitchellNetravali,
    TextureKernel::CubicBSpline, TextureKernel::Lanczos3, TextureKernel::QuinticBSpline};
const char* textureKernelName(TextureKernel kernel);

class Texture {
public:
    Texture() = default;
    // Texels row-major, row 0 first (t = 0), channels interleaved; values in the caller's units
    // (e.g. 0–255 for an 8-bit image). Throws InputError for a zero size, a channel count other
    // than 1 or 3, a size mismatch, or a texel that is non-finite or above 1e300 in magnitude
    // (naming its index).
    Texture(int width, int height, int channels, std::vector<double> texels);

    template <class T>
    static Texture fromPixels(int width, int height, int channels, std::span<const T> pixels) {
        return Texture(width, height, channels, std::vector<double>(pixels.begin(), pixels.end()));
    }

    int width() const { return width_; }
    int height() const { return height_; }
    int channels() const { return channels_; }
    bool isPrefiltered() const { return prefiltered_; }
    // The B-spline the coefficients are for; meaningful only when isPrefiltered().
    TextureKernel prefilterKernel() const { return prefilter_kernel_; }
    const std::vector<double>& texels() const { return texels_; }
    double texel(int i, int j, int c) const {
        return texels_[(static_cast<std::size_t>(j) * width_ + i) * channels_ + c];
    }

    // A copy holding B-spline coefficients for `kernel` (CubicBSpline or QuinticBSpline) so that
    // sampling it with that kernel interpolates this texture. Throws InputError for other kernels.
    Texture prefiltered(TextureKernel kernel) const;

private:
    int width_ = 0, height_ = 0, channels_ = 0;
    std::vector<double> texels_;
    bool prefiltered_ = false;
    TextureKernel prefilter_kernel_ = TextureKernel::Nearest;
};

// Kernel weight w(x) for the separable reconstruction filter; support radius in texels.
double kernelWeight(TextureKernel kernel, double x);
int kernelRadius(TextureKernel kernel);

class TextureSampler {
public:
    TextureSampler(const Texture& texture, TextureKernel kernel,
                   KernelEvaluation evaluation = KernelEvaluation::Direct);

    // Writes texture.channels() values for texture coordinate (s, t).
    void sample(double s, double t, double* out) const;
    // sample() for n coordinates, out[k * channels + c]. Grey BC-cubic kernels (Catmull-Rom,
    // Mitchell-Netravali, cubic B-spline), in any KernelEvaluation, take a SIMD path away from
    // the border; the result agrees with sample() to rounding (bit for bit for the lookup forms).
    void sampleBatch(const double* s, const double* t, std::size_t n, double* out) const;

    const Texture& texture() const { return *texture_; }
    TextureKernel kernel() const { return kernel_; }

private:
    const Texture* texture_;
    TextureKernel kernel_;
    KernelEvaluation evaluation_;
    std::vector<double> table_;      // kernelWeight sampled over [0, radius], for the lookup forms
    std::vector<double> tap_table_;  // the same weights per tap and sample fraction (SIMD batch)
    double cubic_b_ = -1.0, cubic_c_ = 0.0;  // B, C of a BC-cubic with a SIMD batch path; B < 0: none
};

}  // namespace dicraster
