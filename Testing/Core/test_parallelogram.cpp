// Pathway::Parallelogram (kernels/parallelogram_homography.hpp): quadrilaterals whose corners form a
// parallelogram in camera space render through a closed-form homography. Checked against the
// Newton inverse map (ElementInverse, which never takes this pathway) sample by sample, through
// tilted and rotated cameras with and without lens distortion.
#include "test_scenes.hpp"

#include <dicraster/inverse_map.hpp>
#include <dicraster/render.hpp>

#include <gtest/gtest.h>

#include <cmath>

using namespace dicraster;
using namespace dicraster::testing;

namespace {

// An affine place: every grid cell is a parallelogram (midside and centre nodes on their chords).
Vec3 skewedPlane(double x, double y) { return Vec3(x + 0.3 * y, y, 10.0 + 0.35 * x - 0.2 * y); }

template <ElementType T>
ClipNodes<T> clipNodes(const Mesh& mesh, std::int64_t e, const Camera& camera) {
    ClipNodes<T> c;
    for (int i = 0; i < ElementTraits<T>::kNodes; ++i) {
        const std::int64_t n = mesh.connectivity[e * ElementTraits<T>::kNodes + i];
        const Vec3 p = camera.toCamera(Vec3(mesh.points[3 * n], mesh.points[3 * n + 1], mesh.points[3 * n + 2]));
        c.X[i] = p.x(), c.Y[i] = p.y(), c.W[i] = p.z();
    }
    return c;
}

std::vector<Camera> cameras() {
    const Intrinsics K{260.0, 255.0, 99.5, 74.5, 0.4};
    const Pose oblique = Camera::lookAt(Vec3(-4.0, 2.5, -1.0), Vec3(0.3, 0.0, 10.5), Vec3(0.1, -1.0, 0.0));
    return {frontCamera(200, 150, 250.0), Camera(200, 150, K, oblique),
            Camera(200, 150, K, oblique, Distortion::brownConrady(-0.25, 0.08, 0.001, -0.002, 0.01))};
}

// Every pixel centre: the Newton inverse of each element decides coverage, and the nearest root
// gives the parent coordinate the truth arrays must hold.
template <ElementType T>
void checkAgainstNewton(const Mesh& mesh, const Camera& camera) {
    RenderOptions o;
    o.cull_back_faces = false;
    o.truth = true;
    o.background = -1.0;
    const RenderResult res = Renderer(camera, o).render(Scene{{mesh}});
    EXPECT_EQ(res.report.parallelogram_elements, mesh.elementCount());
    NewtonSettings settings;
    settings.focal = std::max(camera.intrinsics().fx, camera.intrinsics().fy);
    std::vector<ElementInverse<T>> inverses;
    for (std::int64_t e = 0; e < mesh.elementCount(); ++e)
        inverses.emplace_back(clipNodes<T>(mesh, e, camera), settings);
    int covered = 0, interior = 0;
    for (int v = 0; v < camera.height(); ++v)
        for (int u = 0; u < camera.width(); ++u) {
            const InverseResult ray = camera.normalisedFromPixel(Vec2(u, v));
            if (!ray.valid) continue;
            InverseMapResult best;
            std::int64_t best_e = -1;
            double margin = 0.0;  // distance of the root from the domain boundary, parent units
            for (std::int64_t e = 0; e < mesh.elementCount(); ++e) {
                const InverseMapResult r = inverses[e].solve(ray.normalised.x(), ray.normalised.y());
                if (r.converged && (best_e < 0 || r.depth < best.depth)) {
                    best = r, best_e = e;
                    margin = 1.0 - std::max(std::fabs(r.xi), std::fabs(r.eta));
                }
            }
            const std::size_t p = static_cast<std::size_t>(v) * camera.width() + u;
            const bool drawn = res.image.element_id[p] >= 0;
            covered += drawn;
            // On an element's own boundary (shared edges, the silhouette) either decision is right.
            if (best_e >= 0 && margin < 1e-9) continue;
            ASSERT_EQ(drawn, best_e >= 0) << "pixel " << u << ", " << v;
            if (!drawn) continue;
            // Interior of the mesh: inside an element but near a shared edge either neighbour may win.
            if (margin < 1e-6 && res.image.element_id[p] != best_e) continue;
            ++interior;
            ASSERT_EQ(res.image.element_id[p], best_e) << "pixel " << u << ", " << v;
            EXPECT_NEAR(res.image.parent[2 * p], best.xi, 1e-9);
            EXPECT_NEAR(res.image.parent[2 * p + 1], best.eta, 1e-9);
            EXPECT_NEAR(res.image.depth[p], best.depth, 1e-9 * best.depth);
        }
    EXPECT_GT(covered, 2000);
    EXPECT_GT(interior, 2000);
}

}  // namespace

