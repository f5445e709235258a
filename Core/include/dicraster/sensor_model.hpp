// An optional camera sensor stage applied to a rendered Image after the resolve (eq. 4): optics
// blur, photo-electron conversion with shot noise, the well's saturation, read noise, black level
// and the ADC's quantisation. Every stage is off unless asked for, so the default model returns
// the image bit for bit.
//
// The chain, per pixel and channel, in this order:
//   1. PSF (psf_sigma_px > 0): a separable, normalised Gaussian g(k) ∝ exp(−k² / (2σ²)), |k| <=
//      ceil(8σ), on the ideal image. Edges: half-sample symmetric reflection (… c b a | a b c …),
//      which keeps a flat image flat and conserves the image's total intensity exactly.
//   2. Electrons (gain g = electrons_per_unit, or full_well_electrons / input_full_scale):
//      e = g max(I, 0); Poisson shot noise e ~ Poisson(e) (shot_noise); the well saturates,
//      e = min(e, full_well_electrons) (when > 0); Gaussian read noise e += N(0, read_noise²)
//      (read_noise_electrons > 0); back to image units I = e / g.
//   3. Output: D = dn_per_unit I + black_level.
//   4. Quantisation (bit_depth 8 … 16): D = clamp(floor(D + 1/2), 0, 2^bit_depth − 1).
// With no gain, shot noise, read noise and a full well are refused (they need electrons).
//
// Randomness: one std::mt19937_64 seeded with `seed`, drawn pixel by pixel in memory order
// (row-major, channels interleaved), a Poisson then a normal draw as enabled. The same seed and
// image give the same bits with the same standard library (libstdc++'s distributions); for a
// sequence, give each frame and camera its own seed (e.g. sensorSeed).
#pragma once

#include <dicraster/render.hpp>

#include <cstdint>
#include <vector>

namespace dicraster {

struct SensorModel {
    double psf_sigma_px = 0.0;         // Gaussian point spread in pixels; 0 = off
    double electrons_per_unit = 0.0;   // gain: photo-electrons per unit of the rendered value
    double input_full_scale = 0.0;     // or: the rendered value that fills the well (with full well)
    double full_well_electrons = 0.0;  // well capacity; 0 = unlimited
    bool shot_noise = false;           // Poisson photon noise
    double read_noise_electrons = 0.0; // Gaussian read noise, standard deviation in electrons
    double dn_per_unit = 1.0;          // output grey levels per rendered unit
    double black_level = 0.0;          // offset added to the output, grey levels
    int bit_depth = 0;                 // 0 = no quantisation, else 8 … 16
    std::uint64_t seed = 0;
};

// Throws InputError, naming the parameter, for a negative or non-finite parameter, a bit depth
// other than 0 or 8 … 16, a PSF sigma above 100 px, both or neither gain forms when electrons are
// needed, a non-positive dn_per_unit, or an image whose values do not match its size or that holds
// a non-finite value. Truth arrays are copied unchanged.
Image applySensorModel(const Image& ideal, const SensorModel& model);

// The PSF stage alone (stage 1): exposed for tests and for callers that add their own noise.
PixelValues gaussianBlur(const PixelValues& values, int width, int height, int channels,
                         double sigma_px);

// A per-frame, per-camera seed derived from a base seed (SplitMix64 mixing), so a sequence's
// images get independent noise yet stay reproducible.
std::uint64_t sensorSeed(std::uint64_t base, int frame, int camera);

}  // namespace dicraster
