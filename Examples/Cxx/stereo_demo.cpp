// dicraster-demo: a stereo DIC image sequence of a flat plate under uniform stretch.
//
// Uses only DICRaster's Core API (render.hpp and what it includes) and OpenCV's imgcodecs, which
// writes the images. The scene:
//   plate     70 mm x 42 mm in the world plane z = 0, centred on the origin, 40 x 24 quad8
//             elements (VTK node order), texture coordinates s, t spanning [0, 1] over the plate;
//   texture   procedural speckle (random smooth dark dots on a light background, fixed seed),
//             2048 x 1229 texels, grey 0-255, sampled with Catmull-Rom;
//   load      8 frames of uniform stretch along x: ux = eps * x * frame / 7, eps = 1e-3;
//   cameras   a stereo pair of 2464 x 2056 sensors, 3.45 um pixels, 50 mm lenses
//             (fx = fy = 50 / 0.00345 px, cx = (w - 1) / 2, cy = (h - 1) / 2), 500 mm from the
//             plate centre, at -10 and +10 degrees about the plate's vertical (y) axis;
//   render    2 x 2 sub-samples per pixel, back faces not culled.
// Output: <dir>/frame_XXXX_cam0.png and _cam1.png, 8-bit (clamped, rounded).
//
// Usage: dicraster-demo [--output DIR]    (default DIR: ./dicraster-demo)
//
// `make demo` renders the plate with a hole instead (Examples/PlateWithHole/demo.py); this
// program stays as the example of driving Core directly, without VTK.

#include <dicraster/camera.hpp>
#include <dicraster/mesh.hpp>
#include <dicraster/render.hpp>
#include <dicraster/shader.hpp>
#include <dicraster/texture.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point since) {
    return std::chrono::duration<double>(Clock::now() - since).count();
}

// --- scene parameters -------------------------------------------------------------------------
constexpr double kPlateWidth = 70.0;    // mm, along x: fits the 85 mm field of view at 500 mm
constexpr double kPlateHeight = 42.0;   // mm, along y
constexpr int kElementsX = 40;
constexpr int kElementsY = 24;
constexpr int kFrames = 8;
constexpr double kStrain = 1e-3;

constexpr int kTextureWidth = 2048;
constexpr int kTextureHeight = 1229;
constexpr std::uint32_t kSeed = 20240531;

constexpr int kSensorWidth = 2464;
constexpr int kSensorHeight = 2056;
constexpr double kPixelPitch = 0.00345;  // mm
constexpr double kFocalLength = 50.0;    // mm
constexpr double kStandoff = 500.0;      // mm
constexpr double kStereoHalfAngle = 10.0;  // degrees about the plate's vertical axis
constexpr int kSubsampling = 2;

// --- speckle texture --------------------------------------------------------------------------
// Dark dots with smooth (tanh) edges on a light background. Dot radii 1.2-2.6 texels: about
// 1.4 camera pixels per texel here, so dots span roughly 3-7 pixels, the usual DIC speckle size.
// Uniform numbers come straight from mt19937's (portable) output, not from a std distribution.
dicraster::Texture makeSpeckle() {
    std::mt19937 rng(kSeed);
    auto uniform = [&rng] { return static_cast<double>(rng()) / 4294967296.0; };

    const int w = kTextureWidth, h = kTextureHeight;
    std::vector<double> transparency(static_cast<std::size_t>(w) * h, 1.0);  // prod (1 - a_i)
    const double edge = 0.6;  // texels, width of a dot's smooth edge
    const double mean_area = std::numbers::pi * 1.9 * 1.9;
    const auto dots = static_cast<long>(std::log(2.0) * w * h / mean_area);  // ~50 % coverage

    for (long n = 0; n < dots; ++n) {
        const double x0 = uniform() * w, y0 = uniform() * h;
        const double r = 1.2 + 1.4 * uniform();
        const double reach = r + 3.0 * edge;
        const int i0 = std::max(0, static_cast<int>(std::floor(x0 - reach)));
        const int i1 = std::min(w - 1, static_cast<int>(std::ceil(x0 + reach)));
        const int j0 = std::max(0, static_cast<int>(std::floor(y0 - reach)));
        const int j1 = std::min(h - 1, static_cast<int>(std::ceil(y0 + reach)));
        for (int j = j0; j <= j1; ++j) {
            for (int i = i0; i <= i1; ++i) {
                // Texel (i, j) has its centre at (i + 1/2, j + 1/2) in texel units.
                const double d = std::hypot(i + 0.5 - x0, j + 0.5 - y0);
                const double a = 0.5 * (1.0 - std::tanh((d - r) / edge));
                transparency[static_cast<std::size_t>(j) * w + i] *= 1.0 - a;
            }
        }
    }

    const double light = 230.0, dark = 25.0;
    std::vector<double> texels(transparency.size());
    for (std::size_t k = 0; k < texels.size(); ++k) {
        texels[k] = dark + (light - dark) * transparency[k];
    }
    return dicraster::Texture(w, h, 1, std::move(texels));
}

