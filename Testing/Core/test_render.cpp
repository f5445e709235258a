// End-to-end rendering checked against independent analytic references: ray-plane intersection
// for geometry and perspective-correct interpolation, OpenCV's undistortion for the distorted
// camera, and exact sub-sample counting for the pixel convention.
#include "test_scenes.hpp"

#include <dicraster/render.hpp>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>

#include <cmath>
#include <cstring>
#include <utility>
#include <random>

using namespace dicraster;
using dicraster::testing::frontCamera;
using dicraster::testing::gridMesh;

namespace {

// The tilted plane z = 10 + 0.3 x + 0.2 y over the parameter rectangle [-3, 3] x [-2, 2].
Vec3 tiltedPlane(double x, double y) { return {x, y, 10.0 + 0.3 * x + 0.2 * y}; }
double field(const Vec3& p) { return 2.0 * p.x() + 3.0 * p.y() + 1.0; }

// Where the ray through normalised (xn, yn) meets the tilted plane.
Vec3 rayHit(double xn, double yn) {
    const double t = 10.0 / (1.0 - 0.3 * xn - 0.2 * yn);
    return {t * xn, t * yn, t};
}

// Distance inside the rectangle (negative outside).
double insideMargin(const Vec3& p) { return std::min(3.0 - std::fabs(p.x()), 2.0 - std::fabs(p.y())); }

Mesh nodalPlane(ElementType type) {
    Mesh mesh = gridMesh(type, 3, 2, -3, 3, -2, 2, tiltedPlane);
    NodalShader s;
    for (std::size_t i = 0; i < mesh.points.size(); i += 3)
        s.values.push_back(field(Vec3(mesh.points[i], mesh.points[i + 1], mesh.points[i + 2])));
    mesh.shader = s;
    return mesh;
}

RenderOptions testOptions() {
    RenderOptions o;
    o.cull_back_faces = false;
    o.background = -1.0;
    o.truth = true;
    return o;
}

class EveryElement : public ::testing::TestWithParam<ElementType> {};

}  // namespace

TEST_P(EveryElement, NodalFieldMatchesRayCast) {
    const Camera camera = frontCamera(200, 150, 250.0);
    Scene scene{{nodalPlane(GetParam())}};
    const auto result = Renderer(camera, testOptions()).render(scene);
    const auto& K = camera.intrinsics();
    int inside = 0;
    for (int v = 0; v < 150; ++v)
        for (int u = 0; u < 200; ++u) {
            const Vec3 p = rayHit((u - K.cx) / K.fx, (v - K.cy) / K.fy);
            const double margin = insideMargin(p);
            if (margin > 1e-6) {
                ++inside;
                ASSERT_NEAR(result.image.at(v, u), field(p), 1e-9) << "pixel " << u << "," << v;
                ASSERT_NEAR(result.image.depth[v * 200 + u], p.z(), 1e-9);
                ASSERT_EQ(result.image.mesh_id[v * 200 + u], 0);
            } else if (margin < -1e-6) {
                ASSERT_EQ(result.image.at(v, u), -1.0) << "pixel " << u << "," << v;
                ASSERT_EQ(result.image.element_id[v * 200 + u], -1);
            }
        }
    EXPECT_GT(inside, 10000);
    EXPECT_EQ(result.report.newton_failures, 0);
}

TEST_P(EveryElement, TextureCoordinatesFollowTheSurface) {
    const Camera camera = frontCamera(160, 120, 200.0);
    Mesh mesh = gridMesh(GetParam(), 2, 2, -3, 3, -2, 2, tiltedPlane);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> grey(0.0, 255.0);
    std::vector<double> texels(40 * 30);
    for (auto& t : texels) t = grey(rng);
    auto texture = std::make_shared<Texture>(40, 30, 1, texels);
    TextureShader shader;
    shader.texture = texture;
    shader.kernel = TextureKernel::CatmullRom;
    for (std::size_t i = 0; i < mesh.points.size(); i += 3)
        shader.uv.insert(shader.uv.end(), {(mesh.points[i] + 3.0) / 6.0, (mesh.points[i + 1] + 2.0) / 4.0});
    mesh.shader = shader;
    const auto result = Renderer(camera, testOptions()).render(Scene{{mesh}});
    const TextureSampler reference(*texture, TextureKernel::CatmullRom);
    const auto& K = camera.intrinsics();
    for (int v = 0; v < 120; ++v)
        for (int u = 0; u < 160; ++u) {
            const Vec3 p = rayHit((u - K.cx) / K.fx, (v - K.cy) / K.fy);
            if (insideMargin(p) < 1e-6) continue;
            double expected;
            reference.sample((p.x() + 3.0) / 6.0, (p.y() + 2.0) / 4.0, &expected);
            ASSERT_NEAR(result.image.at(v, u), expected, 1e-8) << "pixel " << u << "," << v;
        }
}