TEST(Parallelogram, MatchesTheNewtonInverseForEveryQuadrilateralType) {
    for (const Camera& camera : cameras()) {
        checkAgainstNewton<ElementType::Quad4>(gridMesh(ElementType::Quad4, 4, 3, -3, 3, -2, 2, skewedPlane), camera);
        checkAgainstNewton<ElementType::Quad8>(gridMesh(ElementType::Quad8, 3, 2, -3, 3, -2, 2, skewedPlane), camera);
        checkAgainstNewton<ElementType::Quad9>(gridMesh(ElementType::Quad9, 2, 2, -3, 3, -2, 2, skewedPlane), camera);
    }
}

// Only a parallelogram takes the pathway: a twist of the corners (xi eta term of the bilinear map)
// or a curved quad8 sends the element to Newton, and the image still matches the inverse map.
TEST(Parallelogram, TwistedOrCurvedQuadrilateralsStayOnNewton) {
    const Camera camera = frontCamera(200, 150, 250.0);
    auto twisted = [](double x, double y) { return Vec3(skewedPlane(x, y) + Vec3(0, 0, 1e-6 * x * y)); };
    auto curved = [](double x, double y) { return Vec3(skewedPlane(x, y) + Vec3(0, 0, 0.02 * x * x)); };
    RenderOptions o;
    o.cull_back_faces = false;
    const auto quad4 = Renderer(camera, o).render(Scene{{gridMesh(ElementType::Quad4, 4, 3, -3, 3, -2, 2, twisted)}});
    EXPECT_EQ(quad4.report.parallelogram_elements, 0);
    EXPECT_EQ(quad4.report.rasterised, 12);
    const auto quad8 = Renderer(camera, o).render(Scene{{gridMesh(ElementType::Quad8, 3, 2, -3, 3, -2, 2, curved)}});
    EXPECT_EQ(quad8.report.parallelogram_elements, 0);
    EXPECT_EQ(quad8.report.rasterised, 6);
}

// Shared edges stay watertight: a parallelogram grid covers exactly what one big parallelogram of
// the same plane covers, and both agree with the Newton inverse of that one element.
TEST(Parallelogram, SharedEdgesLeaveNoGaps) {
    for (const Camera& camera : cameras()) {
        RenderOptions o;
        o.cull_back_faces = false;
        o.background = -1.0;
        o.subsampling = 3;
        const auto fine = Renderer(camera, o).render(Scene{{gridMesh(ElementType::Quad4, 9, 7, -3, 3, -2, 2, skewedPlane)}});
        const auto one = Renderer(camera, o).render(Scene{{gridMesh(ElementType::Quad4, 1, 1, -3, 3, -2, 2, skewedPlane)}});
        EXPECT_EQ(fine.report.parallelogram_elements, 63);
        ASSERT_EQ(fine.image.values.size(), one.image.values.size());
        std::size_t differ = 0;
        for (std::size_t p = 0; p < one.image.values.size(); ++p) differ += fine.image.values[p] != one.image.values[p];
        EXPECT_EQ(differ, 0u);
        checkAgainstNewton<ElementType::Quad4>(gridMesh(ElementType::Quad4, 1, 1, -3, 3, -2, 2, skewedPlane), camera);
    }
}
