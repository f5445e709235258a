#include <dicraster/sensor_model.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>

namespace dicraster {

namespace {

[[noreturn]] void fail(const std::string& what) { throw InputError("sensor model: " + what); }

void requireNonNegative(double value, const char* name) {
    if (!(std::isfinite(value) && value >= 0.0))
        fail(std::string(name) + " must be finite and >= 0 (got " + std::to_string(value) + ")");
}

// Half-sample symmetric reflection of index i into [0, n): period 2n, so it also holds for kernels
// wider than the image.
int reflect(int i, int n) {
    const int period = 2 * n;
    int m = i % period;
    if (m < 0) m += period;
    return m < n ? m : period - 1 - m;
}

std::vector<double> gaussianKernel(double sigma, int& radius) {
    // ceil(8σ) leaves a tail of erfc(8 / sqrt 2) ≈ 1e-15 of the mass outside: the truncated kernel
    // equals the continuous Gaussian to rounding once σ is large enough for the sampled sum to be
    // sqrt(2π) σ (σ >= ~1.2).
    radius = static_cast<int>(std::ceil(8.0 * sigma));
    std::vector<double> g(2 * static_cast<std::size_t>(radius) + 1);
    double sum = 0.0;
    for (int k = -radius; k <= radius; ++k) sum += g[k + radius] = std::exp(-0.5 * k * k / (sigma * sigma));
    for (double& w : g) w /= sum;
    return g;
}

// SplitMix64's finaliser: a bijective mix, so distinct inputs give distinct seeds.
std::uint64_t mix(std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

}  // namespace

PixelValues gaussianBlur(const PixelValues& values, int width, int height, int channels,
                         double sigma_px) {
    if (width <= 0 || height <= 0 || channels <= 0 ||
        values.size() != static_cast<std::size_t>(width) * height * channels)
        fail("image of " + std::to_string(width) + " x " + std::to_string(height) + " x " +
             std::to_string(channels) + " does not match its " + std::to_string(values.size()) + " values");
    if (!(std::isfinite(sigma_px) && sigma_px > 0.0 && sigma_px <= 100.0))
        fail("psf_sigma_px must be in (0, 100] (got " + std::to_string(sigma_px) + ")");
    int R = 0;
    const std::vector<double> g = gaussianKernel(sigma_px, R);
    const std::size_t C = static_cast<std::size_t>(channels), W = width, H = height;
    std::vector<double> rows(values.size());
    PixelValues out(values.size());
    std::vector<int> ix(W + 2 * R), iy(H + 2 * R);
    for (int i = -R; i < width + R; ++i) ix[i + R] = reflect(i, width);
    for (int i = -R; i < height + R; ++i) iy[i + R] = reflect(i, height);
    for (std::size_t y = 0; y < H; ++y)
        for (std::size_t x = 0; x < W; ++x)
            for (std::size_t c = 0; c < C; ++c) {
                double acc = 0.0;
                for (int k = -R; k <= R; ++k)
                    acc += g[k + R] * values[(y * W + ix[x - k + R]) * C + c];
                rows[(y * W + x) * C + c] = acc;
            }
    for (std::size_t y = 0; y < H; ++y)
        for (std::size_t x = 0; x < W; ++x)
            for (std::size_t c = 0; c < C; ++c) {
                double acc = 0.0;
                for (int k = -R; k <= R; ++k)
                    acc += g[k + R] * rows[(iy[y - k + R] * W + x) * C + c];
                out[(y * W + x) * C + c] = acc;
            }
    return out;
}

Image applySensorModel(const Image& ideal, const SensorModel& m) {
    if (ideal.width <= 0 || ideal.height <= 0 || ideal.channels <= 0 ||
        ideal.values.size() != static_cast<std::size_t>(ideal.width) * ideal.height * ideal.channels)
        fail("image of " + std::to_string(ideal.width) + " x " + std::to_string(ideal.height) + " x " +
             std::to_string(ideal.channels) + " does not match its " + std::to_string(ideal.values.size()) + " values");
    for (std::size_t i = 0; i < ideal.values.size(); ++i)
        if (!std::isfinite(ideal.values[i])) fail("image value " + std::to_string(i) + " is not finite");
    requireNonNegative(m.psf_sigma_px, "psf_sigma_px");
    requireNonNegative(m.electrons_per_unit, "electrons_per_unit");
    requireNonNegative(m.input_full_scale, "input_full_scale");
    requireNonNegative(m.full_well_electrons, "full_well_electrons");
    requireNonNegative(m.read_noise_electrons, "read_noise_electrons");
    requireNonNegative(m.black_level, "black_level");
    if (!(std::isfinite(m.dn_per_unit) && m.dn_per_unit > 0.0))
        fail("dn_per_unit must be positive and finite (got " + std::to_string(m.dn_per_unit) + ")");
    if (m.bit_depth != 0 && (m.bit_depth < 8 || m.bit_depth > 16))
        fail("bit_depth must be 0 (off) or 8 ... 16 (got " + std::to_string(m.bit_depth) + ")");
    if (m.psf_sigma_px > 100.0) fail("psf_sigma_px must be at most 100 (got " + std::to_string(m.psf_sigma_px) + ")");
    if (m.electrons_per_unit > 0.0 && m.input_full_scale > 0.0)
        fail("give electrons_per_unit or input_full_scale (with full_well_electrons), not both");
    if (m.input_full_scale > 0.0 && !(m.full_well_electrons > 0.0))
        fail("input_full_scale needs full_well_electrons to derive the gain");
    const double gain = m.electrons_per_unit > 0.0 ? m.electrons_per_unit
                        : m.input_full_scale > 0.0 ? m.full_well_electrons / m.input_full_scale
                                                   : 0.0;
    const bool electrons = m.shot_noise || m.read_noise_electrons > 0.0 || m.full_well_electrons > 0.0 || gain > 0.0;
    if (electrons && !(gain > 0.0))
        fail("shot noise, read noise and a full well need a gain: set electrons_per_unit, or "
             "full_well_electrons with input_full_scale");

    Image out = ideal;
    PixelValues& v = out.values;
    if (m.psf_sigma_px > 0.0) v = gaussianBlur(v, out.width, out.height, out.channels, m.psf_sigma_px);

    if (electrons) {
        std::mt19937_64 rng(m.seed);
        std::normal_distribution<double> read(0.0, m.read_noise_electrons > 0.0 ? m.read_noise_electrons : 1.0);
        for (double& value : v) {
            double e = gain * std::max(value, 0.0);
            if (m.shot_noise && e > 0.0) e = static_cast<double>(std::poisson_distribution<long long>(e)(rng));
            if (m.full_well_electrons > 0.0) e = std::min(e, m.full_well_electrons);
            if (m.read_noise_electrons > 0.0) e += read(rng);
            value = e / gain;
        }
    }
    // Skipped when neutral, so that an ideal image keeps its bits (−0.0 + 0.0 would not).
    if (m.dn_per_unit != 1.0 || m.black_level != 0.0)
        for (double& value : v) value = m.dn_per_unit * value + m.black_level;
    if (m.bit_depth > 0) {
        const double top = std::ldexp(1.0, m.bit_depth) - 1.0;
        for (double& value : v) value = std::clamp(std::floor(value + 0.5), 0.0, top);
    }
    return out;
}

std::uint64_t sensorSeed(std::uint64_t base, int frame, int camera) {
    return mix(mix(mix(base) ^ static_cast<std::uint32_t>(frame)) ^ static_cast<std::uint32_t>(camera));
}

}  // namespace dicraster