TEST_P(EveryElement, DistortedCameraMatchesOpenCVUndistortion) {
    const Camera camera = frontCamera(180, 140, 220.0, Distortion::brownConrady(-0.1, 0.02, 1e-3, -5e-4, 0.005));
    Scene scene{{nodalPlane(GetParam())}};
    const auto result = Renderer(camera, testOptions()).render(scene);
    const auto& K = camera.intrinsics();
    cv::Mat Kcv = (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
    cv::Mat dist = (cv::Mat_<double>(1, 5) << -0.1, 0.02, 1e-3, -5e-4, 0.005);
    std::vector<cv::Point2d> pixels, normalised;
    for (int v = 0; v < 140; ++v)
        for (int u = 0; u < 180; ++u) pixels.emplace_back(u, v);
    cv::undistortPoints(pixels, normalised, Kcv, dist, cv::noArray(), cv::noArray(),
                            cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 200, 1e-16));
    int checked = 0;
    for (std::size_t k = 0; k < pixels.size(); ++k) {
        const int u = static_cast<int>(pixels[k].x), v = static_cast<int>(pixels[k].y);
        const Vec3 p = rayHit(normalised[k].x, normalised[k].y);
        if (insideMargin(p) < 1e-4) continue;
        ++checked;
        ASSERT_NEAR(result.image.at(v, u), field(p), 1e-6) << "pixel " << u << "," << v;
    }
    EXPECT_GT(checked, 5000);
}

INSTANTIATE_TEST_SUITE_P(Core, EveryElement,
                         ::testing::Values(ElementType::Tri3, ElementType::Tri6, ElementType::Quad4,
                                           ElementType::Quad8, ElementType::Quad9),
                         [](const auto& info) { return std::string(elementName(info.param)); });

// Pixel convention: pixel u's centre is at x = u and its S sub-samples at u - 1/2 + (2k+1)/(2S).
// A flat quad4 whose left edge images at x = 100.3 covers 1 of 4 sub-sample columns of pixel 100.
TEST(Render, SubSamplePositionsFollowOpenCVPixelCentres) {
    const Camera camera = frontCamera(200, 100, 500.0);
    const auto& K = camera.intrinsics();
    const double edge = (100.3 - K.cx) * 10.0 / K.fx;
    Mesh mesh = gridMesh(ElementType::Quad4, 1, 1, edge, 50.0, -50.0, 50.0,
                         [](double x, double y) { return Vec3(x, y, 10.0); });
    mesh.shader = AnalyticShader{};
    RenderOptions o = testOptions();
    o.background = 0.0;
    o.subsampling = 4;
    const auto image = Renderer(camera, o).render(Scene{{mesh}}).image;
    for (int v = 0; v < 100; ++v) {
        EXPECT_EQ(image.at(v, 99), 0.0);
        EXPECT_DOUBLE_EQ(image.at(v, 100), 0.25);
        EXPECT_DOUBLE_EQ(image.at(v, 101), 1.0);
    }
}

TEST(Render, NearestSurfaceWinsWhateverTheSceneOrder) {
    const Camera camera = frontCamera(120, 100, 150.0);
    auto plane = [](ElementType type, double z, double x0, double value) {
        Mesh m = gridMesh(type, 2, 2, x0, x0 + 4, -2, 2, [z](double x, double y) { return Vec3(x, y, z); });
        AnalyticShader s;
        s.parameters[0] = value;
        m.shader = s;
        return m;
    };
    const Mesh front = plane(ElementType::Quad8, 10.0, -3.0, 1.0);
    const Mesh rear = plane(ElementType::Tri3, 12.0, -1.0, 2.0);
    RenderOptions o = testOptions();
    const auto a = Renderer(camera, o).render(Scene{{front, rear}}).image;
    const auto b = Renderer(camera, o).render(Scene{{rear, front}}).image;
    const auto f = Renderer(camera, o).render(Scene{{front}}).image;
    for (std::size_t p = 0; p < f.values.size(); ++p) {
        if (f.values[p] == 1.0) {
            ASSERT_EQ(a.values[p], 1.0);
            ASSERT_EQ(b.values[p], 1.0);
        }
        ASSERT_EQ(a.values[p], b.values[p]);
    }
}

