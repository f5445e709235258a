// dicraster-verify --hard: SetMaximumGeometricError (RenderOptions::max_geometric_error_px). With a
// tolerance the renderer may draw an element as linear triangles or as its corners' bilinear
// quad4 when it proves the error below the tolerance (Core/src/pathways.hpp). This family checks
// the promise against independent references: at every pixel (SS = 1, so every sub-sample carries
// truth) the parent coordinate the engine shows is mapped through the suite's own shape functions
// and pinhole and must land within the tolerance of the pixel centre; every pixel whose coverage
// differs from the winding mask of the exact outline must lie within the tolerance of an element
// boundary (outer or shared: neighbours drawn with different subdivisions may leave slivers that
// narrow). See hard_cases.hpp.
#include "hard_cases.hpp"
#include "core_bridge.hpp"

#include <dicraster/render.hpp>
#include <dicraster/shader.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace verify::hard {

using ref::Elem;
using ref::P2;
using ref::P3;

namespace {



// A plate with curved edges (plateMesh's in-plane warp) bent into a shell z = kappa (x^2 + y^2),
// then rotated and placed on the optical axis.
ref::RefMesh shellMesh(Elem e, int nx, int ny, double kappa, const std::array<double, 9>& R, double z) {
    ref::RefMesh m = plateMesh(e, nx, ny, 60.0, 45.0, 3.0, ref::rotX(0.0), {0.0, 0.0, 0.0});
    for (auto& p : m.nodes) {
        const P3 q{p.x, p.y, kappa * (p.x * p.x + p.y * p.y)};
        p = {R[0] * q.x + R[1] * q.y + R[2] * q.z, R[3] * q.x + R[4] * q.y + R[5] * q.z,
             R[6] * q.x + R[7] * q.y + R[8] * q.z + z};
    }
    return m;
}

struct Row {
    std::string elem, scene;
    ref::RefMesh mesh;
    ref::Pinhole cam;
    int W = 320, H = 320;
};

bool evaluateTolerance(const Row& row, double tol) {
    const int W = row.W, H = row.H;
    dicraster::Scene scene;
    scene.meshes = {coreMesh(row.mesh, 1.0)};
    dicraster::RenderOptions exact;
    exact.cull_back_faces = false;
    exact.truth = true;
    dicraster::RenderOptions approx = exact;
    approx.max_geometric_error_px = tol;
    const dicraster::Camera cam = verify::coreCamera(W, H, row.cam);
    const auto t0 = std::chrono::steady_clock::now();
    const auto ex = dicraster::Renderer(cam, exact).render(scene);
    const auto t1 = std::chrono::steady_clock::now();
    const auto ap = dicraster::Renderer(cam, approx).render(scene);
    const auto t2 = std::chrono::steady_clock::now();

    // Measured position error: the engine's parent coordinate through the own map and pinhole.
    double reproj = 0.0;
    const int nn = ref::nodeCount(row.mesh.type);
    std::vector<P3> x(nn);
    for (int py = 0; py < H; ++py)
        for (int px = 0; px < W; ++px) {
            const std::size_t p = static_cast<std::size_t>(py) * W + px;
            const std::int64_t el = ap.image.element_id[p];
            if (el < 0) continue;
            for (int i = 0; i < nn; ++i) x[i] = row.mesh.nodes[row.mesh.conn[el * nn + i]];
            P2 q;
            double z;
            if (!sensorPoint(row.cam, ref::mapPoint(row.mesh.type, x.data(), ap.image.parent[2 * p], ap.image.parent[2 * p + 1]), q, z)) {
                reproj = INFINITY;
                continue;
            }
            reproj = std::max(reproj, std::hypot(q.x - px, q.y - py));
        }
    // Coverage against the exact outline; mismatches allowed only within tol of a boundary.
    const auto outline = ref::meshOutline(row.mesh, row.cam, 64, 1e-8);
    const auto inside = ref::windingSamples(outline, W, H, 1);
    std::vector<std::uint8_t> band(static_cast<std::size_t>(W) * H, 0);
    const double width = tol + outline.chord_error + 1e-9;
    for (auto p : ref::nearBoundaryPixels(outline, W, H, 1, width)) band[p] = 1;
    for (int el = 0; el < row.mesh.elements(); ++el) {  // shared edges: each element's own outline
        ref::RefMesh one;
        one.type = row.mesh.type;
        for (int i = 0; i < nn; ++i) {
            one.nodes.push_back(row.mesh.nodes[row.mesh.conn[el * nn + i]]);
            one.conn.push_back(i);
        }
        const auto ol = ref::meshOutline(one, row.cam, 16, 1e-8);
        for (auto p : ref::nearBoundaryPixels(ol, W, H, 1, tol + ol.chord_error + 1e-9)) band[p] = 1;
    }
    std::int64_t outside_band = 0, differ = 0, exact_wrong = 0;
    for (std::size_t p = 0; p < inside.size(); ++p) {
        const bool got = ap.image.element_id[p] >= 0;
        if (got != static_cast<bool>(inside[p])) {
            ++differ;
            if (!band[p]) ++outside_band;
        }
        if ((ex.image.element_id[p] >= 0) != static_cast<bool>(inside[p]) && !band[p]) ++exact_wrong;
    }
    const auto& r = ap.report;
    const bool pass = reproj <= tol * (1.0 + 1e-9) + 1e-9 && outside_band == 0 && exact_wrong == 0 &&
                      r.max_error_bound_px <= tol;
    const double te = std::chrono::duration<double>(t1 - t0).count(), ta = std::chrono::duration<double>(t2 - t1).count();
    std::printf("%-9s %-5s %-22s %8.0e %10.3e %10.3e %6lld %5lld %3lld/%lld/%lld %8.1f %8.1f %s\n", "tolerance",
                row.elem.c_str(), row.scene.c_str(), tol, reproj, r.max_error_bound_px, static_cast<long long>(differ),
                static_cast<long long>(outside_band), static_cast<long long>(r.linear_elements),
                static_cast<long long>(r.bilinear_elements),
                static_cast<long long>(r.rasterised - r.linear_elements - r.bilinear_elements), 1e3 * te, 1e3 * ta,
                pass ? "PASS" : "FAIL");
    if (!pass)
        std::printf("    FAIL: tolerance %s %s %.0e: measured %.3e px (bound %.3e), %lld coverage differences outside the "
                    "band, %lld in the exact render\n",
                    row.elem.c_str(), row.scene.c_str(), tol, reproj, r.max_error_bound_px,
                    static_cast<long long>(outside_band), static_cast<long long>(exact_wrong));
    std::fflush(stdout);
    return pass;
}

}  // namespace

