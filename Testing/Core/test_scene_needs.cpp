// "model only what a scene needs": the shortcuts that skip work a scene does not need
// must not change a bit of the output. The references are the same renders with the shortcut off:
// the depth test in every tile (DepthTest::Always), every frame's geometry prepared afresh
// (Renderer::render per frame).
#include "test_scenes.hpp"

#include <dicraster/render.hpp>

#include <gtest/gtest.h>
#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>

using namespace dicraster;
using dicraster::testing::frontCamera;
using dicraster::testing::gridMesh;

namespace {

template <class T, class A>
bool sameBits(const std::vector<T, A>& a, const std::vector<T, A>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expectSameImage(const Image& a, const Image& b, const std::string& what) {
    EXPECT_TRUE(sameBits(a.values, b.values)) << what << ": values";
    EXPECT_TRUE(sameBits(a.depth, b.depth)) << what << ": depth";
    EXPECT_TRUE(sameBits(a.mesh_id, b.mesh_id)) << what << ": mesh_id";
    EXPECT_TRUE(sameBits(a.element_id, b.element_id)) << what << ": element_id";
    EXPECT_TRUE(sameBits(a.parent, b.parent)) << what << ": parent";
}

void nodal(Mesh& mesh, double scale) {
    NodalShader s;
    for (std::size_t i = 0; i < mesh.points.size(); i += 3)
        s.values.push_back(scale * (2.0 * mesh.points[i] - mesh.points[i + 1]) + mesh.points[i + 2]);
    mesh.shader = s;
}

void textured(Mesh& mesh, double x0, double x1, double y0, double y1) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> grey(0.0, 255.0);
    std::vector<double> texels(32 * 24);
    for (auto& t : texels) t = grey(rng);
    TextureShader s;
    s.texture = std::make_shared<Texture>(32, 24, 1, texels);
    s.kernel = TextureKernel::CatmullRom;
    for (std::size_t i = 0; i < mesh.points.size(); i += 3)
        s.uv.insert(s.uv.end(), {(mesh.points[i] - x0) / (x1 - x0), (mesh.points[i + 1] - y0) / (y1 - y0)});
    mesh.shader = s;
}

// Small separate elements, a few pixels each and apart: several share a tile without their
// sample boxes meeting (the depth test is dropped there), others do meet (it stays).
Scene scattered(ElementType type) {
    Scene scene;
    for (int j = 0; j < 5; ++j)
        for (int i = 0; i < 7; ++i) {
            const double x = -3.0 + i * 0.9 + 0.13 * j, y = -2.0 + j * 0.85;
            const double size = (i + j) % 3 == 0 ? 0.7 : 0.25;
            Mesh m = gridMesh(type, 1, 1, x, x + size, y, y + size, [&](double u, double v) {
                return Vec3(u, v, 10.0 + 0.05 * u * u + 0.1 * i);
            });
            nodal(m, 1.0 + j);
            scene.meshes.push_back(std::move(m));
        }
    return scene;
}

// Scenes that reach every pathway: one element larger than the tiles (bins of one), a curved
// textured patch, scattered elements, two overlapping planes in both scene orders, an element
// crossing the camera plane (Cells, Homogeneous).
std::vector<std::pair<std::string, Scene>> pathwayScenes(ElementType type) {
    std::vector<std::pair<std::string, Scene>> scenes;
    Mesh big = gridMesh(type, 1, 1, -4, 4, -3, 3, [](double x, double y) { return Vec3(x, y, 9.0 + 0.2 * x + 0.1 * y); });
    nodal(big, 1.0);
    scenes.emplace_back("one element", Scene{{big}});
    Mesh curved = gridMesh(type, 3, 2, -3, 3, -2, 2, [](double x, double y) {
        return Vec3(x + 0.05 * y * y, y, 10.0 + 0.15 * x * x - 0.1 * x * y);
    });
    textured(curved, -3, 3, -2, 2);
    scenes.emplace_back("curved texture", Scene{{curved}});
    scenes.emplace_back("scattered", scattered(type));
    Mesh front = gridMesh(type, 2, 2, -2, 2, -2, 2, [](double x, double y) { return Vec3(x, y, 9.0 + 0.1 * x); });
    Mesh rear = gridMesh(type, 2, 1, -1, 3, -1.5, 1.5, [](double x, double y) { return Vec3(x, y, 11.0 - 0.1 * y); });
    nodal(front, 1.0);
    nodal(rear, -2.0);
    scenes.emplace_back("front, rear", Scene{{front, rear}});
    scenes.emplace_back("rear, front", Scene{{rear, front}});
    Mesh crossing = gridMesh(type, 2, 2, -6, 6, -6, 6, [](double x, double y) { return Vec3(x, y, 2.0 + x); });
    nodal(crossing, 0.5);
    scenes.emplace_back("camera plane", Scene{{crossing}});
    return scenes;
}

class EveryElementType : public ::testing::TestWithParam<ElementType> {};

}  // namespace