TEST(Render, ThreadCountAndTilingDoNotChangeTheBits) {
    const Camera camera = frontCamera(257, 131, 200.0, Distortion::brownConrady(0.05, 0.0, 0.0, 0.0));
    Mesh mesh = gridMesh(ElementType::Quad8, 4, 3, -3, 3, -2, 2, [](double x, double y) {
        return Vec3(x, y, 10.0 + 0.2 * x * x - 0.1 * y * y);
    });
    AnalyticShader s;
    s.function = AnalyticFunction::Sinusoidal;
    s.parameters = {0.5, 0.4, 3.0, 2.0, 0.1, 0.0};
    mesh.shader = s;
    RenderOptions o = testOptions();
    o.subsampling = 3;
    o.threads = 1;
    const auto one = Renderer(camera, o).render(Scene{{mesh}}).image;
    o.threads = 2;
    const auto two = Renderer(camera, o).render(Scene{{mesh}}).image;
    o.threads = 0;
    o.tile_size = 7;
    const auto small_tiles = Renderer(camera, o).render(Scene{{mesh}}).image;
    ASSERT_EQ(one.values.size(), two.values.size());
    EXPECT_EQ(std::memcmp(one.values.data(), two.values.data(), one.values.size() * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(one.values.data(), small_tiles.values.data(), one.values.size() * sizeof(double)), 0);
}

TEST(Render, BackFacesAreCulledOnlyWhenAsked) {
    const Camera camera = frontCamera(100, 100, 100.0);
    // Counter-clockwise in (x, y) at z = 10: its normal +z points away from the camera.
    Mesh mesh = gridMesh(ElementType::Tri6, 2, 2, -2, 2, -2, 2, [](double x, double y) { return Vec3(x, y, 10.0); });
    RenderOptions o = testOptions();
    o.cull_back_faces = true;
    auto culled = Renderer(camera, o).render(Scene{{mesh}});
    EXPECT_EQ(culled.report.back_facing, 8);
    EXPECT_EQ(culled.image.at(50, 50), -1.0);
    o.cull_back_faces = false;
    auto shown = Renderer(camera, o).render(Scene{{mesh}});
    EXPECT_EQ(shown.report.back_facing, 0);
    EXPECT_EQ(shown.image.at(50, 50), 1.0);
}

TEST(Render, ReportCountsCulledAndDegenerateElements) {
    const Camera camera = frontCamera(64, 64, 64.0);
    Mesh mesh;
    mesh.type = ElementType::Tri3;
    mesh.points = {-1, -1, 5, 1, -1, 5, 0, 1, 5,  // visible
                   -1, -1, -5, 1, -1, -5, 0, 1, -5,  // behind the camera
                   0, 0, 5, 1, 1, 5, 2, 2, 5,  // collinear: zero area
                   100, 100, 5, 101, 100, 5, 100, 101, 5};  // off the sensor
    mesh.connectivity = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
    RenderOptions o = testOptions();
    const auto r = Renderer(camera, o).render(Scene{{mesh}}).report;
    EXPECT_EQ(r.elements, 4);
    EXPECT_EQ(r.behind_camera, 1);
    EXPECT_EQ(r.degenerate, 1);
    EXPECT_EQ(r.off_sensor, 1);
    EXPECT_EQ(r.rasterised, 1);
}

TEST(Render, LambertianFollowsTheSurfaceNormal) {
    const Camera camera = frontCamera(80, 60, 100.0);
    Mesh mesh = gridMesh(ElementType::Quad9, 2, 2, -2, 2, -2, 2, tiltedPlane);
    AnalyticShader s;
    s.function = AnalyticFunction::Lambertian;
    s.parameters = {0.1, 2.0, 0.0, 0.0, 1.0, 0.0};  // light travelling along +z
    mesh.shader = s;
    const auto image = Renderer(camera, testOptions()).render(Scene{{mesh}}).image;
    const double cosine = 1.0 / std::sqrt(1.0 + 0.09 + 0.04);
    EXPECT_NEAR(image.at(30, 40), 0.1 + 2.0 * cosine, 1e-12);
}

TEST(Render, ProgressCanCancel) {
    const Camera camera = frontCamera(256, 256, 200.0);
    Scene scene{{nodalPlane(ElementType::Quad8)}};
    RenderOptions o = testOptions();
    o.threads = 1;
    int calls = 0;
    EXPECT_THROW(Renderer(camera, o).render(scene, 0, [&](double) { return ++calls < 3; }), Cancelled);
    EXPECT_EQ(calls, 3);
    double last = 0.0;
    Renderer(camera, o).render(scene, 0, [&](double f) { last = f; return true; });
    EXPECT_DOUBLE_EQ(last, 1.0);
}

TEST(Render, DisplacementsMoveTheMeshPerFrame) {
    const Camera camera = frontCamera(100, 80, 100.0);
    Mesh mesh = gridMesh(ElementType::Quad4, 1, 1, -1, 1, -1, 1, [](double x, double y) { return Vec3(x, y, 10.0); });
    const auto n = mesh.points.size();
    mesh.displacements = {std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
    for (std::size_t i = 0; i < n; i += 3) mesh.displacements[1][i] = 1.0;  // +1 along x
    RenderOptions o = testOptions();
    o.background = 0.0;
    const Renderer renderer(camera, o);
    Scene scene{{mesh}};
    const auto f0 = renderer.render(scene, 0).image, f1 = renderer.render(scene, 1).image;
    // x = 1.5 world at z = 10 images at u = cx + 15: outside at frame 0, inside at frame 1.
    const int u = static_cast<int>(std::lround(camera.intrinsics().cx + 15.0));
    EXPECT_EQ(f0.at(40, u), 0.0);
    EXPECT_EQ(f1.at(40, u), 1.0);
    EXPECT_THROW(renderer.render(scene, 2), InputError);
}

TEST(Render, FramesTimesCamerasInFrameMajorOrder) {
    Mesh mesh = gridMesh(ElementType::Quad4, 1, 1, -1, 1, -1, 1, [](double x, double y) { return Vec3(x, y, 10.0); });
    mesh.displacements.assign(3, std::vector<double>(mesh.points.size(), 0.0));
    const std::vector<Camera> cameras{frontCamera(40, 30, 50.0), frontCamera(20, 10, 50.0)};
    std::vector<std::pair<int, int>> order;
    renderFrames(Scene{{mesh}}, cameras, testOptions(), [&](int f, int c, RenderResult&& r) {
        order.emplace_back(f, c);
        EXPECT_EQ(r.image.width, cameras[c].width());
    });
    const std::vector<std::pair<int, int>> expected{{0, 0}, {0, 1}, {1, 0}, {1, 1}, {2, 0}, {2, 1}};
    EXPECT_EQ(order, expected);
    EXPECT_FALSE(simdTargets().empty());
}

// The truth arrays locate the material point: surfacePoint at the reported (element, xi) lies on
// the pixel centre's ray.
TEST(Render, TruthParentCoordinatesReprojectToThePixel) {
    const Camera camera = frontCamera(120, 90, 110.0);
    Mesh mesh = gridMesh(ElementType::Quad8, 3, 2, -3, 3, -2, 2, [](double x, double y) {
        return Vec3(x, y, 10.0 + 0.1 * x * x + 0.05 * x * y);
    });
    const auto image = Renderer(camera, testOptions()).render(Scene{{mesh}}).image;
    int checked = 0;
    for (int v = 0; v < 90; v += 3)
        for (int u = 0; u < 120; u += 3) {
            const std::size_t p = static_cast<std::size_t>(v) * 120 + u;
            if (image.element_id[p] < 0) continue;
            const Vec3 x = surfacePoint(mesh, image.element_id[p], image.parent[2 * p], image.parent[2 * p + 1], 0);
            const auto pixel = camera.project(x);
            ASSERT_TRUE(pixel);
            ASSERT_NEAR(pixel->x(), u, 1e-9);
            ASSERT_NEAR(pixel->y(), v, 1e-9);
            ++checked;
        }
    EXPECT_GT(checked, 250);
    EXPECT_THROW(surfacePoint(mesh, 6, 0, 0, 0), InputError);
    // A static mesh is the same in every frame of a scene.
    EXPECT_EQ(surfacePoint(mesh, 0, 0, 0, 5), surfacePoint(mesh, 0, 0, 0, -1));
    mesh.displacements.assign(2, std::vector<double>(mesh.points.size(), 1.0));
    EXPECT_THROW(surfacePoint(mesh, 0, 0, 0, 2), InputError);
}

// The SIMD Newton batch agrees with the scalar reference kernels (RenderOptions::simd = false).
TEST_P(EveryElement, SimdAgreesWithTheScalarReference) {
    const Camera camera = frontCamera(150, 110, 160.0, Distortion::brownConrady(-0.05, 0.01, 0.0, 0.0));
    Mesh mesh = gridMesh(GetParam(), 3, 2, -3, 3, -2, 2, [](double x, double y) {
        return Vec3(x + 0.05 * y * y, y, 10.0 + 0.15 * x * x - 0.1 * x * y);
    });
    AnalyticShader s;
    s.function = AnalyticFunction::Sinusoidal;
    s.parameters = {0.5, 0.4, 2.0, 1.5, 0.3, 0.0};
    mesh.shader = s;
    RenderOptions o = testOptions();
    o.subsampling = 2;
    const auto simd = Renderer(camera, o).render(Scene{{mesh}});
    o.simd = false;
    const auto scalar = Renderer(camera, o).render(Scene{{mesh}});
    ASSERT_EQ(simd.image.values.size(), scalar.image.values.size());
    int covered = 0;
    for (std::size_t p = 0; p < simd.image.values.size(); ++p) {
        ASSERT_NEAR(simd.image.values[p], scalar.image.values[p], 1e-12) << "pixel " << p;
        covered += simd.image.element_id[p] >= 0;
        ASSERT_EQ(simd.image.element_id[p], scalar.image.element_id[p]);
    }
    EXPECT_GT(covered, 3000);
    EXPECT_EQ(simd.report.samples_tested, scalar.report.samples_tested);
}

// The job space renders frames and cameras concurrently but delivers them in order, with the
// same bits as one Renderer::render per job, whatever the number of jobs in flight.
// A pixel no element reaches is the background exactly, whatever the tile size: the mean of S^2
// copies of 0.1 is not 0.1 in doubles, and whether a tile holds an element (resolve) or not
// (background fill) depends on the tile size (fuzz finding 8).
// Elements many seed-lattice cells wide (kernels/seed_lattice.hpp: Newton starts from the affine
// map of its 32-pixel cell, fitted to exact roots at the cell corners): flat, straight-sided quad8
// and tri6 filling a 400 x 300 sensor, midside nodes at 45 % of each edge, so that the quadratic
// map is not affine and Newton runs. The quadratic shape functions reproduce a linear nodal field
// exactly, so every pixel must show the analytic field at its ray's intersection with the plane;
// and the image must not depend on the tile size or thread count, although tiles cut the lattice
// cells differently (the seeds depend on the cell, never on the tile).
TEST(Render, LargeCurvedElementsFromLatticeSeedsMatchTheAnalyticField) {
    const double f = 500.0, D = 2.0;
    const Camera camera = frontCamera(400, 300, f);
    const auto& K = camera.intrinsics();
    auto world = [&](double u, double v) { return Vec3((u - K.cx) / f * D, (v - K.cy) / f * D, D); };
    const Vec3 c[4] = {world(-3, 303), world(403, 303), world(403, -3), world(-3, -3)};
    auto mid = [](const Vec3& a, const Vec3& b) { return Vec3(0.55 * a + 0.45 * b); };
    for (ElementType type : {ElementType::Quad8, ElementType::Tri6}) {
        Mesh mesh;
        mesh.type = type;
        std::vector<Vec3> pts;
        if (type == ElementType::Quad8) {
            pts = {c[0], c[1], c[2], c[3], mid(c[0], c[1]), mid(c[1], c[2]), mid(c[2], c[3]), mid(c[3], c[0])};
            mesh.connectivity = {0, 1, 2, 3, 4, 5, 6, 7};
        } else {
            pts = {c[0], c[1], c[2], c[3], mid(c[0], c[1]), mid(c[1], c[2]), mid(c[0], c[2]), mid(c[2], c[3]),
                   mid(c[3], c[0])};
            mesh.connectivity = {0, 1, 2, 4, 5, 6, 0, 2, 3, 6, 7, 8};
        }
        NodalShader shader;
        for (const Vec3& p : pts) {
            mesh.points.insert(mesh.points.end(), {p.x(), p.y(), p.z()});
            shader.values.push_back(100.0 + 3.0 * p.x() + 2.0 * p.y());
        }
        mesh.shader = shader;
        const Scene scene{{mesh}};
        std::vector<PixelValues> images;
        for (auto [tile, threads] : {std::pair{0, 1}, std::pair{7, 2}, std::pair{16, 1}, std::pair{100, 2}}) {
            RenderOptions o = testOptions();
            o.truth = false;
            o.tile_size = tile;
            o.threads = threads;
            images.push_back(Renderer(camera, o).render(scene).image.values);
        }
        double worst = 0.0;
        for (int v = 0; v < 300; ++v)
            for (int u = 0; u < 400; ++u) {
                const std::size_t p = static_cast<std::size_t>(v) * 400 + u;
                const double x = (u - K.cx) / f * D, y = (v - K.cy) / f * D;
                worst = std::max(worst, std::fabs(images[0][p] - (100.0 + 3.0 * x + 2.0 * y)));
                for (const PixelValues& im : images)
                    ASSERT_EQ(std::memcmp(&im[p], &images[0][p], sizeof(double)), 0)
                        << elementName(type) << " pixel " << p << ": " << im[p] << " vs " << images[0][p];
            }
        EXPECT_LT(worst, 1e-11) << elementName(type);
    }
}

TEST(Render, UncoveredPixelsAreTheExactBackgroundForAnyTileSize) {
    Mesh mesh = gridMesh(ElementType::Quad8, 2, 2, -1, 1, -1, 1, [](double x, double y) {
        return Vec3(x + 0.1 * y * y, y, 10.0 + 0.05 * x * x);
    });
    AnalyticShader shader;
    shader.function = AnalyticFunction::Linear;
    shader.parameters = {0.2, 0.5, 0.3, 0, 0, 0};
    mesh.shader = shader;
    const Camera camera = frontCamera(48, 40, 60.0, Distortion::brownConrady(-0.1, 0.01, 0.0, 0.0));
    RenderOptions o = testOptions();
    o.subsampling = 3;
    o.background = 0.1;
    std::vector<Image> images;
    for (int tile : {1, 5, 0}) {
        o.tile_size = tile;
        images.push_back(Renderer(camera, o).render(Scene{{mesh}}).image);
    }
    int covered = 0;
    for (std::size_t p = 0; p < images[0].values.size(); ++p) {
        for (const Image& im : images) ASSERT_EQ(im.values[p], images[0].values[p]) << "pixel " << p;
        covered += images[0].element_id[p] >= 0;
    }
    EXPECT_GT(covered, 50);
    for (std::size_t p = 0; p < images[0].values.size(); ++p) {
        const int col = static_cast<int>(p % 48), row = static_cast<int>(p / 48);
        // Well outside the 2 x 2 element patch (about +-6 px around the centre at f = 60, z = 10).
        if (std::abs(col - 23.5) > 12 || std::abs(row - 19.5) > 12) {
            ASSERT_EQ(images[0].values[p], 0.1) << "pixel " << p;
        }
    }
}

TEST(Render, JobSpaceMatchesSingleRenders) {
    Mesh mesh = gridMesh(ElementType::Tri6, 3, 2, -3, 3, -2, 2, tiltedPlane);
    mesh.displacements.assign(4, std::vector<double>(mesh.points.size(), 0.0));
    for (int f = 0; f < 4; ++f)
        for (std::size_t i = 0; i < mesh.points.size(); i += 3) mesh.displacements[f][i] = 0.1 * f;
    AnalyticShader s;
    s.function = AnalyticFunction::Linear;
    s.parameters = {0.1, 0.5, 0.3, 0, 0, 0};
    mesh.shader = s;
    const Scene scene{{mesh}};
    const std::vector<Camera> cameras{frontCamera(64, 48, 60.0), frontCamera(50, 40, 45.0, Distortion::brownConrady(0.05, 0, 0, 0))};
    RenderOptions o = testOptions();
    o.threads = 2;
    for (int in_flight : {1, 3, 0}) {
        int expected_job = 0;
        renderFrames(scene, cameras, o, [&](int f, int c, RenderResult&& r) {
            ASSERT_EQ(f * 2 + c, expected_job++);
            const Image single = Renderer(cameras[c], o).render(scene, f).image;
            ASSERT_EQ(single.values.size(), r.image.values.size());
            EXPECT_EQ(std::memcmp(single.values.data(), r.image.values.data(), single.values.size() * sizeof(double)), 0);
        }, in_flight);
        EXPECT_EQ(expected_job, 8);
    }
    EXPECT_THROW(renderFrames(scene, cameras, o, [](int f, int, RenderResult&&) {
        if (f == 2) throw std::runtime_error("disk full");
    }), std::runtime_error);
}

// Eq. 37's terms: in-memory output grows with the sequence, streamed output does not; a budget
// below the streamed estimate is refused with a message naming the budget.
TEST(Render, MemoryEstimateFollowsEquation37) {
    Mesh mesh = gridMesh(ElementType::Quad8, 4, 4, -1, 1, -1, 1, [](double x, double y) { return Vec3(x, y, 5.0); });
    mesh.displacements.assign(10, std::vector<double>(mesh.points.size(), 0.0));
    const Scene scene{{mesh}};
    const std::vector<Camera> cameras{frontCamera(200, 100, 100.0), frontCamera(200, 100, 100.0)};
    RenderOptions o;
    o.threads = 2;
    const auto memory = estimateMemory(scene, cameras, o, true);
    const auto streamed = estimateMemory(scene, cameras, o, false, 3);
    EXPECT_EQ(memory.frames, 10u * 2u * 200u * 100u * sizeof(double));
    EXPECT_EQ(streamed.frames, 3u * 200u * 100u * sizeof(double));
    EXPECT_GT(memory.geometry, 10u * mesh.points.size() * sizeof(double));
    EXPECT_EQ(memory.total, memory.geometry + memory.frames + 2 * memory.per_thread);
    o.memory_budget = streamed.total - 1;
    try {
        renderFrames(scene, cameras, o, [](int, int, RenderResult&&) {}, 3);
        FAIL() << "over-budget sequence rendered";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("memory budget"), std::string::npos) << e.what();
    }
    o.memory_budget = streamed.total;
    int images = 0;
    renderFrames(scene, cameras, o, [&](int, int, RenderResult&&) { ++images; }, 3);
    EXPECT_EQ(images, 20);
}

// An element that crosses the camera plane is drawn where it is in front (it used to be
// culled whole). The plane z = 2 + x over [-6, 6]^2 reaches z = -4; every ray of this camera
// (|x_n| < 0.53) meets it at t = 2 / (1 - x_n) > 0 inside the rectangle.
TEST_P(EveryElement, CrossingTheCameraPlaneDrawsThePartInFront) {
    const Camera camera = frontCamera(32, 32, 30.0);
    const Mesh mesh = gridMesh(GetParam(), 2, 2, -6, 6, -6, 6, [](double x, double y) { return Vec3(x, y, 2.0 + x); });
    const auto res = Renderer(camera, testOptions()).render(Scene{{mesh}});
    const auto& K = camera.intrinsics();
    for (int v = 0; v < 32; ++v)
        for (int u = 0; u < 32; ++u) {
            const std::size_t p = static_cast<std::size_t>(v) * 32 + u;
            ASSERT_GE(res.image.element_id[p], 0) << "pixel " << u << ", " << v;
            const double xn = (u - K.cx) / K.fx;
            const double t = 2.0 / (1.0 - xn);
            EXPECT_NEAR(res.image.depth[p], t, 1e-9 * t);
            const auto q = camera.project(surfacePoint(mesh, res.image.element_id[p], res.image.parent[2 * p],
                                                       res.image.parent[2 * p + 1], 0));
            ASSERT_TRUE(q);
            EXPECT_NEAR(q->x(), u, 1e-7);
            EXPECT_NEAR(q->y(), v, 1e-7);
        }
    EXPECT_EQ(res.report.behind_camera, 0);
    EXPECT_EQ(res.report.inadmissible, 0);
    EXPECT_GT(res.report.subdivided_elements, 0);
}

// Inadmissible input is reported per element and not drawn. Element 1 of the second mesh
// has the midside node of its edge 0-1 pushed across the element, past the opposite edge: the map
// folds over (det J < 0 near that edge's corners, checked here by finite differences of eq. 19).
TEST(Render, InadmissibleElementsAreReportedAndNotDrawn) {
    const Camera camera = frontCamera(96, 48, 40.0);
    const Mesh good = gridMesh(ElementType::Quad8, 1, 1, -1, 1, -1, 1, [](double x, double y) { return Vec3(x, y, 12.0); });
    Mesh bad = gridMesh(ElementType::Quad8, 3, 1, -3, 3, -1, 1, [](double x, double y) { return Vec3(x, y, 10.0); });
    const std::int64_t mid = bad.connectivity[8 + 4];
    bad.points[3 * mid + 1] = 1.9;  // from y = -1 to y = 0.9 (the opposite edge is at y = 1)
    const double h = 1e-6;
    auto at = [&](double xi, double eta) { return surfacePoint(bad, 1, xi, eta, 0); };
    double det_min = INFINITY;
    for (double xi = -1.0; xi <= 1.0; xi += 0.1)
        for (double eta = -1.0; eta <= 1.0; eta += 0.1) {
            const Vec3 dxi = (at(xi + h, eta) - at(xi - h, eta)) / (2 * h);
            const Vec3 deta = (at(xi, eta + h) - at(xi, eta - h)) / (2 * h);
            det_min = std::min(det_min, dxi.x() * deta.y() - dxi.y() * deta.x());
        }
    ASSERT_LT(det_min, 0.0);

    const auto res = Renderer(camera, testOptions()).render(Scene{{good, bad}});
    ASSERT_EQ(res.report.inadmissible, 1);
    ASSERT_EQ(res.report.inadmissible_elements.size(), 1u);
    EXPECT_EQ(res.report.inadmissible_elements[0].mesh, 1);
    EXPECT_EQ(res.report.inadmissible_elements[0].element, 1);
    EXPECT_EQ(res.report.inadmissible_elements[0].reason, InadmissibleReason::NonPositiveJacobian);
    int drawn[2][3] = {};
    for (std::size_t p = 0; p < res.image.element_id.size(); ++p)
        if (res.image.element_id[p] >= 0) ++drawn[res.image.mesh_id[p]][res.image.element_id[p]];
    EXPECT_EQ(drawn[1][1], 0);
    EXPECT_GT(drawn[1][0], 0);
    EXPECT_GT(drawn[1][2], 0);
    EXPECT_GT(drawn[0][0], 0);
    // A tilted, curved but admissible mesh reports nothing.
    const Mesh fine = gridMesh(ElementType::Quad9, 3, 2, -3, 3, -2, 2, [](double x, double y) {
        return Vec3(x, y, 10.0 + 0.1 * x * x + 0.05 * x * y);
    });
    EXPECT_EQ(Renderer(camera, testOptions()).render(Scene{{fine}}).report.inadmissible, 0);
}

// SetMaximumGeometricError: with a tolerance the shown material point may move, but never by more
// than the tolerance: the truth parent coordinate at every pixel, mapped by eq. 19 and projected by
// the camera, lands within the tolerance of the pixel centre.
TEST_P(EveryElement, GeometricToleranceBoundsTheReprojectionError) {
    const Camera camera = frontCamera(160, 120, 150.0);
    const Mesh mesh = gridMesh(GetParam(), 8, 6, -3, 3, -2, 2, [](double x, double y) {
        return Vec3(x + 0.04 * std::sin(2.0 * y), y, 10.0 + 0.08 * x * x + 0.05 * x * y);
    });
    std::int64_t approximated = 0;
    for (double tol : {0.0, 0.01, 0.1, 0.5}) {
        RenderOptions o = testOptions();
        o.max_geometric_error_px = tol;
        const auto res = Renderer(camera, o).render(Scene{{mesh}});
        if (tol == 0.0 && GetParam() != ElementType::Tri3) {
            EXPECT_EQ(res.report.linear_elements + res.report.bilinear_elements, 0);
        }
        EXPECT_LE(res.report.max_error_bound_px, tol);
        approximated += res.report.linear_elements + res.report.bilinear_elements;
        double worst = 0.0;
        int covered = 0;
        for (int v = 0; v < 120; ++v)
            for (int u = 0; u < 160; ++u) {
                const std::size_t p = static_cast<std::size_t>(v) * 160 + u;
                if (res.image.element_id[p] < 0) continue;
                const auto q = camera.project(
                    surfacePoint(mesh, res.image.element_id[p], res.image.parent[2 * p], res.image.parent[2 * p + 1], 0));
                ASSERT_TRUE(q);
                worst = std::max(worst, std::hypot(q->x() - u, q->y() - v));
                ++covered;
            }
        EXPECT_GT(covered, 4000);
        EXPECT_LE(worst, tol + 1e-8) << elementName(GetParam()) << " at tolerance " << tol;
    }
    if (GetParam() != ElementType::Tri3) {
        EXPECT_GT(approximated, 0) << "no element took a tolerance pathway";
    }
}
