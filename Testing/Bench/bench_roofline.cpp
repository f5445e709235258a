// --benchmark roofline: this core's double-precision FMA peak (scalar, AVX2, AVX-512) and memory
// bandwidth (STREAM-style triad, DRAM- and L2-sized), then, per kernel, a model of its flops and
// bytes per sample and how close Benchmark 1's measured rates come to the roofline bound
// min(peak, intensity x bandwidth). The flop counts are hand counts of the operations in the
// method (eq. 22-23 for tri3, eq. 26-27 per Newton evaluation, the 4 x 4 Catmull-Rom stencil),
// mul/add = 1 flop, FMA = 2; Newton evaluations per sample are measured with the public
// solveProjectedResidual from the centroid seed (the paper's), so they are the work of the
// paper's algorithm, not necessarily of ours if it seeds better.
#include "bench_common.hpp"

#include <dicraster/inverse_map.hpp>

#include <immintrin.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace dicraster::bench {
int benchmarkRaster(const Options& o);

namespace {

constexpr int kChains = 12;  // independent accumulators: >= FMA latency x ports, and fit AVX2's 16 registers

template <class F>
double bestSeconds(int repeats, F&& f) {
    double best = 1e300;
    for (int r = 0; r < repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        f();
        best = std::min(best, seconds(t0));
    }
    return best;
}

__attribute__((target("fma"))) double fmaScalar(long n) {
    double acc[kChains];
    for (int i = 0; i < kChains; ++i) acc[i] = 1.0 + 1e-3 * i;
    const double a = 0.999999, b = 1e-7;
    for (long k = 0; k < n; ++k)
    {
        for (int i = 0; i < kChains; ++i) acc[i] = __builtin_fma(acc[i], a, b);
        asm volatile("" : "+x"(acc[0]), "+x"(acc[1]));  // no vectorising the chains together
    }
    double s = 0;
    for (double v : acc) s += v;
    return s;
}

__attribute__((target("avx2,fma"))) double fmaAvx2(long n) {
    __m256d acc[kChains];
    for (int i = 0; i < kChains; ++i) acc[i] = _mm256_set1_pd(1.0 + 1e-3 * i);
    const __m256d a = _mm256_set1_pd(0.999999), b = _mm256_set1_pd(1e-7);
    for (long k = 0; k < n; ++k)
    {
        for (int i = 0; i < kChains; ++i) acc[i] = _mm256_fmadd_pd(acc[i], a, b);
        asm volatile("" : "+x"(acc[0]));
    }
    __m256d s = acc[0];
    for (int i = 1; i < kChains; ++i) s = _mm256_add_pd(s, acc[i]);
    double out[4];
    _mm256_storeu_pd(out, s);
    return out[0] + out[1] + out[2] + out[3];
}

__attribute__((target("avx512f"))) double fmaAvx512(long n) {
    __m512d acc[kChains];
    for (int i = 0; i < kChains; ++i) acc[i] = _mm512_set1_pd(1.0 + 1e-3 * i);
    const __m512d a = _mm512_set1_pd(0.999999), b = _mm512_set1_pd(1e-7);
    for (long k = 0; k < n; ++k)
    {
        for (int i = 0; i < kChains; ++i) acc[i] = _mm512_fmadd_pd(acc[i], a, b);
        asm volatile("" : "+v"(acc[0]));
    }
    __m512d s = acc[0];
    for (int i = 1; i < kChains; ++i) s = _mm512_add_pd(s, acc[i]);
    double out[8];
    _mm512_storeu_pd(out, s);
    return out[0] + out[1] + out[2] + out[3] + out[4] + out[5] + out[6] + out[7];
}

// Triad a = b + s c, 24 bytes per element moved (STREAM's count, write-allocate not counted).
double triadGBs(std::size_t n, int repeats) {
    std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
    const double s = 0.5;
    volatile double sink = 0;
    const int inner = std::max<int>(1, static_cast<int>((1u << 24) / n));
    const double t = bestSeconds(repeats, [&] {
        for (int r = 0; r < inner; ++r) {
            for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + s * c[i];
            sink = sink + a[r % n];
        }
    });
    return 24.0 * n * inner / t / 1e9;
}

struct NewtonModel {
    int shape_and_derivatives, shape_only;  // flops
};
NewtonModel newtonModel(ElementType t) {
    switch (t) {
        case ElementType::Tri6: return {35, 17};
        case ElementType::Quad4: return {20, 12};
        case ElementType::Quad8: return {72, 32};
        case ElementType::Quad9: return {45, 27};
        default: return {0, 0};
    }
}

// Mean Newton evaluations (iterations + the final one) per sample over a grid covering the
// full-sensor element of Benchmark 1: a flat element facing the camera at z = 1.
template <ElementType T>
double meanEvaluations() {
    constexpr int n = ElementTraits<T>::kNodes;
    ClipNodes<T> nodes;
    const double hx = kSensorWidth / 2.0 / kFocalPx, hy = kSensorHeight / 2.0 / kFocalPx;
    // Node positions of the parent nodes mapped affinely onto the sensor's footprint.
    const double tri_xi[6] = {0, 1, 0, 0.5, 0.5, 0}, tri_eta[6] = {0, 0, 1, 0, 0.5, 0.5};
    const double q_xi[9] = {-1, 1, 1, -1, 0, 1, 0, -1, 0}, q_eta[9] = {-1, -1, 1, 1, -1, 0, 1, 0, 0};
    for (int i = 0; i < n; ++i) {
        double u, v;
        if constexpr (ElementTraits<T>::kTriangle) u = tri_xi[i], v = tri_eta[i];
        else u = 0.5 * (q_xi[i] + 1), v = 0.5 * (q_eta[i] + 1);
        nodes.X[i] = -hx + 2 * hx * u;
        nodes.Y[i] = -hy + 2 * hy * v;
        nodes.W[i] = 1.0;
    }
    NewtonSettings s;
    s.focal = kFocalPx;
    const auto seed = ElementTraits<T>::kCentroid;
    long evals = 0, count = 0;
    for (int j = 0; j < 40; ++j)
        for (int i = 0; i < 64; ++i) {
            double xn = -hx + 2 * hx * (i + 0.5) / 64, yn = -hy + 2 * hy * (j + 0.5) / 40;
            if constexpr (ElementTraits<T>::kTriangle)
                if ((xn + hx) / (2 * hx) + (yn + hy) / (2 * hy) > 1.0) continue;
            const auto r = solveProjectedResidual<T>(nodes, xn, yn, seed[0], seed[1], s);
            if (!r.converged) continue;
            evals += r.iterations + 1;
            ++count;
        }
    return count ? static_cast<double>(evals) / count : 0.0;
}

double lookupMpx(const std::string& elem, const std::string& shader) {
    for (const Row& r : recorded())
        if (r.benchmark == "1" && r.element == elem && r.shader == shader) return r.mpx;
    return 0.0;
}

// A quadratic element's own kernel runs in Benchmark 1's off-midpoint variant ("~"): prefer it.
std::string kernelRow(ElementType t) {
    const std::string elem(elementName(t));
    return lookupMpx(elem + "~", "nodal interp.") > 0 ? elem + "~" : elem;
}

}  // namespace

