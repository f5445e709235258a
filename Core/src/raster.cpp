#include "raster.hpp"

#include "kernels/newton_projected_residual.hpp"
#include "kernels/parallelogram_homography.hpp"
#include "kernels/shade.hpp"
#include "kernels/subdivided_cover.hpp"
#include "kernels/tri3_edge_function.hpp"
#include "simd/resolve_single.hpp"

#include <algorithm>
#include <limits>

namespace dicraster::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void resetScratch(TileScratch& s, int channels, int S, double background) {
    const std::size_t count = s.samples.valid.size(), padded = count + kLanePad;  // kLanePad: sensor.hpp
    if (s.depth_test)
        s.depth.assign(padded, kInf);
    else if (s.keep_depth)
        s.depth.resize(padded);  // read (truth) only where a winner wrote it
    s.winner.assign(padded, -1);
    s.xi.resize(padded);   // read only where a winner wrote them
    s.eta.resize(padded);
    // At S = 1 the resolve takes the background where no element won a sample (resolveSingle);
    // above, it averages every sub-sample of a covered pixel, the background ones included.
    if (S == 1)
        s.value.resize(count * channels + kLanePad);
    else
        s.value.assign(count * channels + kLanePad, background);
    s.batch.reserve(count);
}

// Pathways whose kernel writes each sample of its overlap at most once. Not Linear (neighbouring
// sub-triangles both take a sample on their shared edge, within the edge tolerance) nor Cells
// (sub-cells share boundaries; a folded cell's sheets overlap): those need the depth test even
// alone. A pathway not listed keeps the depth test.
bool writesEachSampleOnce(Pathway p) {
    switch (p) {
        case Pathway::Tri3:
        case Pathway::Newton:
        case Pathway::Quad4:
        case Pathway::Homogeneous:
        case Pathway::Parallelogram:
            return true;
        default:
            return false;
    }
}

// Whether the tile can go without a depth test and keep the depth-tested image bit for bit. Each
// kernel writes only samples inside its overlap's box [x0, x1) x [y0, y1) (binning's box, already
// grown by the hull and edge tolerances), so overlaps whose boxes are pairwise disjoint, each
// writing a sample at most once, never meet in a sample: every covered sample is its one writer's,
// as the depth test would also decide. The common case is a bin of one overlap (elements larger
// than a tile). Nothing coarser is proven here: on a conforming mesh, even a convex closed surface
// with back faces culled or a height field over the image plane, neighbouring elements both
// cover the samples on their shared edge (the edge and domain tolerances keep the mesh
// watertight), and which of the two a sample shows is the depth test's decision, by depths that
// differ in the last bits; no order of writes reproduces it. So the test can only be dropped where
// boxes do not meet, and the pairwise check is bounded to small bins (larger ones are conforming
// patches whose boxes meet anyway).
bool overlapsDisjoint(const RasterContext& ctx, const std::vector<Overlap>& reach) {
    constexpr std::size_t kMaxChecked = 8;
    std::size_t checked = 0;
    for (std::size_t k = 0; k < reach.size(); ++k) {
        const Overlap& o = reach[k];
        if (o.x0 >= o.x1 || o.y0 >= o.y1) continue;  // writes nothing
        if (++checked > kMaxChecked) return false;
        const bool once = std::visit([&](const auto& elements) { return writesEachSampleOnce(elements[o.element].path); },
                                     ctx.scene.meshes[o.mesh].elements);
        if (!once) return false;
        for (std::size_t l = 0; l < k; ++l) {
            const Overlap& p = reach[l];
            if (p.x0 >= p.x1 || p.y0 >= p.y1) continue;
            if (o.x0 < p.x1 && p.x0 < o.x1 && o.y0 < p.y1 && p.y0 < o.y1) return false;
        }
    }
    return true;
}

