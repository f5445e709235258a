// Benchmark 4 of the paper (sec. 5.5): thread scaling on a representative DIC UQ job. A stereo
// pair of 2464 x 2056 cameras (3.45 um pixels, 50 mm lens, 500 mm standoff, 20 deg stereo angle)
// at SS = 2 over a speckled quad8 plate with a hole (70 x 42 mm, 12 mm hole, 3240 curved elements,
// Catmull-Rom direct) under a linear load history, every frame through both cameras with renderFrames (the frame-camera job
// space), (a) kept in memory as f64 images, (b) written to disk as 8-bit images by cv::imwrite in
// renderFrames' sink, which overlaps the rendering of later jobs. End-to-end seconds, MPx/s of
// output pixels, speedup against one thread, an Amdahl fit with >= 3 thread counts. The error
// column: images that differ from the 1-thread run (bit-exact comparison of every f64 image in
// memory mode, of every decoded file in disk mode) and the largest difference seen.
#include "bench_common.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

namespace dicraster::bench {
namespace fs = std::filesystem;
namespace {

constexpr int kW = 2464, kH = 2056;
constexpr double kPlateW = 70.0, kPlateH = 42.0;  // mm
constexpr double kStandoff = 500.0, kStereoDeg = 20.0;
constexpr double kMaxStrain = 5e-3, kPoisson = 0.3;
constexpr double kHoleRadius = 6.0;                     // mm
constexpr int kAlongW = 56, kAlongH = 34, kRadial = 18;  // elements per patch: 3240 in all

Camera dicCamera(double angle_deg) {
    const double a = angle_deg * M_PI / 180.0;
    const Vec3 eye(kStandoff * std::sin(a), 0.0, kStandoff * std::cos(a));
    const double f = 50.0 / 3.45e-3;
    return Camera(kW, kH, Intrinsics{f, f, (kW - 1) / 2.0, (kH - 1) / 2.0, 0.0},
                  Camera::lookAt(eye, Vec3::Zero(), Vec3(0, 1, 0)));
}

// The plate in z = 0 facing +z (both cameras), with a central hole as the paper's plate: four
// transfinite patches, each blending one outer edge (t = 0) with the facing arc of the hole (t = 1),
// so the elements are curved and the quad8 Newton path runs (a plate of straight quad8 would be
// rendered by the quad4 kernel). Nodes counter-clockwise about +z; patch seams share positions
// bit for bit. uv is a planar projection at one texel per 34 um (about a pixel at this
// magnification): speckles ~5 px across. Frame k: uniaxial tension along y with the bottom edge
// held, strain rising linearly to kMaxStrain.
Mesh dicPlate(int frames, const std::shared_ptr<Texture>& tex) {
    Mesh m = holePlate(ElementType::Quad8, kPlateW, kPlateH, kHoleRadius, kAlongW, kAlongH, kRadial);
    TextureShader shader;
    shader.texture = tex;
    shader.kernel = TextureKernel::CatmullRom;
    shader.evaluation = KernelEvaluation::Direct;
    const auto n = static_cast<std::size_t>(m.nodeCount());
    for (std::size_t i = 0; i < n; ++i) {
        shader.uv.push_back((m.points[3 * i] + kPlateW / 2) / kPlateW);
        shader.uv.push_back((m.points[3 * i + 1] + kPlateH / 2) / kPlateW);
    }
    m.shader = shader;
    m.displacements.resize(frames);
    for (int k = 0; k < frames; ++k) {
        const double eps = frames > 1 ? kMaxStrain * k / (frames - 1) : 0.0;
        auto& d = m.displacements[k];
        d.resize(3 * n);
        for (std::size_t i = 0; i < n; ++i) {
            const double x = m.points[3 * i], y = m.points[3 * i + 1];
            d[3 * i] = -kPoisson * eps * x;
            d[3 * i + 1] = eps * (y + kPlateH / 2);
            d[3 * i + 2] = 0.0;
        }
    }
    return m;
}

// FNV-1a over 64-bit words: equality of every bit of an image, cheaply.
std::uint64_t digest(const void* data, std::size_t bytes) {
    std::uint64_t h = 1469598103934665603ull;
    const auto* p = static_cast<const unsigned char*>(data);
    std::size_t i = 0;
    for (; i + 8 <= bytes; i += 8) {
        std::uint64_t w;
        std::memcpy(&w, p + i, 8);
        h = (h ^ w) * 1099511628211ull;
    }
    for (; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}

// The README's grey-level rule for an 8-bit texture: [0, 255] -> [0, 255], clamped, half up.
cv::Mat toGrey8(const Image& im) {
    cv::Mat m(im.height, im.width, CV_8U);
    for (int r = 0; r < im.height; ++r) {
        auto* row = m.ptr<std::uint8_t>(r);
        const double* v = im.values.data() + static_cast<std::size_t>(r) * im.width;
        for (int c = 0; c < im.width; ++c) row[c] = static_cast<std::uint8_t>(std::clamp(std::floor(v[c] + 0.5), 0.0, 255.0));
    }
    return m;
}

double memAvailableBytes() {
    std::ifstream in("/proc/meminfo");
    std::string key;
    double kb = 0;
    while (in >> key >> kb) {
        if (key == "MemAvailable:") return kb * 1024.0;
        in.ignore(256, '\n');
    }
    return 0;
}

std::string fileName(int frame, int cam, const std::string& ext) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "cam%d_frame%04d.%s", cam, frame, ext.c_str());
    return buf;
}

struct Result {
    std::string mode;
    int threads = 0;
    Stats seconds;
    int differing = 0;
    double max_diff = 0;
    double machine = 0;  // seconds of the fixed spin work on `threads` threads, just before
};

// What the machine gives right now: a fixed amount of independent scalar work split over n
// threads. On a shared machine its speedup, not n, is the ceiling for the benchmark's.
double spinSeconds(int n) {
    const long total = 600000000L;
    std::vector<std::thread> pool;
    std::vector<double> out(n);
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i)
        pool.emplace_back([&, i] {
            double a = 1.0 + i;
            for (long k = 0; k < total / n; ++k) a = a * 1.0000001 + 1e-9;
            out[i] = a;
        });
    for (auto& t : pool) t.join();
    volatile double keep = out[0];
    (void)keep;
    return seconds(t0);
}

}  // namespace