int benchmarkRoofline(const Options& o) {
    std::printf("\nRoofline: one core of %s (%d logical cores)\n", cpuModel().c_str(), coreCount());
    // Many short bursts, best of them: on a shared, loaded machine the best burst is the one
    // that ran without being preempted, which is what a peak is.
    const long n = 1L << 19;
    const int bursts = 60;
    struct Peak {
        const char* name;
        int lanes;
        double gflops;
    };
    std::vector<Peak> peaks;
    volatile double keep = 0;
    auto gflops = [&](int lanes, double (*f)(long)) {
        return 2.0 * lanes * kChains * n / bestSeconds(bursts, [&] { keep = keep + f(n); }) / 1e9;
    };
    peaks.push_back({"scalar FMA", 1, gflops(1, fmaScalar)});
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
        peaks.push_back({"AVX2 FMA", 4, gflops(4, fmaAvx2)});
    if (__builtin_cpu_supports("avx512f")) peaks.push_back({"AVX-512 FMA", 8, gflops(8, fmaAvx512)});
    const double dram = triadGBs(std::size_t(1) << 24, 10), l2 = triadGBs(std::size_t(1) << 14, bursts);
    std::printf("%-14s %12s\n", "peak", "GFLOP/s (f64, best of many bursts)");
    for (const auto& p : peaks) {
        std::printf("%-14s %12.2f\n", p.name, p.gflops);
        record({.benchmark = "roofline", .element = "", .shader = "", .config = p.name, .timed = "microbenchmark",
                .mpx = 0, .error_name = "", .error = 0, .extra = {{"gflops", p.gflops}}});
    }
    std::printf("%-14s %12.2f GB/s (triad, 3 x 128 MiB)\n%-14s %12.2f GB/s (triad, 3 x 128 KiB)\n", "DRAM", dram,
                "L2", l2);
    record({.benchmark = "roofline", .config = "triad DRAM", .timed = "microbenchmark", .extra = {{"gb_per_s", dram}}});
    record({.benchmark = "roofline", .config = "triad L2", .timed = "microbenchmark", .extra = {{"gb_per_s", l2}}});
    // The peak of the instruction set the kernels dispatch to (--target): AVX-512's for AVX3, AVX2's
    // for AVX2; SSE4 has no FMA, and its two-lane multiply and add reach about the scalar FMA rate.
    const std::string target = activeSimdTarget();
    const char* roof = target.rfind("AVX3", 0) == 0 ? "AVX-512 FMA" : target == "AVX2" ? "AVX2 FMA" : "scalar FMA";
    if (!o.simd) roof = "scalar FMA";
    const auto chosen = std::find_if(peaks.begin(), peaks.end(), [&](const Peak& p) { return !std::strcmp(p.name, roof); });
    const Peak& roof_peak = chosen != peaks.end() ? *chosen : peaks.back();
    const double peak = roof_peak.gflops;

    bool have_b1 = false;
    for (const Row& r : recorded()) have_b1 |= r.benchmark == "1";
    if (!have_b1) {
        std::printf("(Benchmark 1 gives the measured rates: running it)\n");
        benchmarkRaster(o);
    }
    // DRAM bytes per sample at SS = 1: the f64 image written once (8 B), with streaming stores
    // (no write-allocate read; resolve_single.cpp); the tile scratch (depth, parent coordinate,
    // winner) and the texture window (uv in 0.4-0.6 magnifies ~200 texels over 1600 pixels) stay
    // in L1/L2.
    const double dram_bytes = 8.0;
    std::printf("\nKernel model per sample and Benchmark 1's measured rate (raster loop, 1 thread) [%s]\n",
                machineTag(true).c_str());
    std::printf("%-34s %6s %7s %8s %11s %12s %13s %6s %9s\n", "kernel", "flops", "DRAM B", "cache B", "meas MPx/s",
                "meas GFLOP/s", "bound GFLOP/s", "limit", "of bound");
    auto line = [&](const std::string& name, double flops, double cache_bytes, double mpx, double bound_bytes,
                    double bound_bw) {
        const double achieved = mpx * flops / 1e3;
        const double memory_bound = flops / bound_bytes * bound_bw;
        const double bound = std::min(peak, memory_bound);
        std::printf("%-34s %6.0f %7.0f %8.0f %11.2f %12.2f %13.2f %6s %8.1f%%\n", name.c_str(), flops, dram_bytes,
                    cache_bytes, mpx, achieved, bound, memory_bound < peak ? "DRAM" : "FMA", 100.0 * achieved / bound);
        record({.benchmark = "roofline", .element = name, .config = "kernel model", .timed = "raster", .mpx = mpx,
                .error_name = "fraction of roofline bound", .error = achieved / bound,
                .extra = {{"flops_per_sample", flops}, {"dram_bytes_per_sample", dram_bytes},
                          {"cache_bytes_per_sample", cache_bytes}, {"gflops", achieved}, {"bound_gflops", bound}}});
    };
    // tri3 (eq. 22-23): 3 affine barycentrics (2 FMA each), hyperbolic 1/W interpolation (3 mul,
    // 2 add, 1 div), xi, eta (2 mul); scratch writes depth, xi, eta, winner (28 B); nodal shade
    // 3 FMA + resolve add.
    const double tri3_flops = 12 + 8 + 2 + 8;
    line("tri3 edge function + nodal", tri3_flops, 28 + 24, lookupMpx("tri3", "nodal interp."), dram_bytes, dram);
    // quad4 (Benchmark 1's is a rectangle: the parallelogram homography): h, f, g affine (4 flops
    // each), the bound product, 1 div, xi and eta (2 mul); bilinear nodal shade: 4 shape
    // functions (8) and 4 FMA; scratch as tri3.
    const double parallelogram_flops = 12 + 1 + 1 + 2 + 8 + 8;
    line("quad4 parallelogram homography + nodal", parallelogram_flops, 28 + 32, lookupMpx("quad4", "nodal interp."),
         dram_bytes, dram);
    // Quadratic elements off the midpoint ("~") have no exact shortcut: Newton.
    std::vector<std::pair<ElementType, double>> evals = {
        {ElementType::Tri6, meanEvaluations<ElementType::Tri6>()},
        {ElementType::Quad8, meanEvaluations<ElementType::Quad8>()},
        {ElementType::Quad9, meanEvaluations<ElementType::Quad9>()}};
    // Catmull-Rom direct, the part beyond nodal shading: 2 floors/fracs, 8 Horner cubics (3 FMA,
    // |x|, a select), the separable 4 x 4 stencil (16 + 4 FMA); 16 texels of 8 B from cache.
    const double cr_flops = 4 + 8 * 8 + 40;
    for (const auto& [type, e] : evals) {
        const int nn = nodeCount(type);
        const NewtonModel m = newtonModel(type);
        // eq. 26 setup a_i, b_i (2n FMA); per evaluation: N and dN, 7 sums of n (FMA), det, the
        // residual test, the 2 x 2 solve and the damped update (~21); nodal shade N + n FMA.
        const double flops = 4.0 * nn + e * (m.shape_and_derivatives + 14.0 * nn + 21) + m.shape_only + 2.0 * nn;
        const std::string elem = kernelRow(type);
        char name[64];
        std::snprintf(name, sizeof name, "%s Newton (%.2f evals) + nodal", elem.c_str(), e);
        line(name, flops, 28 + 8.0 * nn, lookupMpx(elem, "nodal interp."), dram_bytes, dram);
    }
    // The texture kernel alone: its cost is the time Catmull-Rom direct adds over nodal shading.
    for (ElementType type : kAllElements) {
        const std::string elem = kernelRow(type);
        const double nodal = lookupMpx(elem, "nodal interp."), tex = lookupMpx(elem, "Catmull-Rom direct");
        if (nodal <= 0 || tex <= 0) continue;
        const double extra_us = 1.0 / tex - 1.0 / nodal;  // microseconds per sample
        if (extra_us <= 0) continue;
        const double achieved = cr_flops / extra_us / 1e3;
        const double bound = std::min(peak, cr_flops / 128.0 * l2);
        std::printf("%-34s %6.0f %7s %8.0f %11.2f %12.2f %13.2f %6s %8.1f%%\n",
                    ("Catmull-Rom direct (" + elem + ")").c_str(), cr_flops, "0", 128.0, 1.0 / extra_us, achieved,
                    bound, cr_flops / 128.0 * l2 < peak ? "L2" : "FMA", 100.0 * achieved / bound);
        record({.benchmark = "roofline", .element = "Catmull-Rom direct (" + elem + ")", .config = "kernel model",
                .timed = "raster (texture minus nodal)", .mpx = 1.0 / extra_us,
                .error_name = "fraction of roofline bound", .error = achieved / bound,
                .extra = {{"flops_per_sample", cr_flops}, {"cache_bytes_per_sample", 128.0}, {"gflops", achieved},
                          {"bound_gflops", bound}}});
    }
    std::printf("bound = min(%s peak %.1f GFLOP/s, flops/byte x bandwidth): DRAM %.1f GB/s for the kernels "
                "(8 B/sample: the f64 image, streamed), L2 %.1f GB/s for the texture stencil (128 B/sample). Ridge point: %.1f "
                "flop/B (DRAM), %.1f flop/B (L2); limit names the roof that binds.\n",
                roof_peak.name, peak, dram, l2, peak / dram, peak / l2);
    return 0;
}

}  // namespace dicraster::bench