// The depth test is dropped only where it cannot decide anything: with it forced on in every tile
// the images, truth arrays and reports are the same, for every pathway (with and without the
// geometric tolerance), shading kind, tile size, sub-sampling, SIMD and scalar kernels, and a
// distorted camera (whose tiles' overlaps are whole tiles).
TEST_P(EveryElementType, DepthTestIsDroppedOnlyWhereItDecidesNothing) {
    const std::vector<Camera> cameras{frontCamera(72, 56, 60.0),
                                      frontCamera(64, 48, 55.0, Distortion::brownConrady(-0.08, 0.01, 0.0, 0.0))};
    struct Kernels {
        bool simd, truth;
    };
    int renders = 0;
    for (const auto& [name, scene] : pathwayScenes(GetParam()))
        for (std::size_t c = 0; c < cameras.size(); ++c)
            for (double tolerance : {0.0, 0.3})
                for (int tile : {1, 5, 16, 0})
                    for (int S : {1, 2})
                        for (Kernels k : {Kernels{true, true}, Kernels{false, true}, Kernels{true, false}}) {
                            RenderOptions o;
                            o.cull_back_faces = false;  // gridMesh's elements face away from these cameras
                            o.background = -1.0;
                            o.max_geometric_error_px = tolerance;
                            o.tile_size = tile;
                            o.subsampling = S;
                            o.simd = k.simd;
                            o.truth = k.truth;
                            o.depth_test = DepthTest::Always;
                            const RenderResult always = Renderer(cameras[c], o).render(scene);
                            o.depth_test = DepthTest::Automatic;
                            const RenderResult automatic = Renderer(cameras[c], o).render(scene);
                            const std::string what = name + ", camera " + std::to_string(c) + ", tolerance " +
                                                     std::to_string(tolerance) + ", tile " + std::to_string(tile) +
                                                     ", S " + std::to_string(S) + (k.simd ? ", SIMD" : ", scalar") +
                                                     (k.truth ? ", truth" : "");
                            expectSameImage(always.image, automatic.image, what);
                            const auto drawn = std::count_if(always.image.values.begin(), always.image.values.end(),
                                                             [](double v) { return v != -1.0; });
                            EXPECT_GT(drawn, 100) << what;
                            EXPECT_EQ(always.report.samples_tested, automatic.report.samples_tested) << what;
                            ++renders;
                            if (::testing::Test::HasFailure()) return;
                        }
    EXPECT_EQ(renders, 6 * 2 * 2 * 4 * 2 * 3);
}

INSTANTIATE_TEST_SUITE_P(Core, EveryElementType,
                         ::testing::Values(ElementType::Tri3, ElementType::Tri6, ElementType::Quad4, ElementType::Quad8,
                                           ElementType::Quad9),
                         [](const auto& info) { return std::string(elementName(info.param)); });

