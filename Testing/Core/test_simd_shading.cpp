// The SIMD shading kernels (simd/nodal_shade.cpp: nodal fields and texture coordinates; the table
// forms of simd/texture_cubic_batch.cpp) and the SIMD hull pass (simd/hull_compact.cpp) against the scalar reference kernels
// (RenderOptions::simd = false), for every element type, on a curved, overlapping mesh seen by an
// undistorted camera (the regular sample grid, tri3's SIMD row kernel) and a distorted one.
#include "test_scenes.hpp"

#include <dicraster/render.hpp>
#include <dicraster/texture.hpp>

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <cstring>
#include <memory>
#include <cmath>
#include <random>
#include <string>

namespace dicraster {
namespace {

using testing::frontCamera;
using testing::gridMesh;

// A curved sheet folded over itself in depth order would hide nothing; two sheets at different
// depths overlapping in the image make the winner test (winner == k) matter in the kernels.
// bend = 0: a flat, tilted sheet, whose quadrilaterals take the parallelogram pathway. It is turned
// by 0.1 rad so that its shared edges do not run along the sample lattice: a sample exactly on a
// shared edge is claimed by both neighbours, and which one wins may then differ in the last bit
// (the SIMD targets fuse a * b + c where the scalar reference rounds twice).
Mesh curvedSheet(ElementType type, double z0, double shift, double bend = 1.0) {
    const double c = std::cos(0.1 * (1.0 - bend)), s = std::sin(0.1 * (1.0 - bend));
    return gridMesh(type, 4, 3, -3, 3, -2, 2, [=](double x, double y) {
        const double u = c * x - s * y, v = s * x + c * y;
        return Vec3(u + bend * 0.05 * v * v + shift, v, z0 + bend * (0.15 * u * u - 0.1 * u * v) + (1.0 - bend) * 0.2 * u);
    });
}

std::vector<double> randomValues(std::size_t n, unsigned seed, double lo, double hi) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(lo, hi);
    std::vector<double> v(n);
    for (auto& x : v) x = u(rng);
    return v;
}

void expectSimdMatchesScalar(const Scene& scene, const Camera& camera, double tolerance) {
    RenderOptions o;
    o.threads = 1;
    o.cull_back_faces = false;  // the grid's winding faces away from this camera
    o.subsampling = 2;
    o.truth = true;
    const RenderResult simd = Renderer(camera, o).render(scene);
    o.simd = false;
    const RenderResult scalar = Renderer(camera, o).render(scene);
    ASSERT_EQ(simd.image.values.size(), scalar.image.values.size());
    int covered = 0;
    for (std::size_t p = 0; p < simd.image.values.size(); ++p) {
        ASSERT_NEAR(simd.image.values[p], scalar.image.values[p], tolerance) << "pixel " << p;
        ASSERT_EQ(simd.image.element_id[p], scalar.image.element_id[p]) << "pixel " << p;
        ASSERT_EQ(simd.image.mesh_id[p], scalar.image.mesh_id[p]) << "pixel " << p;
        covered += simd.image.element_id[p] >= 0;
    }
    EXPECT_GT(covered, 4000);
    // The SIMD hull pass (simd/hull_compact.cpp) hands Newton the same candidates as the scalar one.
    EXPECT_EQ(simd.report.samples_tested, scalar.report.samples_tested);
    // Both meshes are visible somewhere: the winner test was exercised.
    int far = 0;
    for (auto m : simd.image.mesh_id) far += m == 1;
    EXPECT_GT(far, 200);
}

class SimdShading : public ::testing::TestWithParam<ElementType> {};

TEST_P(SimdShading, NodalFieldAgreesWithScalar) {
    for (const Camera& camera : {frontCamera(160, 120, 150.0), frontCamera(160, 120, 150.0, Distortion::brownConrady(-0.08, 0.02, 0.0, 0.0))})
    for (const double bend : {1.0, 0.0}) {
        Scene scene;
        for (int m = 0; m < 2; ++m) {
            Mesh mesh = curvedSheet(GetParam(), 10.0 + 2.0 * m, 1.5 * m, bend);
            // An arbitrary field per node (not a polynomial the elements reproduce): every shape
            // function's weight shows in the result.
            mesh.shader = NodalShader{1, randomValues(mesh.points.size() / 3, 7 + m, -50.0, 150.0)};
            scene.meshes.push_back(std::move(mesh));
        }
        SCOPED_TRACE(::testing::Message() << "bend " << bend);
        expectSimdMatchesScalar(scene, camera, 1e-12);
    }
}

TEST_P(SimdShading, TextureCoordinatesAndTableKernelsAgreeWithScalar) {
    const auto texture = std::make_shared<const Texture>(64, 48, 1, randomValues(64 * 48, 3, 0.0, 255.0));
    for (auto ev : {KernelEvaluation::Direct, KernelEvaluation::Lookup, KernelEvaluation::LookupLerp}) {
        for (auto kernel : {TextureKernel::CatmullRom, TextureKernel::CubicBSpline, TextureKernel::Lanczos3}) {
            Scene scene;
            for (int m = 0; m < 2; ++m) {
                Mesh mesh = curvedSheet(GetParam(), 10.0 + 2.0 * m, 1.5 * m);
                TextureShader t;
                t.texture = texture;
                t.kernel = kernel;
                t.evaluation = ev;
                // uv in (-0.05, 1.05): the batch's interior path and the border fallback both run.
                for (std::size_t i = 0; i < mesh.points.size(); i += 3)
                    t.uv.insert(t.uv.end(), {(mesh.points[i] + 3.0) / 6.0 * 1.1 - 0.05, (mesh.points[i + 1] + 2.0) / 4.0 * 1.1 - 0.05});
                mesh.shader = std::move(t);
                scene.meshes.push_back(std::move(mesh));
            }
            SCOPED_TRACE(::testing::Message() << "kernel " << static_cast<int>(kernel) << " evaluation " << static_cast<int>(ev));
            expectSimdMatchesScalar(scene, frontCamera(160, 120, 150.0), 1e-12 * 255.0);
        }
    }
}

// Determinism across SIMD widths: the images of every element type, nodal and texture shading
// (direct and LUT-lerp), curved and flat sheets, undistorted and distorted cameras, rendered with
// Highway's dispatch restricted to `wide` and to `narrow` (restrictSimdTarget). `exact(type,
// shading)` says which cases must agree in every bit; the others within `tolerance` (relative).
template <class Exact>
void expectTargetsAgree(const char* wide, const char* narrow, Exact exact, double tolerance) {
    const auto texture = std::make_shared<const Texture>(64, 48, 1, randomValues(64 * 48, 3, 0.0, 255.0));
    int exact_cases = 0, close_cases = 0;
    for (ElementType type : {ElementType::Tri3, ElementType::Tri6, ElementType::Quad4, ElementType::Quad8,
                             ElementType::Quad9}) {
        for (int shading = 0; shading < 6; ++shading) {  // 3-5: the flat sheets
            Scene scene;
            for (int m = 0; m < 2; ++m) {
                Mesh mesh = curvedSheet(type, 10.0 + 2.0 * m, 1.5 * m, shading < 3 ? 1.0 : 0.0);
                if (shading % 3 == 0) {
                    mesh.shader = NodalShader{1, randomValues(mesh.points.size() / 3, 7 + m, -50.0, 150.0)};
                } else {
                    TextureShader t;
                    t.texture = texture;
                    t.evaluation = shading % 3 == 1 ? KernelEvaluation::Direct : KernelEvaluation::LookupLerp;
                    for (std::size_t i = 0; i < mesh.points.size(); i += 3)
                        t.uv.insert(t.uv.end(), {(mesh.points[i] + 3.0) / 6.0, (mesh.points[i + 1] + 2.0) / 4.0});
                    mesh.shader = std::move(t);
                }
                scene.meshes.push_back(std::move(mesh));
            }
            const bool bits = exact(type, shading);
            (bits ? exact_cases : close_cases) += 1;
            for (const Camera& camera : {frontCamera(160, 120, 150.0),
                                         frontCamera(160, 120, 150.0, Distortion::brownConrady(-0.08, 0.02, 0.0, 0.0))}) {
                RenderOptions o;
                o.threads = 1;
                o.subsampling = 2;
                o.cull_back_faces = false;
                PixelValues images[2];
                std::string names[2];
                for (int k = 0; k < 2; ++k) {
                    restrictSimdTarget(k == 0 ? wide : narrow);
                    names[k] = activeSimdTarget();
                    images[k] = Renderer(camera, o).render(scene).image.values;
                }
                restrictSimdTarget("");
                ASSERT_NE(names[0], names[1]);
                ASSERT_EQ(images[0].size(), images[1].size());
                int covered = 0;
                for (std::size_t p = 0; p < images[0].size(); ++p) {
                    covered += images[0][p] != 0.0;
                    if (bits)
                        ASSERT_EQ(std::memcmp(&images[0][p], &images[1][p], sizeof(double)), 0)
                            << names[0] << " vs " << names[1] << ", type " << static_cast<int>(type) << " shading "
                            << shading << " pixel " << p << ": " << images[0][p] << " vs " << images[1][p];
                    else
                        ASSERT_NEAR(images[0][p], images[1][p], tolerance * (1.0 + std::fabs(images[0][p])))
                            << names[0] << " vs " << names[1] << ", type " << static_cast<int>(type) << " shading "
                            << shading << " pixel " << p;
                }
                ASSERT_GT(covered, 1000) << "the sheets must fill much of the image";
            }
        }
    }
    EXPECT_GT(exact_cases, 0);
    (void)close_cases;
}

bool hasTargets(std::int64_t a, std::int64_t b) {
    const std::int64_t supported = hwy::SupportedTargets() & HWY_TARGETS;
    return (supported & a) && (supported & b);
}

// AVX2 and AVX-512 both fuse multiply-adds, and every kernel does the same IEEE operations per
// lane whatever the lane count (the texture stencil is four lanes wide on both): the same bits
// in every case.
TEST(SimdTargets, Avx2AndAvx512GiveTheSameBits) {
    if (!hasTargets(HWY_AVX3, HWY_AVX2)) GTEST_SKIP() << "needs a CPU with AVX2 and AVX-512";
    expectTargetsAgree("avx3", "avx2", [](ElementType, int) { return true; }, 0.0);
}

// SSE4 has no fused multiply-add (Highway's MulAdd is a multiply and an add there) and its two
// lanes leave the four-tap texture stencil to the scalar reference. The kernels without a fused
// multiply-add (Core is built with -ffp-contract=off, so none is fused behind the code's back),
// tri3's and the parallelogram's cover and the nodal shading, give the same bits: the tri3
// elements and the flat sheets (whose tri6 take the tri3 kernel, whose quadrilaterals the
// parallelogram's) with nodal shading. Newton's root (curved elements, MulAdd) and the texture
// stencil differ in the last bits: within 1e-9 relative. This test fails without -ffp-contract=off.
TEST(SimdTargets, Avx2AndSse4GiveTheSameBitsWithoutFusedMultiplyAdds) {
    if (!hasTargets(HWY_AVX2, HWY_SSE4)) GTEST_SKIP() << "needs a CPU with AVX2 and SSE4";
    const auto exact = [](ElementType type, int shading) {
        const bool flat = shading >= 3, nodal = shading % 3 == 0;
        return nodal && (type == ElementType::Tri3 || flat);
    };
    expectTargetsAgree("avx2", "sse4", exact, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Core, SimdShading,
                         ::testing::Values(ElementType::Tri3, ElementType::Tri6, ElementType::Quad4, ElementType::Quad8,
                                           ElementType::Quad9));

}  // namespace
}  // namespace dicraster
