// The fill rule (Core/src/kernels/fill_rule.hpp): a sample exactly on an element's boundary belongs
// to the element on one side of it only. Checked on exact scenes whose edges pass through sample
// centres (every coordinate below is exactly representable, and the camera maps world units to
// whole pixels exactly), so that the expected coverage is known by counting, not computed:
//  - pixel-aligned plates of one-pixel cells cover exactly their area (10 000 pixels for 100 x 100
//    cells), for every element type, at S = 1 and S = 3 (whose sub-samples also sit on the edges);
//  - every sample inside a tiling is taken exactly once: the elements are rendered in groups that
//    share no edge or vertex, and the groups' coverages must add up to one inside the plate and
//    to zero outside; with straight and with curved shared edges (quadratic edges through sample
//    centres, including a point where the tangent is horizontal) and through a distorted camera,
//    whose expected footprint comes from the camera's own inverse model, sample by sample.
#include "test_scenes.hpp"

#include <dicraster/render.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace dicraster;
using dicraster::testing::frontCamera;
using dicraster::testing::gridMesh;

namespace {

constexpr ElementType kTypes[] = {ElementType::Tri3, ElementType::Tri6, ElementType::Quad4, ElementType::Quad8,
                                  ElementType::Quad9};

std::string name(ElementType t) {
    switch (t) {
        case ElementType::Tri3: return "tri3";
        case ElementType::Tri6: return "tri6";
        case ElementType::Quad4: return "quad4";
        case ElementType::Quad8: return "quad8";
        case ElementType::Quad9: return "quad9";
    }
    return "?";
}

// A camera of fx = fy = 1000 looking along +z at a plate at z = 1000: world (X, Y) lands on the
// ideal pixel (X + cx, Y + cy) exactly (cx, cy are half-integers, the products and quotients exact).
constexpr double kDepth = 1000.0, kFocal = 1000.0;

Camera plateCamera(int w, int h, Distortion d = {}) { return frontCamera(w, h, kFocal, std::move(d)); }

// The plate over pixel columns [u0, u1] and rows [v0, v1] (pixel centres), in nx x ny cells.
Mesh pixelPlate(const Camera& cam, ElementType type, int nx, int ny, double u0, double u1, double v0, double v1) {
    const auto& K = cam.intrinsics();
    Mesh m = gridMesh(type, nx, ny, u0, u1, v0, v1,
                      [&](double u, double v) { return Vec3(u - K.cx, v - K.cy, kDepth); });
    NodalShader shader;
    shader.values.assign(m.points.size() / 3, 1.0);
    m.shader = shader;
    return m;
}

RenderOptions coverageOptions(int S) {
    RenderOptions o;
    o.cull_back_faces = false;
    o.background = 0.0;
    o.subsampling = S;
    return o;
}

// Covered sub-samples of an image whose shader is 1 on the elements (to the shape functions'
// rounding: their sum is 1 within an ulp or two) and 0 elsewhere.
double coveredSamples(const Image& im, int S) {
    double sum = 0.0;
    for (double v : im.values) sum += v;
    return std::round(sum * S * S);
}

// The mesh's elements whose index e satisfies keep(e), nodes unchanged.
template <class Keep>
Mesh subset(const Mesh& m, Keep keep) {
    Mesh out = m;
    out.connectivity.clear();
    const int n = nodeCount(m.type);
    const auto count = static_cast<std::int64_t>(m.connectivity.size()) / n;
    for (std::int64_t e = 0; e < count; ++e)
        if (keep(e)) out.connectivity.insert(out.connectivity.end(), m.connectivity.begin() + e * n,
                                             m.connectivity.begin() + (e + 1) * n);
    return out;
}

// Coverage count per sub-sample (S = 1: per pixel) over the element groups of a structured plate
// of nx cells a row: cells grouped by (column mod 2, row mod 2) and, for triangles, by which half
// of the cell they are, so that no two elements of a group share an edge or a vertex.
std::vector<int> coverCount(const Camera& cam, const Mesh& plate, int nx, const RenderOptions& o) {
    const bool tri = plate.type == ElementType::Tri3 || plate.type == ElementType::Tri6;
    std::vector<int> count(static_cast<std::size_t>(cam.width()) * cam.height(), 0);
    for (int group = 0; group < (tri ? 8 : 4); ++group) {
        const Mesh part = subset(plate, [&](std::int64_t e) {
            const std::int64_t cell = tri ? e / 2 : e, half = tri ? e % 2 : 0;
            const int ci = static_cast<int>(cell % nx), cj = static_cast<int>(cell / nx);
            return (ci % 2) + 2 * (cj % 2) + 4 * half == group;
        });
        const Image im = Renderer(cam, o).render(Scene{{part}}).image;
        for (std::size_t p = 0; p < count.size(); ++p) {
            const double v = im.values[p];
            EXPECT_TRUE(v == 0.0 || std::fabs(v - 1.0) < 1e-12) << "pixel " << p << " partly covered: " << v;
            count[p] += v > 0.5;
        }
    }
    return count;
}

}  // namespace