int benchmarkDic(const Options& o) {
    const int frames = std::max(1, o.frames), cams = 2;
    const std::vector<Camera> cameras{dicCamera(0.0), dicCamera(kStereoDeg)};
    const auto tex = speckle(2048, 4);
    const Scene scene{{dicPlate(frames, tex)}};
    const double mpx = static_cast<double>(frames) * cams * kW * kH / 1e6;
    const int images = frames * cams;
    std::printf("\nBenchmark 4: DIC UQ thread scaling, stereo %dx%d (3.45 um, 50 mm, %g mm, %g deg), SS=2, quad8 plate "
                "with a hole, %lld elements, Catmull-Rom direct, %d frames x %d cameras = %.0f MPx, %d run(s) each [%s]\n",
                kW, kH, kStandoff, kStereoDeg, static_cast<long long>(scene.meshes[0].elementCount()), frames, cams, mpx,
                o.dic_runs, machineTag(o.simd).c_str());

    std::vector<Result> results;
    for (const std::string mode : {"memory", "disk"}) {
        const double need = static_cast<double>(images) * kW * kH * sizeof(double);
        if (mode == "memory" && need > 0.6 * memAvailableBytes()) {
            std::printf("  memory mode skipped: %d f64 images need %.2f GB, more than 60%% of the %.2f GB available "
                        "(use fewer --frames)\n", images, need / 1e9, memAvailableBytes() / 1e9);
            continue;
        }
        const fs::path dir = fs::path(o.out_dir) / "dic";
        std::vector<std::uint64_t> reference_digest;  // 1-thread run: every image
        std::vector<Image> reference_images;          // 1-thread run: frames 0 and last, each camera
        auto kept_index = [&](int f) { return f == 0 ? 0 : f == frames - 1 ? 1 : -1; };
        for (int threads : o.threads_list) {
            RenderOptions opt = benchOptions(o);
            opt.threads = threads;
            opt.subsampling = 2;
            char sub[32];
            std::snprintf(sub, sizeof sub, "t%d", threads);
            const fs::path out = dir / sub;
            std::vector<double> times;
            std::vector<RenderResult> kept;
            const double machine = spinSeconds(threads);
            for (int run = 0; run < std::max(1, o.dic_runs); ++run) {
                kept.clear();
                if (mode == "memory") {
                    kept.resize(images);
                    const auto t0 = std::chrono::steady_clock::now();
                    renderFrames(scene, cameras, opt, [&](int f, int c, RenderResult&& r) { kept[f * cams + c] = std::move(r); });
                    times.push_back(seconds(t0));
                } else {
                    fs::create_directories(out);
                    const std::string ext = o.format;
                    const auto t0 = std::chrono::steady_clock::now();
                    renderFrames(scene, cameras, opt, [&](int f, int c, RenderResult&& r) {
                        if (!cv::imwrite((out / fileName(f, c, ext)).string(), toGrey8(r.image)))
                            throw std::runtime_error("cv::imwrite failed for " + (out / fileName(f, c, ext)).string());
                    });
                    times.push_back(seconds(t0));
                }
            }
            // Thread-count independence, outside the timed region.
            Result res{mode, threads, medianMad(times)};
            res.machine = machine;
            for (int f = 0; f < frames; ++f)
                for (int c = 0; c < cams; ++c) {
                    std::uint64_t h;
                    const Image* im = nullptr;
                    cv::Mat file;
                    if (mode == "memory") {
                        im = &kept[f * cams + c].image;
                        h = digest(im->values.data(), im->values.size() * sizeof(double));
                    } else {
                        file = cv::imread((out / fileName(f, c, o.format)).string(), cv::IMREAD_UNCHANGED);
                        if (file.empty() || file.type() != CV_8U || file.rows != kH || file.cols != kW)
                            throw std::runtime_error("cannot read back " + (out / fileName(f, c, o.format)).string());
                        h = digest(file.data, file.total());
                    }
                    if (reference_digest.size() < static_cast<std::size_t>(images)) {
                        reference_digest.push_back(h);
                        if (kept_index(f) >= 0) {
                            if (im) {
                                reference_images.push_back(*im);
                            } else {
                                Image ref;
                                ref.width = kW, ref.height = kH;
                                ref.values.assign(file.datastart, file.dataend);
                                reference_images.push_back(std::move(ref));
                            }
                        }
                        continue;
                    }
                    if (h != reference_digest[f * cams + c]) ++res.differing;
                    if (kept_index(f) < 0) continue;
                    const Image& ref = reference_images[kept_index(f) * cams + c];
                    for (std::size_t p = 0; p < ref.values.size(); ++p) {
                        const double v = im ? im->values[p] : static_cast<double>(file.data[p]);
                        res.max_diff = std::max(res.max_diff, std::fabs(v - ref.values[p]));
                    }
                }
            kept.clear();
            kept.shrink_to_fit();
            if (mode == "disk" && threads != o.threads_list.front() && !o.keep_images) fs::remove_all(out);
            results.push_back(res);
        }
        if (mode == "disk" && !o.keep_images) fs::remove_all(dir);
    }

    std::printf("%-7s %7s %18s %14s %9s %10s %12s %12s\n", "mode", "threads", "end-to-end [s]", "MPx/s", "speedup",
                "machine x", "img != 1thr", "max |d|");
    for (const Result& r : results) {
        double t1 = 0, m1 = 0;
        for (const Result& q : results)
            if (q.mode == r.mode && q.threads == o.threads_list.front()) t1 = q.seconds.median, m1 = q.machine;
        const double s = t1 / r.seconds.median;
        std::printf("%-7s %7d %9.2f +- %5.2f %7.1f +- %4.1f %9.2f %10.2f %12d %12.2e\n", r.mode.c_str(), r.threads,
                    r.seconds.median, r.seconds.mad, mpx / r.seconds.median,
                    mpx * r.seconds.mad / (r.seconds.median * r.seconds.median), s, m1 / r.machine, r.differing,
                    r.max_diff);
        Row row{.benchmark = "4", .element = "quad8", .shader = "Catmull-Rom direct",
                .config = r.mode + ", " + std::to_string(r.threads) + " threads", .timed = "end-to-end",
                .median = r.seconds.median, .mad = r.seconds.mad, .mpx = mpx / r.seconds.median,
                .mpx_mad = mpx * r.seconds.mad / (r.seconds.median * r.seconds.median),
                .error_name = "images differing from 1 thread", .error = static_cast<double>(r.differing)};
        row.extra = {{"threads", r.threads}, {"speedup", s}, {"machine_speedup", m1 / r.machine},
                     {"max_abs_diff", r.max_diff}, {"frames", frames},
                     {"cameras", cams}, {"runs", o.dic_runs}};
        record(std::move(row));
    }
    std::printf("MPx/s counts output pixels (frames x cameras x %d x %d); speedup against %d thread(s); machine x: "
                "the speedup of independent spin work on as many threads, measured just before (the ceiling the "
                "shared machine allowed); img != 1thr: images not bit-identical to the first thread count's (f64 in "
                "memory, decoded %s on disk).\n",
                kW, kH, o.threads_list.front(), o.format.c_str());
    // Amdahl: 1/S = (1 - p) + p/n, i.e. 1 - 1/S = p (1 - 1/n): least squares through the origin.
    if (o.threads_list.size() >= 3)
        for (const std::string mode : {"memory", "disk"}) {
            double sxy = 0, sxx = 0, t1 = 0;
            for (const Result& r : results)
                if (r.mode == mode && r.threads == 1) t1 = r.seconds.median;
            if (t1 <= 0) continue;
            for (const Result& r : results)
                if (r.mode == mode && r.threads > 1) {
                    const double x = 1.0 - 1.0 / r.threads, y = 1.0 - r.seconds.median / t1;
                    sxy += x * y, sxx += x * x;
                }
            if (sxx > 0) {
                std::printf("Amdahl fit (%s): parallel fraction p = %.4f\n", mode.c_str(), sxy / sxx);
                record({.benchmark = "4", .element = "quad8", .shader = "Catmull-Rom direct", .config = mode + ", Amdahl fit",
                        .timed = "fit", .extra = {{"parallel_fraction", sxy / sxx}}});
            }
        }
    else
        std::printf("(Amdahl fit needs >= 3 thread counts: --threads-list 1,2,4,...)\n");
    return 0;
}

}  // namespace dicraster::bench
