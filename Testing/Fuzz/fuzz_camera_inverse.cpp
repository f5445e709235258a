// libFuzzer harness (b): the inverse camera chain (eq. 15-18) with random intrinsics and
// distortion coefficients (Brown-Conrady and OpenCV's rational, thin-prism and tilted-sensor
// models), from realistic lenses to folding and extreme ones.
//
// Findings (abort): an exception other than InputError, a sanitizer report, a hang, and results
// that contradict the documented contract of Distortion::undistort / Camera::normalisedFromPixel:
//   - a valid result that is not finite, lies beyond the fold radius r*, or where det J <= 0;
//   - a valid result whose forward image (eq. 12, pixelFromNormalised) misses the pixel by more
//     than 1e-6 px (relative 1e-12 beyond coordinates of 1e6, where doubles cannot do better);
//   - for a purely radial lens (rational allowed; no tangential, prism or tilt terms), a point well
//     inside r* whose forward image the inverse refuses or maps elsewhere: inside r* the radial
//     map is one-to-one, so the root exists and is unique.
#include "fuzz_input.hpp"

#include <dicraster/camera.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace {

using namespace dicraster;
using fuzz::finding;
using fuzz::FuzzInput;

std::vector<double> decodeCoefficients(FuzzInput& in) {
    static constexpr int kLengths[] = {0, 4, 5, 5, 5, 5, 8, 12, 14};
    const int n = in.chance(3) ? in.intIn(0, 15) : kLengths[in.intIn(0, 8)];
    // Realistic lenses (|k1| < 0.5), strong fisheye-like ones, and anything at all.
    const double scale = std::array<double, 4>{0.5, 0.05, 5.0, 200.0}[in.intIn(0, 3)];
    std::vector<double> c(n, 0.0);
    const bool radial = in.chance(40);
    for (int i = 0; i < n; ++i) {
        if (i == 2 || i == 3) c[i] = radial ? 0.0 : in.value(-0.05, 0.05) * scale;
        else if (i < 5) c[i] = in.value(-scale, scale);
        else c[i] = in.chance(3) ? in.value(-1, 1) : 0.0;
    }
    return c;
}

// The largest term summed in the model at x_n: evaluating them rounds by a few ulps of it, which
// bounds how closely any x_n can reproduce x_d (absurd coefficients, say p1 = 1e9, make it large).
// The rational factor N / D rounds by ulps of (|N| terms + |N / D| |D| terms) / |D|. The tilt is
// a homography x_d = (v0, v1) / w: towards its horizon (w -> 0, so |x_d| -> inf) the rounding of w
// and of x'' grows like |x_d|^2 (|w| >= sigma_min(M) |(x'', 1)| / (1 + |x_d|), and the condition of
// M is about 1 / cos^2 of the tilt), so tilted lenses get (1 + |x_d|)^2 / cos^3 on top.
double termMagnitude(const Distortion& d, const Vec2& n) {
    const double u = n.squaredNorm(), r = std::sqrt(u);
    const auto a = [&](int i) { return std::abs(d.coefficient(i)); };
    const double nAbs = 1.0 + a(0) * u + a(1) * u * u + a(4) * u * u * u;
    const double dAbs = 1.0 + a(5) * u + a(6) * u * u + a(7) * u * u * u;
    const double N = 1.0 + d.k1() * u + d.k2() * u * u + d.k3() * u * u * u;
    const double D = 1.0 + d.k4() * u + d.k5() * u * u + d.k6() * u * u * u;
    const double untilted = r * (nAbs + std::abs(N / D) * dAbs) / std::abs(D) + 3.0 * (a(2) + a(3)) * u +
                            (a(8) + a(10)) * u + (a(9) + a(11)) * u * u;
    if (d.tauX() == 0.0 && d.tauY() == 0.0) return untilted;
    const double c = std::cos(d.tauX()) * std::cos(d.tauY());
    const double far = 1.0 + d.distort(n).norm();
    return (untilted + 1.0) * far * far / (c * c * c);
}