void familyTolerance(bool quick, std::vector<Outcome>& out) {
    std::printf("\n== SetMaximumGeometricError: the proven bound against measured errors ==\n"
                "320 x 320, SS = 1, fx = 1000 px. Single bulged elements (0.5 f*, 240 px, tilted 30/10 deg) and a\n"
                "5 x 4 and a 20 x 16 shell with curved edges bent to z = kappa r^2 (tilted 35/20 deg). Measured = largest image\n"
                "distance between a pixel centre and the own projection of the parent coordinate shown there;\n"
                "Bound = RenderReport::max_error_bound_px; Diff = pixels whose coverage differs from the exact\n"
                "outline's winding mask, OutBand = those farther than the tolerance from every element boundary\n"
                "(must be 0); Paths = linear/bilinear/Newton elements; times of the exact and the tolerance render.\n");
    std::printf("%-9s %-5s %-22s %8s %10s %10s %6s %5s %9s %8s %8s %s\n", "Family", "Elem", "Scene", "Tol", "Measured",
                "Bound", "Diff", "OutB", "Paths", "exact ms", "tol ms", "Result");
    std::vector<Row> rows;
    const ref::Pinhole cam = standardCamera(320, 320, 1000.0);
    for (Elem e : {Elem::Tri6, Elem::Quad8, Elem::Quad9}) {
        const double sign = e == Elem::Quad8 ? -1.0 : 1.0;
        const auto planar = bulgedElement(e, 0.5 * sign * bulgeLimit(e, sign));
        Row r;
        r.elem = ref::name(e);
        r.scene = sign > 0 ? "bulge out 0.5 f*" : "bulge in 0.5 f*";
        r.cam = cam;
        r.mesh = placeElement(e, planar, cam, 240.0, 400.0, ref::matMul(ref::rotX(30 * kDeg), ref::rotZ(10 * kDeg)));
        rows.push_back(r);
    }
    for (int fine = 0; fine < 2; ++fine)
        for (Elem e : {Elem::Quad8, Elem::Tri6, Elem::Quad9, Elem::Quad4}) {
            Row r;
            r.elem = ref::name(e);
            r.scene = fine ? "shell 20 x 16" : "shell 5 x 4";
            r.cam = cam;
            r.mesh = shellMesh(e, fine ? 20 : 5, fine ? 16 : 4, 0.004, ref::matMul(ref::rotX(35 * kDeg), ref::rotY(20 * kDeg)),
                               400.0);
            rows.push_back(r);
        }
    const double tols[] = {1e-3, 1e-2, 1e-1, 1.0};
    for (std::size_t k = 0; k < rows.size(); ++k)
        for (double tol : tols) {
            const bool in_quick = (k == 0 || k == 3 || k == 7 || k == 8) && tol == 1e-2;
            if (quick && !in_quick) continue;
            if (const char* only = std::getenv("DICRASTER_HARD_ONLY");
                only && ("tolerance " + rows[k].elem + " " + rows[k].scene).find(only) == std::string::npos)
                continue;
            Outcome o;
            o.pass = evaluateTolerance(rows[k], tol);
            if (!o.pass) o.note = "tolerance " + rows[k].elem + " " + rows[k].scene + fmt(" %.0e", tol);
            out.push_back(o);
        }
}

}  // namespace verify::hard
