// tri3 coverage against an independent sample mask: each sub-sample counts as covered when it lies
// inside the triangle's projection by an orientation test computed here in long double. The
// raster loop narrows each triangle's work to the rows' inside intervals and the tiles it can
// reach (kernels/tri3_edge_function.hpp); a sample lost to that narrowing, or a tile it wrongly
// skips, shows up here as a pixel whose covered fraction is short.
#include "test_scenes.hpp"

#include <dicraster/render.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace dicraster;
using dicraster::testing::frontCamera;

namespace {

struct Projected {
    long double u[3], v[3];
};

// Signed distance (pixels) of (x, y) inside edge (a, b) of a triangle ordered `sign`.
long double edgeDistance(const Projected& t, int a, int b, long double x, long double y, long double sign) {
    const long double ex = t.u[b] - t.u[a], ey = t.v[b] - t.v[a];
    return sign * (ex * (y - t.v[a]) - ey * (x - t.u[a])) / std::hypot(ex, ey);
}

struct Case {
    Mesh mesh;
    std::vector<Projected> triangles;
};

// Triangles with vertices anywhere in and around the sensor at depths 4-16 (so tilted, drawn in
// perspective), in both windings, including slivers whose third vertex is almost on an edge.
Case randomTriangles(const Camera& cam, int count, std::mt19937& rng) {
    const auto& K = cam.intrinsics();
    std::uniform_real_distribution<double> px(-0.4 * cam.width(), 1.4 * cam.width()),
        py(-0.4 * cam.height(), 1.4 * cam.height()), depth(4.0, 16.0), unit(0.0, 1.0);
    Case c;
    c.mesh.type = ElementType::Tri3;
    NodalShader shader;
    for (int e = 0; e < count; ++e) {
        double u[3], v[3];
        for (int i = 0; i < 3; ++i) u[i] = px(rng), v[i] = py(rng);
        if (e % 4 == 3) {  // a sliver: the third vertex 0.01-0.3 px off the first edge's line
            const double t = unit(rng), off = 0.01 + 0.29 * unit(rng);
            const double ex = u[1] - u[0], ey = v[1] - v[0], len = std::hypot(ex, ey);
            u[2] = u[0] + t * ex - off * ey / len, v[2] = v[0] + t * ey + off * ex / len;
        }
        Projected p{};
        for (int i = 0; i < 3; ++i) {
            const double z = depth(rng);
            c.mesh.points.insert(c.mesh.points.end(), {(u[i] - K.cx) / K.fx * z, (v[i] - K.cy) / K.fy * z, z});
            c.mesh.connectivity.push_back(3 * e + i);
            shader.values.push_back(1.0);
            p.u[i] = u[i], p.v[i] = v[i];
        }
        c.triangles.push_back(p);
    }
    c.mesh.shader = shader;
    return c;
}

}  // namespace