// A static mesh is prepared once per camera in renderFrames and shared by every frame's render;
// each image, truth array and report equals a render that prepares the frame afresh. The static
// background holds a back-facing and an inadmissible element, so the reused report must replay its
// counts and keep inadmissible_elements in scene order between the animated meshes' (the meshes
// face the camera: y is mirrored).
TEST(SceneNeeds, StaticMeshesPreparedOnceMatchFreshFrames) {
    Mesh specimen = gridMesh(ElementType::Quad8, 3, 2, -2, 2, -1.5, 1.5, [](double x, double y) {
        return Vec3(x, -y, 9.0 + 0.05 * x * x);
    });
    textured(specimen, -2, 2, -1.5, 1.5);
    specimen.displacements.resize(5);
    for (int f = 0; f < 5; ++f) {
        auto& d = specimen.displacements[f];
        d.assign(specimen.points.size(), 0.0);
        for (std::size_t i = 0; i < d.size(); i += 3) d[i] = 0.02 * f * specimen.points[i + 1];
    }
    Mesh background = gridMesh(ElementType::Quad9, 6, 4, -4, 4, -3, 3, [](double x, double y) {
        return Vec3(x, -y, 12.0 + 0.1 * x * x);
    });
    nodal(background, 3.0);
    // Element 5 faces away (reversed node order); element 2's bottom midside node, pushed to 93 % of
    // the element's height, folds it over (as in test_render's InadmissibleElements test).
    auto* conn = background.connectivity.data();
    std::swap(conn[5 * 9 + 1], conn[5 * 9 + 3]);
    std::swap(conn[5 * 9 + 4], conn[5 * 9 + 7]);
    std::swap(conn[5 * 9 + 5], conn[5 * 9 + 6]);
    background.points[3 * conn[2 * 9 + 4] + 1] -= 1.4;
    Mesh marker = gridMesh(ElementType::Tri6, 2, 1, 1.5, 3.5, 1.0, 2.0, [](double x, double y) {
        return Vec3(x, -y, 8.5 + 0.1 * y * y);
    });
    nodal(marker, -1.0);
    marker.displacements.assign(5, std::vector<double>(marker.points.size(), 0.0));
    for (int f = 0; f < 5; ++f)
        for (std::size_t i = 2; i < marker.points.size(); i += 3) marker.displacements[f][i] = -0.1 * f;
    const Scene scene{{specimen, background, marker}};
    const std::vector<Camera> cameras{frontCamera(80, 60, 60.0),
                                      frontCamera(70, 50, 50.0, Distortion::brownConrady(0.05, 0.0, 0.0, 0.0))};
    RenderOptions o;
    o.truth = true;
    o.threads = 2;
    o.background = -1.0;
    int jobs = 0;
    std::int64_t back_facing = 0, inadmissible = 0;
    renderFrames(scene, cameras, o, [&](int f, int c, RenderResult&& r) {
        const RenderResult fresh = Renderer(cameras[c], o).render(scene, f);
        const std::string what = "frame " + std::to_string(f) + ", camera " + std::to_string(c);
        expectSameImage(fresh.image, r.image, what);
        const RenderReport &a = fresh.report, &b = r.report;
        EXPECT_EQ(a.elements, b.elements) << what;
        EXPECT_EQ(a.behind_camera, b.behind_camera) << what;
        EXPECT_EQ(a.back_facing, b.back_facing) << what;
        EXPECT_EQ(a.off_sensor, b.off_sensor) << what;
        EXPECT_EQ(a.degenerate, b.degenerate) << what;
        EXPECT_EQ(a.rasterised, b.rasterised) << what;
        EXPECT_EQ(a.tile_overlaps, b.tile_overlaps) << what;
        EXPECT_EQ(a.samples_tested, b.samples_tested) << what;
        EXPECT_EQ(a.linear_elements, b.linear_elements) << what;
        EXPECT_EQ(a.bilinear_elements, b.bilinear_elements) << what;
        EXPECT_EQ(a.subdivided_elements, b.subdivided_elements) << what;
        ASSERT_EQ(a.inadmissible_elements.size(), b.inadmissible_elements.size()) << what;
        for (std::size_t i = 0; i < a.inadmissible_elements.size(); ++i) {
            EXPECT_EQ(a.inadmissible_elements[i].mesh, b.inadmissible_elements[i].mesh) << what;
            EXPECT_EQ(a.inadmissible_elements[i].element, b.inadmissible_elements[i].element) << what;
        }
        back_facing += b.back_facing;
        inadmissible += b.inadmissible;
        ++jobs;
    });
    EXPECT_EQ(jobs, 5 * 2);
    EXPECT_EQ(back_facing, 5 * 2) << "the background's reversed element is culled in every job";
    EXPECT_EQ(inadmissible, 5 * 2) << "the background's folded element is reported in every job";
}