// --- quad8 plate ------------------------------------------------------------------------------
// Nodes on the (2 nx + 1) x (2 ny + 1) grid of corner and mid-side positions, without the element
// centres (both grid indices odd). Element (i, j) in VTK_QUADRATIC_QUAD order: corners 0-3
// counter-clockwise seen from +z, then mid-sides 4 (0-1), 5 (1-2), 6 (2-3), 7 (3-0).
dicraster::Mesh makePlate(std::shared_ptr<const dicraster::Texture> texture) {
    dicraster::Mesh mesh;
    mesh.name = "plate";
    mesh.type = dicraster::ElementType::Quad8;

    const int gx = 2 * kElementsX + 1, gy = 2 * kElementsY + 1;
    std::vector<std::int64_t> id(static_cast<std::size_t>(gx) * gy, -1);
    std::vector<double> uv;
    std::int64_t count = 0;
    for (int b = 0; b < gy; ++b) {
        for (int a = 0; a < gx; ++a) {
            if (a % 2 == 1 && b % 2 == 1) continue;  // element centre: not a quad8 node
            const double s = static_cast<double>(a) / (gx - 1);
            const double t = static_cast<double>(b) / (gy - 1);
            mesh.points.insert(mesh.points.end(),
                               {(s - 0.5) * kPlateWidth, (t - 0.5) * kPlateHeight, 0.0});
            uv.insert(uv.end(), {s, t});
            id[static_cast<std::size_t>(b) * gx + a] = count++;
        }
    }
    auto node = [&](int a, int b) { return id[static_cast<std::size_t>(b) * gx + a]; };
    for (int j = 0; j < kElementsY; ++j) {
        for (int i = 0; i < kElementsX; ++i) {
            const int a = 2 * i, b = 2 * j;
            mesh.connectivity.insert(mesh.connectivity.end(),
                                     {node(a, b), node(a + 2, b), node(a + 2, b + 2), node(a, b + 2),
                                      node(a + 1, b), node(a + 2, b + 1), node(a + 1, b + 2),
                                      node(a, b + 1)});
        }
    }

    // Uniform stretch along x about the plate centre: ux = eps * x * frame / 7.
    mesh.displacements.resize(kFrames);
    for (int f = 0; f < kFrames; ++f) {
        auto& u = mesh.displacements[f];
        u.assign(mesh.points.size(), 0.0);
        const double scale = kStrain * f / (kFrames - 1);
        for (std::int64_t n = 0; n < count; ++n) {
            u[3 * n] = scale * mesh.points[3 * n];
        }
    }

    dicraster::TextureShader shader;
    shader.uv = std::move(uv);
    shader.texture = std::move(texture);
    shader.kernel = dicraster::TextureKernel::CatmullRom;
    mesh.shader = std::move(shader);
    return mesh;
}

// --- stereo pair ------------------------------------------------------------------------------
dicraster::Camera makeCamera(double angle_degrees) {
    dicraster::Intrinsics k;
    k.fx = k.fy = kFocalLength / kPixelPitch;
    k.cx = (kSensorWidth - 1) / 2.0;
    k.cy = (kSensorHeight - 1) / 2.0;
    const double a = angle_degrees * std::numbers::pi / 180.0;
    // On a circle of radius kStandoff about the plate's vertical axis, in front of the plate (+z).
    const dicraster::Vec3 eye(kStandoff * std::sin(a), 0.0, kStandoff * std::cos(a));
    const dicraster::Pose pose =
        dicraster::Camera::lookAt(eye, dicraster::Vec3::Zero(), dicraster::Vec3(0.0, 1.0, 0.0));
    return dicraster::Camera(kSensorWidth, kSensorHeight, k, pose);
}