TEST(Tri3Coverage, EachPixelIsItsCoveredSubSampleFraction) {
    const Camera cam = frontCamera(257, 193, 300.0);
    std::mt19937 rng(20261213);
    int checked = 0, partial = 0;
    for (int trial = 0; trial < 12; ++trial) {
        // One triangle a scene: a pixel's value is then its covered fraction, whatever the depths.
        const Case c = randomTriangles(cam, 1, rng);
        const Projected& t = c.triangles[0];
        const long double area = (t.u[1] - t.u[0]) * (t.v[2] - t.v[0]) - (t.u[2] - t.u[0]) * (t.v[1] - t.v[0]);
        const long double sign = area > 0 ? 1.0L : -1.0L;
        for (const int S : {1, 3}) {
            for (const int tile : {0, 7}) {
                for (const bool simd : {true, false}) {
                    RenderOptions o;
                    o.cull_back_faces = false;
                    o.background = 0.0;
                    o.subsampling = S;
                    o.tile_size = tile;
                    o.simd = simd;
                    const Image im = Renderer(cam, o).render(Scene{{c.mesh}}).image;
                    for (int row = 0; row < cam.height(); ++row)
                        for (int col = 0; col < cam.width(); ++col) {
                            int inside = 0;
                            bool ambiguous = false;
                            for (int b = 0; b < S; ++b)
                                for (int a = 0; a < S; ++a) {
                                    const long double x = col + (a + 0.5L) / S - 0.5L, y = row + (b + 0.5L) / S - 0.5L;
                                    long double margin = edgeDistance(t, 0, 1, x, y, sign);
                                    margin = std::min(margin, edgeDistance(t, 1, 2, x, y, sign));
                                    margin = std::min(margin, edgeDistance(t, 2, 0, x, y, sign));
                                    ambiguous = ambiguous || std::fabs(margin) < 1e-6L;
                                    inside += margin > 0;
                                }
                            if (ambiguous) continue;
                            ++checked;
                            partial += inside > 0 && inside < S * S;
                            ASSERT_NEAR(im.at(row, col), static_cast<double>(inside) / (S * S), 1e-12)
                                << "trial " << trial << " S " << S << " tile " << tile << " simd " << simd
                                << " pixel (" << col << ", " << row << ")";
                        }
                }
            }
        }
    }
    EXPECT_GT(checked, 12 * 8 * 257 * 193 * 9 / 10);
    EXPECT_GT(partial, 1000);  // the edges were crossed, not just the insides
}

// Many triangles at once, overlapping: the nearest wins each sample. Against the same mask with
// the nearest triangle found here from the depth of its plane along the sample's ray.
TEST(Tri3Coverage, OverlappingTrianglesShowTheNearestAtEachPixel) {
    const Camera cam = frontCamera(211, 157, 250.0);
    const auto& K = cam.intrinsics();
    std::mt19937 rng(7);
    const Case c = randomTriangles(cam, 40, rng);
    Mesh mesh = c.mesh;
    NodalShader shader;
    for (int e = 0; e < 40; ++e) shader.values.insert(shader.values.end(), 3, 1.0 + e);
    mesh.shader = shader;
    RenderOptions o;
    o.cull_back_faces = false;
    o.background = 0.0;
    const Image im = Renderer(cam, o).render(Scene{{mesh}}).image;
    int checked = 0;
    for (int row = 0; row < cam.height(); ++row)
        for (int col = 0; col < cam.width(); ++col) {
            long double best = INFINITY, second = INFINITY;
            int winner = -1;
            bool ambiguous = false;
            for (int e = 0; e < 40; ++e) {
                const Projected& t = c.triangles[e];
                const long double area =
                    (t.u[1] - t.u[0]) * (t.v[2] - t.v[0]) - (t.u[2] - t.u[0]) * (t.v[1] - t.v[0]);
                const long double sign = area > 0 ? 1.0L : -1.0L;
                long double margin = edgeDistance(t, 0, 1, col, row, sign);
                margin = std::min(margin, edgeDistance(t, 1, 2, col, row, sign));
                margin = std::min(margin, edgeDistance(t, 2, 0, col, row, sign));
                ambiguous = ambiguous || std::fabs(margin) < 1e-6L;
                if (margin <= 0) continue;
                // Depth of the triangle's plane along the ray through the pixel centre.
                const double* p = &mesh.points[9 * e];
                const long double ax = p[3] - p[0], ay = p[4] - p[1], az = p[5] - p[2];
                const long double bx = p[6] - p[0], by = p[7] - p[1], bz = p[8] - p[2];
                const long double nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
                const long double dx = (col - K.cx) / K.fx, dy = (row - K.cy) / K.fy;
                const long double z = (nx * p[0] + ny * p[1] + nz * p[2]) / (nx * dx + ny * dy + nz);
                if (z < best) second = best, best = z, winner = e;
                else second = std::min(second, z);
            }
            if (ambiguous || (winner >= 0 && second - best < 1e-9L * best)) continue;
            ++checked;
            ASSERT_NEAR(im.at(row, col), winner < 0 ? 0.0 : 1.0 + winner, 1e-9) << "pixel (" << col << ", " << row << ")";
        }
    EXPECT_GT(checked, 211 * 157 * 9 / 10);
}