// The boxes the tile's overlaps can write: binning's boxes, narrowed where a kernel's own inside
// test bounds its samples more tightly (tri3 on a regular grid). Both the depth-test decision
// and the kernels use them, so a triangle whose box reaches a tile its surface misses costs
// nothing there.
void reachOverlaps(const RasterContext& ctx, std::int64_t begin, std::int64_t end, TileScratch& s) {
    s.reach.assign(ctx.bins.overlaps.begin() + begin, ctx.bins.overlaps.begin() + end);
    if (!s.samples.regular) return;
    for (Overlap& o : s.reach)
        std::visit(
            [&]<ElementType T>(const PreparedElements<T>& elements) {
                if constexpr (ElementTraits<T>::kTriangle) {
                    const auto& el = elements[o.element];
                    if (el.path == Pathway::Tri3) o = tri3Reach(el, o, ctx.fill.domain_tolerance, s.samples);
                }
            },
            ctx.scene.meshes[o.mesh].elements);
}

void writeBackgroundTruth(Image& image, std::size_t p) {
    if (image.depth.empty()) return;
    image.depth[p] = kInf;
    image.mesh_id[p] = -1;
    image.element_id[p] = -1;
    image.parent[2 * p] = image.parent[2 * p + 1] = 0.0;
}

}  // namespace