// 1e-6 px, plus the rounding of eq. 9-10 in pixels, plus 1e-12 relative beyond coordinates of 1e6
// (the rounding of eq. 11 itself).
double pixelTolerance(const Camera& camera, const Vec2& pixel, const Vec2& normalised) {
    const Intrinsics& k = camera.intrinsics();
    const double scale = std::max({std::abs(pixel.x()), std::abs(pixel.y()), std::abs(k.cx), std::abs(k.cy),
                                   k.fx, k.fy, std::abs(k.skew)});
    constexpr double kEps = std::numeric_limits<double>::epsilon();
    const double focal = std::max(k.fx, k.fy) + std::abs(k.skew);
    return 1e-6 * std::max(1.0, scale * 1e-6) + 64.0 * kEps * focal * termMagnitude(camera.distortion(), normalised);
}

void checkPixel(const Camera& camera, const Vec2& pixel) {
    const InverseResult r = camera.normalisedFromPixel(pixel);
    if (!r.valid) return;
    if (!r.normalised.allFinite()) finding("valid inverse is not finite", r.normalised.x(), r.normalised.y());
    const Distortion& d = camera.distortion();
    if (!d.isIdentity()) {
        if (!(r.normalised.norm() < d.foldRadius()))
            finding("valid inverse beyond the fold radius", r.normalised.norm(), d.foldRadius());
        double J[4];
        d.distort(r.normalised, J);
        if (!(J[0] * J[3] - J[1] * J[2] > 0.0)) finding("valid inverse where det J <= 0", J[0] * J[3] - J[1] * J[2]);
    }
    // Near DBL_MAX, fx * ((u - cx) / fx) + cx itself overflows: nothing left to compare.
    if (!(pixel.norm() < 1e150)) return;
    const Vec2 back = camera.pixelFromNormalised(r.normalised);
    if (std::getenv("DICRASTER_FUZZ_DUMP"))
        std::fprintf(stderr, "pixel (%.17g, %.17g) -> x_n (%.17g, %.17g) -> pixel (%.17g, %.17g)\n", pixel.x(),
                     pixel.y(), r.normalised.x(), r.normalised.y(), back.x(), back.y());
    const double error = (back - pixel).norm();
    if (!(error <= pixelTolerance(camera, pixel, r.normalised)))
        finding("pixelFromNormalised(normalisedFromPixel(p)) misses p (px)", error, pixel.norm());
}

// A radial lens is one-to-one inside r* (its radial derivative is positive there), so every point
// inside it is the unique preimage of its image: the inverse must find it.
void checkRadialRoundTrip(const Camera& camera, const Vec2& normalised) {
    const Distortion& d = camera.distortion();
    if (d.isIdentity()) return;
    for (int i : {2, 3, 8, 9, 10, 11, 12, 13})
        if (d.coefficient(i) != 0.0) return;
    const double r = normalised.norm(), rStar = d.foldRadius();
    // d rho / dr along the ray: for a radial map, the Jacobian's radial-radial component.
    double J[4];
    d.distort(normalised, J);
    const Vec2 e = r > 0.0 ? Vec2(normalised / r) : Vec2(1.0, 0.0);
    const double slope = e.x() * (J[0] * e.x() + J[1] * e.y()) + e.y() * (J[2] * e.x() + J[3] * e.y());
    // Away from the fold (slope near 0 makes the root ill-conditioned) and from overflow.
    if (!(r < 0.9 * rStar) || !(slope > 1e-3) || !(r < 1e3)) return;
    // A fold closer to the axis than a thousandth of a pixel (k2 = -1e72 puts it at 1e-19) is
    // below the pixel's rounding: the pixel no longer tells which side of the fold it came from.
    if (!(rStar * std::min(camera.intrinsics().fx, camera.intrinsics().fy) > 1e-3)) return;
    // Only where the renderer inverts: sensor points (and tile bounds just beyond the sensor).
    const Vec2 pixel = camera.pixelFromNormalised(normalised);
    const double w = camera.width(), h = camera.height();
    if (!pixel.allFinite() || !(pixel.x() > -w && pixel.x() < 2 * w && pixel.y() > -h && pixel.y() < 2 * h))
        return;
    const InverseResult inv = camera.normalisedFromPixel(pixel);
    if (std::getenv("DICRASTER_FUZZ_DUMP"))
        std::fprintf(stderr, "x_n (%.17g, %.17g) -> pixel (%.17g, %.17g) -> valid %d x_n (%.17g, %.17g)\n",
                     normalised.x(), normalised.y(), pixel.x(), pixel.y(), inv.valid, inv.normalised.x(),
                     inv.normalised.y());
    if (!inv.valid) finding("radial lens: inverse refuses a point inside the fold radius", r, rStar);
    // The forward map's condition number bounds how well x_n is determined by the pixel.
    const double tolerance = 1e-6 * std::max(1.0, r) / std::min(1.0, slope) +
                             pixelTolerance(camera, pixel, normalised) / std::min(camera.intrinsics().fx, camera.intrinsics().fy) / slope;
    if (!((inv.normalised - normalised).norm() <= tolerance))
        finding("radial lens: inverse returns another point than the preimage",
                (inv.normalised - normalised).norm(), r);
}