// Eq. 37 with shared static geometry: the static mesh's prepared elements are held once per camera,
// so more jobs in flight cost only the animated meshes' share and the bins.
TEST(SceneNeeds, MemoryEstimateCountsStaticMeshesOncePerCamera) {
    Mesh specimen = gridMesh(ElementType::Quad4, 2, 2, -1, 1, -1, 1, [](double x, double y) { return Vec3(x, y, 5.0); });
    specimen.displacements.assign(6, std::vector<double>(specimen.points.size(), 0.0));
    const Mesh fixture = gridMesh(ElementType::Quad9, 40, 40, -3, 3, -3, 3, [](double x, double y) { return Vec3(x, y, 6.0); });
    Mesh moving_fixture = fixture;
    moving_fixture.displacements.assign(6, std::vector<double>(fixture.points.size(), 0.0));
    const std::vector<Camera> cameras{frontCamera(100, 80, 80.0), frontCamera(100, 80, 80.0)};
    RenderOptions o;
    o.threads = 2;
    auto geometry = [&](const Mesh& f, int in_flight) {
        return estimateMemory(Scene{{specimen, f}}, cameras, o, false, in_flight).geometry;
    };
    const std::size_t displacement_bytes = 6 * fixture.points.size() * sizeof(double);
    // Sharing saves the fixture's prepared copy in every job beyond the two cameras' copies.
    EXPECT_LT(geometry(fixture, 8) + displacement_bytes, geometry(moving_fixture, 8));
    EXPECT_LT(geometry(fixture, 8) - geometry(fixture, 1), geometry(moving_fixture, 8) - geometry(moving_fixture, 1));
    // A geometric tolerance may store k-fold subdivision vertices per element: more memory.
    RenderOptions tolerant = o;
    tolerant.max_geometric_error_px = 0.1;
    EXPECT_GT(estimateMemory(Scene{{specimen, fixture}}, cameras, tolerant, false, 8).geometry, geometry(fixture, 8));
}

