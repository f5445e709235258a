// The sensor model against theory: Poisson statistics (variance = mean in electrons), read-noise
// standard deviation, quantisation levels, saturation, and the PSF of a delta image against the
// continuous Gaussian. Statistical bounds are 6 standard errors of the estimator, so a correct
// model fails them with probability ~1e-9 — and the seeds are fixed, so each run is the same.
#include <dicraster/sensor_model.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

using namespace dicraster;

namespace {

Image flat(int w, int h, double value, int channels = 1) {
    Image im;
    im.width = w, im.height = h, im.channels = channels;
    im.values.assign(static_cast<std::size_t>(w) * h * channels, value);
    return im;
}

struct Moments {
    double mean = 0, variance = 0;
};

Moments moments(const PixelValues& v) {
    Moments m;
    for (double x : v) m.mean += x;
    m.mean /= v.size();
    for (double x : v) m.variance += (x - m.mean) * (x - m.mean);
    m.variance /= (v.size() - 1);
    return m;
}

void expectInputError(const SensorModel& m, const std::string& fragment, const Image& im = flat(8, 8, 10.0)) {
    try {
        applySensorModel(im, m);
        ADD_FAILURE() << "no InputError for " << fragment;
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
}

}  // namespace

TEST(SensorModel, DefaultLeavesImageBitIdentical) {
    Image im = flat(37, 23, 0.0, 3);
    for (std::size_t i = 0; i < im.values.size(); ++i) im.values[i] = std::sin(0.37 * i) * 100.0;
    im.values[5] = -0.0;  // would become +0.0 through a neutral "x * 1 + 0"
    im.depth.assign(37 * 23, 4.0);
    const Image out = applySensorModel(im, SensorModel{});
    ASSERT_EQ(out.values.size(), im.values.size());
    EXPECT_EQ(std::memcmp(out.values.data(), im.values.data(), im.values.size() * sizeof(double)), 0);
    EXPECT_EQ(out.depth, im.depth);
}

TEST(SensorModel, ShotNoiseIsPoisson) {
    // Mean signal μ_e = 2 e-/unit × 100 units = 200 e-: in units, mean 100, variance 200 / 2² = 50.
    const int n = 512 * 512;
    SensorModel m;
    m.electrons_per_unit = 2.0;
    m.shot_noise = true;
    m.seed = 42;
    for (const double level : {100.0, 3.0}) {
        const Moments s = moments(applySensorModel(flat(512, 512, level), m).values);
        const double var = level / m.electrons_per_unit;
        EXPECT_NEAR(s.mean, level, 6.0 * std::sqrt(var / n)) << level;
        EXPECT_NEAR(s.variance, var, 6.0 * var * std::sqrt(2.0 / n) + 6.0 * std::sqrt(var / n)) << level;
    }
    // Electrons are integers: every value is a multiple of 1/gain.
    const Image out = applySensorModel(flat(64, 64, 7.3), m);
    for (double v : out.values) ASSERT_DOUBLE_EQ(v * 2.0, std::round(v * 2.0));
}

TEST(SensorModel, ReadNoiseStandardDeviation) {
    const int n = 512 * 512;
    SensorModel m;
    m.electrons_per_unit = 4.0;
    m.read_noise_electrons = 6.0;  // 1.5 units
    m.seed = 7;
    const Moments s = moments(applySensorModel(flat(512, 512, 50.0), m).values);
    EXPECT_NEAR(s.mean, 50.0, 6.0 * 1.5 / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(s.variance), 1.5, 6.0 * 1.5 / std::sqrt(2.0 * n));
    // Shot plus read noise add in variance: 50 / 4 + 1.5².
    m.shot_noise = true;
    const Moments t = moments(applySensorModel(flat(512, 512, 50.0), m).values);
    const double var = 50.0 / 4.0 + 2.25;
    EXPECT_NEAR(t.variance, var, 6.0 * var * std::sqrt(2.0 / n));
}

TEST(SensorModel, QuantisationLevelsAndClamping) {
    SensorModel m;
    m.bit_depth = 8;
    Image im = flat(6, 1, 0.0);
    im.values = {-3.0, 10.49, 10.5, 254.6, 255.4, 1e6};
    EXPECT_EQ(applySensorModel(im, m).values, (PixelValues{0, 10, 11, 255, 255, 255}));
    m.bit_depth = 12;
    im.values = {4094.4, 4094.5, 5000, 0.2, 0.5, 17.0};
    EXPECT_EQ(applySensorModel(im, m).values, (PixelValues{4094, 4095, 4095, 0, 1, 17}));
    // Gain to grey levels plus black level: D = 16 × 0.5 + 64.
    m.bit_depth = 16;
    m.dn_per_unit = 16.0;
    m.black_level = 64.0;
    im.values = {0.5, 4095.0, 0, 0, 0, 0};
    const auto out = applySensorModel(im, m).values;
    EXPECT_EQ(out[0], 72.0);
    EXPECT_EQ(out[1], 65535.0);  // 65584 clipped to the 16-bit maximum
    EXPECT_EQ(out[2], 64.0);
    // Quantised noisy output: the variance grows by the uniform quantiser's 1/12 (Sheppard).
    SensorModel q;
    q.electrons_per_unit = 1.0;
    q.read_noise_electrons = 3.0;
    q.bit_depth = 8;
    q.seed = 99;
    const Moments s = moments(applySensorModel(flat(512, 512, 100.3), q).values);
    const double var = 9.0 + 1.0 / 12.0;
    EXPECT_NEAR(s.mean, 100.3, 6.0 * std::sqrt(var / (512.0 * 512.0)));
    EXPECT_NEAR(s.variance, var, 6.0 * var * std::sqrt(2.0 / (512.0 * 512.0)));
}

TEST(SensorModel, FullWellSaturates) {
    SensorModel m;
    m.full_well_electrons = 1500.0;
    m.input_full_scale = 255.0;  // gain 1500 / 255 e- per grey level
    Image im = flat(4, 1, 0.0);
    im.values = {100.0, 255.0, 300.0, 1000.0};
    const auto out = applySensorModel(im, m).values;
    EXPECT_NEAR(out[0], 100.0, 1e-12);
    EXPECT_NEAR(out[1], 255.0, 1e-12);
    EXPECT_NEAR(out[2], 255.0, 1e-12);
    EXPECT_NEAR(out[3], 255.0, 1e-12);
    // With shot noise around the well, no pixel exceeds it.
    m.shot_noise = true;
    m.seed = 3;
    const auto noisy = applySensorModel(flat(128, 128, 250.0), m).values;
    double top = 0;
    int clipped = 0;
    for (double v : noisy) top = std::max(top, v), clipped += v > 255.0 - 1e-9;
    EXPECT_LE(top, 255.0 + 1e-9);
    EXPECT_GT(clipped, 1000);  // P(e >= well) ≈ 0.25 at 1470.6 ± 38 e-
}

TEST(SensorModel, PsfOfDeltaIsTheGaussian) {
    for (const double sigma : {1.5, 2.5}) {
        const int w = 81, h = 71, x0 = 40, y0 = 33;
        Image im = flat(w, h, 0.0);
        im.values[y0 * w + x0] = 1.0;
        SensorModel m;
        m.psf_sigma_px = sigma;
        const Image out = applySensorModel(im, m);
        double total = 0.0, worst = 0.0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const double r2 = (x - x0) * (x - x0) + (y - y0) * (y - y0);
                const double g = std::exp(-0.5 * r2 / (sigma * sigma)) / (2.0 * std::numbers::pi * sigma * sigma);
                total += out.at(y, x);
                // The delta sits more than the kernel radius ceil(8σ) from every edge, so no
                // reflected copy reaches any pixel: the whole image is interior.
                worst = std::max(worst, std::fabs(out.at(y, x) - g));
            }
        EXPECT_LT(worst, 1e-12) << sigma;
        EXPECT_NEAR(total, 1.0, 1e-12) << sigma;
    }
    // Next to the edge the reflection keeps the intensity (and a flat image flat).
    Image edge = flat(20, 10, 0.0);
    edge.values[3 * 20 + 0] = 5.0;
    SensorModel m;
    m.psf_sigma_px = 3.0;
    double total = 0.0;
    for (double v : applySensorModel(edge, m).values) total += v;
    EXPECT_NEAR(total, 5.0, 1e-12);
    for (double v : applySensorModel(flat(20, 10, 7.25), m).values) ASSERT_NEAR(v, 7.25, 1e-13);
}