// Validation refuses non-finite and non-positive values; finite but absurd intrinsics (fx = 1e-300,
// cx = 1e294) are accepted (README.md, open remark 3) and make eq. 15 / eq. 11 cancel
// catastrophically, which says nothing about the inverse: those become ordinary values here.
double sane(double v, double lo, double hi, double replacement) {
    return std::isfinite(v) && v != 0.0 && (v < lo || v > hi) ? replacement : v;
}

void run(FuzzInput& in) {
    const int w = in.intIn(1, 4096), h = in.intIn(1, 4096);
    Intrinsics k;
    k.fx = sane(in.value(10, 20000), -1e300, 1e7, 1000.0);
    if (k.fx > 0.0 && k.fx < 1.0) k.fx = 1000.0;
    k.fy = in.chance(60) ? k.fx : sane(in.value(10, 20000), -1e300, 1e7, 1000.0);
    if (k.fy > 0.0 && k.fy < 1.0) k.fy = 1000.0;
    k.cx = sane(in.value(0, w), -1e6, 1e6, w / 2.0);
    k.cy = sane(in.value(0, h), -1e6, 1e6, h / 2.0);
    k.skew = in.chance(20) ? sane(in.value(-5, 5), -1e3, 1e3, 1.0) : 0.0;
    const Camera camera(w, h, k, Pose{}, Distortion(decodeCoefficients(in)));  // may throw InputError
    if (std::getenv("DICRASTER_FUZZ_DUMP")) {  // to turn a finding into a precise report
        std::fprintf(stderr, "camera %dx%d fx %.17g fy %.17g cx %.17g cy %.17g skew %.17g distortion", w, h,
                     k.fx, k.fy, k.cx, k.cy, k.skew);
        for (double c : camera.distortion().coefficients()) std::fprintf(stderr, " %.17g", c);
        std::fprintf(stderr, " fold radius %.17g\n", camera.distortion().foldRadius());
    }

    for (int i = 0; i < 16 && !in.exhausted(); ++i) {
        switch (in.intIn(0, 2)) {
            case 0: checkPixel(camera, Vec2(in.value(-0.5, w - 0.5), in.value(-0.5, h - 0.5))); break;
            case 1: checkPixel(camera, Vec2(in.value(-3.0 * w, 4.0 * w), in.value(-3.0 * h, 4.0 * h))); break;
            default: {
                // The sensor's extent in normalised units, so that most points land on it.
                const auto& K = camera.intrinsics();
                const double extent = 2.0 * std::max(w, h) / std::min(K.fx, K.fy);
                const double limit = std::min({camera.distortion().foldRadius(), extent, 10.0});
                checkRadialRoundTrip(camera, Vec2(in.value(-limit, limit), in.value(-limit, limit)));
            }
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    FuzzInput in(data, size);
    try {
        run(in);
    } catch (const InputError&) {
    } catch (const std::exception& e) {
        finding(e.what());
    }
    return 0;
}