// GeometryCache, as the VTK filter uses it: every call gets a newly built scene (new arrays, a new
// texture object), one frame each. A fixture that stays the same is prepared into the cache on its
// second call and reused from the third, with images bit-identical to renders without the cache,
// also after the scene it was copied from is gone; a mesh that changes is never reused, and a
// change of content or camera prepares it again.
TEST(SceneNeeds, GeometryCacheReusesWhatStaysTheSame) {
    auto build = [](int step, double fixture_shift) {
        Mesh specimen = gridMesh(ElementType::Quad8, 3, 2, -2, 2, -1.5, 1.5, [&](double x, double y) {
            return Vec3(x * (1.0 + 0.01 * step), -y, 9.0 + 0.05 * x * x);
        });
        textured(specimen, -2, 2, -1.5, 1.5);  // a new Texture object every call, same texels
        Mesh fixture = gridMesh(ElementType::Quad9, 5, 3, -4, 4, -3, 3, [&](double x, double y) {
            return Vec3(x + fixture_shift, -y, 12.0 + 0.1 * x * x);
        });
        AnalyticShader a;
        a.function = AnalyticFunction::Sinusoidal;
        a.parameters = {0.5, 0.3, 2.0, 1.0, 0.2, 0.0};
        fixture.shader = a;  // the prepared record points at it: the cache must hold its own copy
        Mesh plate = gridMesh(ElementType::Tri3, 2, 2, 2.5, 3.5, 1.0, 2.0, [](double x, double y) {
            return Vec3(x, -y, 8.0);
        });
        textured(plate, 2.5, 3.5, 1.0, 2.0);
        plate.displacements.assign(1, std::vector<double>(plate.points.size(), 0.0));  // the same every step
        return Scene{{specimen, fixture, plate}};
    };
    const Camera camera = frontCamera(80, 60, 60.0, Distortion::brownConrady(0.04, 0.0, 0.0, 0.0));
    RenderOptions o;
    o.truth = true;
    o.threads = 2;
    const Renderer renderer(camera, o);
    GeometryCache cache;
    std::int64_t reused = 0;
    for (int step = 0; step < 5; ++step) {
        const double shift = step == 3 ? 0.25 : 0.0;  // the fixture moves once, then comes back
        RenderResult cached;
        {
            const Scene scene = build(step, shift);
            cached = renderer.render(scene, 0, {}, cache);
        }
        const RenderResult fresh = renderer.render(build(step, shift), 0);
        expectSameImage(fresh.image, cached.image, "step " + std::to_string(step));
        EXPECT_EQ(fresh.report.elements, cached.report.elements);
        EXPECT_EQ(fresh.report.rasterised, cached.report.rasterised);
        EXPECT_EQ(fresh.report.samples_tested, cached.report.samples_tested);
        // fixture and plate: copied on step 1, reused on step 2; step 3 moves the fixture (the plate
        // is reused), step 4 moves it back (a new fingerprint: prepared without keeping it).
        const std::int64_t expected[5] = {0, 0, 2, 1, 1};
        EXPECT_EQ(cache.reused() - reused, expected[step]) << "step " << step;
        reused = cache.reused();
    }
    EXPECT_EQ(cache.prepared(), 2);
    // Another camera drops what the cache held.
    const Renderer other(frontCamera(80, 60, 61.0), o);
    const Scene scene = build(0, 0.0);
    expectSameImage(other.render(scene, 0).image, other.render(scene, 0, {}, cache).image, "other camera");
    EXPECT_EQ(cache.reused(), reused);
}

// GeometryCache::bytes() (what the VTK filter adds to its memory estimate) against the heap the
// cache really holds: glibc's count of allocated bytes before and after the render that fills it
// (the first render through it only takes fingerprints). One thread, so that every allocation of
// the render is in the calling thread's arena, the one mallinfo2 reports.
TEST(SceneNeeds, GeometryCacheBytesAreTheHeapItHolds) {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    GTEST_SKIP() << "a sanitizer's allocator replaces glibc's, whose count mallinfo2 reports";
#endif
    auto build = [] {
        Mesh fixture = gridMesh(ElementType::Quad8, 40, 30, -4, 4, -3, 3, [](double x, double y) {
            return Vec3(x, -y, 12.0 + 0.1 * x * x);
        });
        nodal(fixture, 1.0);
        return Scene{{fixture}};
    };
    RenderOptions o;
    o.threads = 1;
    const Renderer renderer(frontCamera(320, 240, 200.0), o);
    GeometryCache cache;
    renderer.render(build(), 0, {}, cache);
    EXPECT_EQ(cache.prepared(), 0);  // fingerprints only
    const std::size_t empty = cache.bytes();
    auto heap = [] {
        const struct mallinfo2 m = mallinfo2();
        return static_cast<double>(m.uordblks + m.hblkhd);
    };
    const double before = heap();
    {
        const Scene scene = build();
        const RenderResult kept = renderer.render(scene, 0, {}, cache);
        EXPECT_GT(kept.report.rasterised, 1000);
    }
    const double held = heap() - before;
    ASSERT_EQ(cache.prepared(), 1);
    const double bytes = static_cast<double>(cache.bytes() - empty);
    EXPECT_GT(held, 1e6);  // 1200 quad8 elements: the record alone is about a megabyte
    EXPECT_NEAR(bytes, held, 0.05 * held) << "bytes() " << bytes << ", heap held " << held;
}