void writePng(const dicraster::Image& image, const fs::path& path) {
    cv::Mat out(image.height, image.width, CV_8UC1);
    for (int r = 0; r < image.height; ++r) {
        auto* row = out.ptr<std::uint8_t>(r);
        for (int c = 0; c < image.width; ++c) {
            const double v = std::clamp(image.at(r, c), 0.0, 255.0);
            row[c] = static_cast<std::uint8_t>(std::lround(v));
        }
    }
    if (!cv::imwrite(path.string(), out)) {
        throw std::runtime_error("could not write " + path.string());
    }
}

int usage(const char* argv0, int code) {
    std::fprintf(code == 0 ? stdout : stderr, "usage: %s [--output DIR]\n", argv0);
    return code;
}

}  // namespace

int main(int argc, char** argv) {
    fs::path output = "dicraster-demo";
    for (int i = 1; i < argc; ++i) {
        const std::string_view arg = argv[i];
        if ((arg == "--output" || arg == "-o") && i + 1 < argc) {
            output = argv[++i];
        } else if (arg == "--help" || arg == "-h") {
            return usage(argv[0], 0);
        } else {
            return usage(argv[0], 2);
        }
    }

    try {
        const auto start = Clock::now();
        fs::create_directories(output);

        auto t0 = Clock::now();
        auto texture = std::make_shared<const dicraster::Texture>(makeSpeckle());
        dicraster::Scene scene;
        scene.meshes.push_back(makePlate(texture));
        dicraster::validate(scene);
        const double setup_seconds = seconds(t0);

        dicraster::RenderOptions options;
        options.subsampling = kSubsampling;
        options.cull_back_faces = false;
        const std::vector<dicraster::Renderer> renderers = [&] {
            std::vector<dicraster::Renderer> r;
            r.emplace_back(makeCamera(-kStereoHalfAngle), options);
            r.emplace_back(makeCamera(+kStereoHalfAngle), options);
            return r;
        }();

        std::printf("dicraster-demo: %lld quad8 elements, %lld nodes, %d frames, %zu cameras "
                    "%d x %d, S = %d, texture %d x %d (set-up %.2f s)\n",
                    static_cast<long long>(scene.meshes[0].elementCount()),
                    static_cast<long long>(scene.meshes[0].nodeCount()), kFrames,
                    renderers.size(), kSensorWidth, kSensorHeight, kSubsampling, kTextureWidth,
                    kTextureHeight, setup_seconds);
        std::string simd;
        for (const std::string& target : dicraster::simdTargets()) {
            simd += (simd.empty() ? "" : " ") + target;
        }
        std::printf("SIMD targets (best first): %s\n", simd.c_str());

        double render_seconds = 0.0, write_seconds = 0.0;
        int images = 0;
        for (int frame = 0; frame < scene.frameCount(); ++frame) {
            for (std::size_t cam = 0; cam < renderers.size(); ++cam) {
                t0 = Clock::now();
                const dicraster::RenderResult result = renderers[cam].render(scene, frame);
                const double dt = seconds(t0);
                render_seconds += dt;

                char name[64];
                std::snprintf(name, sizeof name, "frame_%04d_cam%zu.png", frame, cam);
                t0 = Clock::now();
                writePng(result.image, output / name);
                write_seconds += seconds(t0);
                ++images;

                const auto& rep = result.report;
                std::printf("  %s  %.3f s  (%lld of %lld elements rasterised, %lld off sensor, "
                            "%lld Newton failures)\n",
                            name, dt, static_cast<long long>(rep.rasterised),
                            static_cast<long long>(rep.elements),
                            static_cast<long long>(rep.off_sensor),
                            static_cast<long long>(rep.newton_failures));
            }
        }

        const double megapixels = static_cast<double>(kSensorWidth) * kSensorHeight * 1e-6;
        std::printf("rendered %d images in %.3f s: %.3f s per image, %.1f MPx/s "
                    "(%d x %d sub-samples per pixel)\n",
                    images, render_seconds, render_seconds / images,
                    images * megapixels / render_seconds, kSubsampling, kSubsampling);
        std::printf("PNG writing %.3f s; total %.3f s\n", write_seconds, seconds(start));
        std::printf("images: %s/frame_XXXX_cam{0,1}.png\n", fs::absolute(output).string().c_str());
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "dicraster-demo: %s\n", e.what());
        return 1;
    }
}