TEST(FillRule, PixelAlignedPlatesCoverExactlyTheirArea) {
    const Camera cam = plateCamera(160, 140);
    for (const ElementType type : kTypes) {
        // 100 x 100 one-pixel cells with corners on pixel centres 20 ... 120.
        const Mesh plate = pixelPlate(cam, type, 100, 100, 20.0, 120.0, 20.0, 120.0);
        for (const int S : {1, 3}) {
            for (const bool simd : {true, false}) {
                RenderOptions o = coverageOptions(S);
                o.simd = simd;
                const Image im = Renderer(cam, o).render(Scene{{plate}}).image;
                EXPECT_EQ(coveredSamples(im, S), 10000.0 * S * S)
                    << name(type) << " S " << S << " simd " << simd;
                // The pixels taken are those of columns and rows 20 ... 119: the left and top edges'
                // samples belong to the plate, the right and bottom edges' to what lies beyond.
                if (S != 1) continue;
                for (int row = 0; row < cam.height(); ++row)
                    for (int col = 0; col < cam.width(); ++col) {
                        const bool in = col >= 20 && col < 120 && row >= 20 && row < 120;
                        ASSERT_NEAR(im.at(row, col), in ? 1.0 : 0.0, 1e-12)
                            << name(type) << " simd " << simd << " pixel (" << col << ", " << row << ")";
                    }
            }
        }
    }
}

TEST(FillRule, EverySampleOfAStraightTilingIsTakenOnce) {
    const Camera cam = plateCamera(64, 48);
    for (const ElementType type : kTypes) {
        // 2-pixel cells: shared edges and vertices on sample centres at S = 1.
        const Mesh plate = pixelPlate(cam, type, 20, 15, 10.0, 50.0, 8.0, 38.0);
        const std::vector<int> count = coverCount(cam, plate, 20, coverageOptions(1));
        for (int row = 0; row < cam.height(); ++row)
            for (int col = 0; col < cam.width(); ++col) {
                const bool in = col >= 10 && col < 50 && row >= 8 && row < 38;
                ASSERT_EQ(count[static_cast<std::size_t>(row) * cam.width() + col], in ? 1 : 0)
                    << name(type) << " pixel (" << col << ", " << row << ")";
            }
    }
}