void rasterTile(const RasterContext& ctx, int tile, TileScratch& s, Image& image) {
    mapTileSamples(ctx.camera, ctx.grid, tile, s.samples);
    const int channels = image.channels;
    const std::int64_t begin = ctx.bins.offsets[tile], end = ctx.bins.offsets[tile + 1];
    reachOverlaps(ctx, begin, end, s);
    s.depth_test = ctx.depth_test == DepthTest::Always || !overlapsDisjoint(ctx, s.reach);
    s.keep_depth = s.depth_test || ctx.truth;
    resetScratch(s, channels, ctx.grid.S, ctx.background);

    // Visibility: every overlap writes the depth buffer; the winner keeps its parent coordinate.
    for (std::int64_t k = begin; k < end; ++k) {
        const auto local = static_cast<std::int32_t>(k - begin);
        const Overlap& o = s.reach[local];
        if (o.x0 >= o.x1 || o.y0 >= o.y1) continue;
        const PreparedMesh& mesh = ctx.scene.meshes[o.mesh];
        std::visit(
            [&]<ElementType T>(const PreparedElements<T>& elements) {
                const auto& el = elements[o.element];
                switch (el.path) {
                    case Pathway::Tri3:
                        if constexpr (ElementTraits<T>::kTriangle)
                            coverTri3(el, o, local, ctx.fill.domain_tolerance, ctx.simd, s);
                        return;
                    case Pathway::Linear:
                        return coverLinear<T>(el, mesh.linear, o, local, ctx.grid.S, ctx.fill.domain_tolerance, s);
                    case Pathway::Cells:
                        if constexpr (T != ElementType::Tri3)
                            coverCells<T>(el, std::get<PreparedCells<T>>(mesh.cells), o, local, ctx.grid.S,
                                          ctx.newton, ctx.fill, ctx.simd, s);
                        return;
                    case Pathway::Homogeneous:
                        if constexpr (ElementTraits<T>::kTriangle) coverHomogeneous(el, o, local, s);
                        return;
                    case Pathway::Parallelogram:
                        if constexpr (!ElementTraits<T>::kTriangle) coverParallelogram(el, o, local, ctx.simd, s);
                        return;
                    case Pathway::Newton:
                    case Pathway::Quad4:
                        if constexpr (T != ElementType::Tri3)
                            coverNewton<T>(el, o, local, ctx.newton, ctx.fill, ctx.simd, s);
                        return;
                }
            },
            mesh.elements);
    }
    // Shading after visibility.
    for (std::int64_t k = begin; k < end; ++k) {
        const Overlap& o = s.reach[k - begin];
        if (o.x0 >= o.x1 || o.y0 >= o.y1) continue;
        const PreparedMesh& mesh = ctx.scene.meshes[o.mesh];
        std::visit(
            [&]<ElementType T>(const PreparedElements<T>& elements) {
                shade<T>(mesh, elements[o.element], static_cast<std::size_t>(o.element), o,
                         static_cast<std::int32_t>(k - begin), channels, ctx.simd, s);
            },
            mesh.elements);
    }
    // Resolve (eq. 4): the mean of the S x S sub-samples of each pixel.
    int x0, y0, x1, y1;
    ctx.grid.pixels(tile, x0, y0, x1, y1);
    const int S = ctx.grid.S;
    const double weight = 1.0 / (static_cast<double>(S) * S);
    const int w = x1 - x0;
    if (S == 1 && channels == 1) {
        const auto resolve = ctx.simd ? resolveSingle : resolveSingleScalar;
        resolve(s.value.data(), s.winner.data(), static_cast<std::size_t>(s.samples.nx), static_cast<std::size_t>(y1 - y0),
                static_cast<std::size_t>(w), ctx.background,
                image.values.data() + static_cast<std::size_t>(y0) * image.width + x0, static_cast<std::size_t>(image.width));
    } else {
        for (int py = y0; py < y1; ++py) {
            double* out = image.values.data() + (static_cast<std::size_t>(py) * image.width + x0) * channels;
            const int lj = (py - y0) * S;
            if (S == 1) {  // the scratch values hold only what elements won (resetScratch)
                const std::size_t t = s.index(0, lj);
                for (int px = 0; px < w; ++px)
                    for (int c = 0; c < channels; ++c)
                        out[px * channels + c] = s.winner[t + px] >= 0 ? s.value[(t + px) * channels + c] : ctx.background;
                continue;
            }
            for (int px = 0; px < w; ++px) {
                // A pixel no element reaches is the background exactly, as in a tile with no element
                // (fillBackground): the mean of S^2 copies can be an ulp off, and which tiles hold an
                // element depends on the tile size, which the image must not.
                bool covered = false;
                for (int b = 0; b < S && !covered; ++b)
                    for (int a = 0; a < S; ++a) covered = covered || s.winner[s.index(px * S + a, lj + b)] >= 0;
                if (!covered) {
                    std::fill_n(out + px * channels, channels, ctx.background);
                    continue;
                }
                for (int c = 0; c < channels; ++c) {
                    double sum = 0.0;
                    for (int b = 0; b < S; ++b) {
                        const double* sub = s.value.data() + s.index(px * S, lj + b) * channels + c;
                        for (int a = 0; a < S; ++a) sum += sub[a * channels];
                    }
                    out[px * channels + c] = sum * weight;
                }
            }
        }
    }
    if (!ctx.truth) return;
    for (int py = y0; py < y1; ++py)
        for (int px = x0; px < x1; ++px) {
            const std::size_t p = static_cast<std::size_t>(py) * image.width + px;
            const std::size_t t = s.index((px - x0) * S + S / 2, (py - y0) * S + S / 2);
            const std::int32_t win = s.winner[t];
            if (win < 0) {
                writeBackgroundTruth(image, p);
                continue;
            }
            const Overlap& o = ctx.bins.overlaps[begin + win];
            const PreparedMesh& mesh = ctx.scene.meshes[o.mesh];
            image.depth[p] = s.depth[t];
            image.mesh_id[p] = mesh.mesh;
            image.element_id[p] =
                std::visit([&](const auto& elements) { return elements[o.element].element; }, mesh.elements);
            image.parent[2 * p] = s.xi[t];
            image.parent[2 * p + 1] = s.eta[t];
        }
}

void fillBackground(const RasterContext& ctx, int tile, Image& image) {
    int x0, y0, x1, y1;
    ctx.grid.pixels(tile, x0, y0, x1, y1);
    if (image.channels == 1 && ctx.simd)
        fillBackgroundRows(static_cast<std::size_t>(y1 - y0), static_cast<std::size_t>(x1 - x0), ctx.background,
                           image.values.data() + static_cast<std::size_t>(y0) * image.width + x0,
                           static_cast<std::size_t>(image.width));
    for (int py = y0; py < y1; ++py) {
        const std::size_t row = static_cast<std::size_t>(py) * image.width;
        if (image.channels != 1 || !ctx.simd)
            std::fill(image.values.begin() + static_cast<std::ptrdiff_t>((row + x0) * image.channels),
                      image.values.begin() + static_cast<std::ptrdiff_t>((row + x1) * image.channels), ctx.background);
        if (ctx.truth)
            for (int px = x0; px < x1; ++px) writeBackgroundTruth(image, row + px);
    }
}

}  // namespace dicraster::detail