TEST(SensorModel, SameSeedSameBitsOtherSeedDiffers) {
    SensorModel m;
    m.electrons_per_unit = 3.0;
    m.shot_noise = true;
    m.read_noise_electrons = 2.0;
    m.psf_sigma_px = 0.8;
    m.bit_depth = 10;
    m.seed = 12345;
    Image im = flat(64, 48, 0.0);
    for (std::size_t i = 0; i < im.values.size(); ++i) im.values[i] = 200.0 + 100.0 * std::sin(0.1 * i);
    const auto a = applySensorModel(im, m).values, b = applySensorModel(im, m).values;
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
    m.seed = 12346;
    const auto c = applySensorModel(im, m).values;
    int differ = 0;
    for (std::size_t i = 0; i < a.size(); ++i) differ += a[i] != c[i];
    EXPECT_GT(differ, static_cast<int>(a.size() / 2));
    EXPECT_NE(sensorSeed(1, 0, 0), sensorSeed(1, 0, 1));
    EXPECT_NE(sensorSeed(1, 0, 0), sensorSeed(1, 1, 0));
    EXPECT_EQ(sensorSeed(1, 4, 1), sensorSeed(1, 4, 1));
}

TEST(SensorModel, BadParametersAreInputErrors) {
    SensorModel m;
    m.psf_sigma_px = -1.0;
    expectInputError(m, "psf_sigma_px");
    m = {};
    m.psf_sigma_px = 1000.0;
    expectInputError(m, "psf_sigma_px");
    m = {};
    m.bit_depth = 7;
    expectInputError(m, "bit_depth");
    m.bit_depth = 17;
    expectInputError(m, "bit_depth");
    m = {};
    m.shot_noise = true;
    expectInputError(m, "need a gain");
    m = {};
    m.read_noise_electrons = 2.0;
    expectInputError(m, "need a gain");
    m = {};
    m.electrons_per_unit = std::nan("");
    expectInputError(m, "electrons_per_unit");
    m = {};
    m.electrons_per_unit = 2.0;
    m.input_full_scale = 255.0;
    m.full_well_electrons = 1e4;
    expectInputError(m, "not both");
    m = {};
    m.input_full_scale = 255.0;
    expectInputError(m, "input_full_scale needs full_well_electrons");
    m = {};
    m.dn_per_unit = 0.0;
    expectInputError(m, "dn_per_unit");
    m = {};
    m.black_level = -1.0;
    expectInputError(m, "black_level");
    Image bad = flat(4, 4, 1.0);
    bad.values.pop_back();
    expectInputError(SensorModel{}, "does not match", bad);
    bad = flat(4, 4, 1.0);
    bad.values[3] = INFINITY;
    expectInputError(SensorModel{}, "value 3 is not finite", bad);
}