// Quadratic elements of 6-pixel cells whose interior edges bow by a sixth of the cell (the most a
// tri6 takes and stays admissible): a vertical edge from (x, y) to (x, y + 6) through its midside
// node at (x + 1, y + 3) runs through x + k (6 - k) / 9 at y + k, so through the sample centre at
// its apex (x + 1, y + 3); a horizontal one likewise, through (x + 3, y + 1), where its tangent is
// horizontal and the rule must break the tie by its normal. The plate's outer edges stay straight.
TEST(FillRule, EverySampleOfACurvedTilingIsTakenOnce) {
    const Camera cam = plateCamera(48, 40);
    const int nx = 6, ny = 5;
    const double u0 = 4.0, v0 = 6.0, cell = 6.0;
    for (const ElementType type : {ElementType::Tri6, ElementType::Quad8, ElementType::Quad9}) {
        Mesh plate = pixelPlate(cam, type, nx, ny, u0, u0 + nx * cell, v0, v0 + ny * cell);
        // Lattice node (i, j) of gridMesh's (2 nx + 1) x (2 ny + 1) lattice: the midside nodes of
        // interior vertical edges are those of even i, odd j; of interior horizontal ones odd i, even j.
        const int lx = 2 * nx + 1;
        for (int j = 0; j <= 2 * ny; ++j)
            for (int i = 0; i <= 2 * nx; ++i) {
                double* p = &plate.points[3 * (static_cast<std::size_t>(j) * lx + i)];
                if (i % 2 == 0 && j % 2 == 1 && i > 0 && i < 2 * nx) p[0] += cell / 6.0;
                if (i % 2 == 1 && j % 2 == 0 && j > 0 && j < 2 * ny) p[1] += cell / 6.0;
                ASSERT_EQ(p[2], kDepth);
            }
        for (const int S : {1, 3}) {
            const RenderOptions o = coverageOptions(S);
            RenderReport report;
            {
                const RenderResult r = Renderer(cam, o).render(Scene{{plate}});
                report = r.report;
                EXPECT_EQ(coveredSamples(r.image, S), nx * ny * cell * cell * S * S) << name(type) << " S " << S;
            }
            EXPECT_EQ(report.parallelogram_elements, 0) << "the curved cells must take the Newton pathway";
            if (S != 1) continue;
            const std::vector<int> count = coverCount(cam, plate, nx, o);
            for (int row = 0; row < cam.height(); ++row)
                for (int col = 0; col < cam.width(); ++col) {
                    const bool in = col >= u0 && col < u0 + nx * cell && row >= v0 && row < v0 + ny * cell;
                    ASSERT_EQ(count[static_cast<std::size_t>(row) * cam.width() + col], in ? 1 : 0)
                        << name(type) << " pixel (" << col << ", " << row << ")";
                }
        }
    }
}

// Through a lens: the samples are no longer on the edges, but each must still be taken once, and
// the plate's footprint is the set of samples whose ideal position (the camera's inverse model)
// lies inside its outline.
TEST(FillRule, DistortedCameraTakesEachSampleOnce) {
    const Camera cam = plateCamera(64, 48, Distortion({-0.3, 0.12, 0.002, -0.001, 0.0}));
    for (const ElementType type : kTypes) {
        const Mesh plate = pixelPlate(cam, type, 20, 15, 10.0, 50.0, 8.0, 38.0);
        const std::vector<int> count = coverCount(cam, plate, 20, coverageOptions(1));
        int inside = 0;
        for (int row = 0; row < cam.height(); ++row)
            for (int col = 0; col < cam.width(); ++col) {
                const InverseResult r = cam.normalisedFromPixel(Vec2(col, row));
                ASSERT_TRUE(r.valid);
                const Vec2 q = cam.idealPixel(r.normalised);
                const double margin = std::min({q.x() - 10.0, 50.0 - q.x(), q.y() - 8.0, 38.0 - q.y()});
                if (std::fabs(margin) < 1e-6) continue;  // on the outline: either side is right
                inside += margin > 0.0;
                ASSERT_EQ(count[static_cast<std::size_t>(row) * cam.width() + col], margin > 0.0 ? 1 : 0)
                    << name(type) << " pixel (" << col << ", " << row << ")";
            }
        EXPECT_GT(inside, 1000);
    }
}
