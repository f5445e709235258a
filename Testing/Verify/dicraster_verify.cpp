// dicraster-verify: the paper's verification cases (sec. 4) plus a camera check against OpenCV.
//
//   V1      Newton solver reprojection error (Table 1), header-only solver vs independent forward map
//   V2      single-element silhouettes (Tables 2-3) vs Green's-theorem area/centroid and a
//           winding-number reference mask
//   V3      sub-sample refinement: RMSE vs SS = 32 must fall monotonically with SS
//   V4      visibility of two overlapping meshes of different element orders
//   camera  Camera::project / normalisedFromPixel vs cv::projectPoints / cv::undistortPoints
//
// Usage: dicraster-verify [--case V1|V2|V3|V4|camera]... [--strict-area] [--raw] [--perturb PX]
//   default: all cases. Exit 1 if any row fails. --perturb shifts Core's principal point by PX pixels
//   to demonstrate that the checks detect a sub-pixel error (V2-V4 and camera must then fail).
#include "hard_cases.hpp"
#include "core_bridge.hpp"
#include "references.hpp"

#include <dicraster/camera.hpp>
#include <dicraster/element.hpp>
#include <dicraster/inverse_map.hpp>
#include <dicraster/mesh.hpp>
#include <dicraster/render.hpp>
#include <dicraster/shader.hpp>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <set>
#include <string>
#include <vector>

namespace {

using namespace verify;
using ref::Elem;
using verify::toCore;
using ref::P2;
using ref::P3;
using ref::Variant;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
// All of the paper's cases: 5.3 um pixels, 50 mm focal length; lengths in millimetres.
constexpr double kPixelMm = 5.3e-3;
constexpr double kFocalMm = 50.0;
constexpr double kF = kFocalMm / kPixelMm;  // fx = fy in pixels
// Reference outlines: polygon within this distance of the true (curved) boundary. Samples closer to
// the polygon than 1e-9 px plus this are counted as ambiguous and left out of mismatch counts.
constexpr double kChordTol = 1e-8;

struct Tally {
    int passed = 0, failed = 0;
    const char* mark(bool ok) {
        (ok ? passed : failed)++;
        return ok ? "PASS" : "FAIL";
    }
} g_tally;

// Options.
bool g_strict_area = false;   // V2: the literal 3e-3 % area bound, even where the exact shape's own
                              // pixel count misses it
bool g_raw = false;           // print errors below 1e-12 instead of "< 1e-12"
double g_perturb_px = 0.0;    // self-test: shift Core's principal point (the checks must then fail)

// Error formatting as in the paper: below 1e-12 shown as "< 1e-12".
std::string fmtErr(double v) {
    char b[32];
    if (!std::isfinite(v)) return "nan";
    if (std::fabs(v) < 1e-12 && !g_raw) return "< 1e-12";
    std::snprintf(b, sizeof b, "%.2e", v);
    return b;
}

dicraster::Camera coreCamera(int w, int h, const ref::Pinhole& p, dicraster::Distortion d = {}) {
    return verify::coreCamera(w, h, p, std::move(d), g_perturb_px);
}


dicraster::RenderOptions verifyOptions(int ss) {
    dicraster::RenderOptions o;
    o.subsampling = ss;
    o.background = 0.0;
    o.threads = 0;
    o.cull_back_faces = false;
    return o;
}

dicraster::Image render(const dicraster::Camera& cam, const dicraster::Scene& scene, int ss) {
    dicraster::Renderer r(cam, verifyOptions(ss));
    return r.render(scene).image;
}

double seconds(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ===================================================================================================
// V1: solver reprojection error
// ===================================================================================================
struct V1Stats {
    long points = 0, recovered = 0;
    double sum2 = 0, max = 0, iters = 0;
};

template <dicraster::ElementType T>
V1Stats v1Run(Elem e, const std::vector<P3>& nodes, const ref::Pinhole& cam) {
    dicraster::ClipNodes<T> clip;
    for (int i = 0; i < ref::nodeCount(e); ++i) {
        const P3 c = ref::toCamera(cam, nodes[i]);
        clip.X[i] = c.x;
        clip.Y[i] = c.y;
        clip.W[i] = c.z;
    }
    dicraster::NewtonSettings ns;
    ns.focal = std::max(cam.fx, cam.fy);
    const auto seed = dicraster::ElementTraits<T>::kCentroid;
    constexpr int kN = 100;  // 101 x 101 grid including the boundary
    V1Stats s;
    for (int i = 0; i <= kN; ++i) {
        for (int j = 0; j <= kN; ++j) {
            double xi, eta;
            if (ref::isTriangle(e)) {
                if (i + j > kN) continue;
                xi = static_cast<double>(i) / kN;
                eta = static_cast<double>(j) / kN;
            } else {
                xi = -1.0 + 2.0 * i / kN;
                eta = -1.0 + 2.0 * j / kN;
            }
            const P2 p_true = ref::project(cam, ref::mapPoint(e, nodes.data(), xi, eta));
            const P2 xn = ref::normalisedFromPixel(cam, p_true);
            const auto r = dicraster::solveProjectedResidual<T>(clip, xn.x, xn.y, seed[0], seed[1], ns);
            const P2 p_rec = ref::project(cam, ref::mapPoint(e, nodes.data(), r.xi, r.eta));
            double eps = std::hypot(p_rec.x - p_true.x, p_rec.y - p_true.y);
            if (!std::isfinite(eps)) eps = INFINITY;
            ++s.points;
            if (r.converged && ref::insideParent(e, r.xi, r.eta, 1e-10)) ++s.recovered;
            s.sum2 += eps * eps;
            s.max = std::max(s.max, eps);
            s.iters += r.iterations;
        }
    }
    return s;
}

void caseV1() {
    std::printf("\n== V1: Newton solver reprojection error (paper Table 1) ==\n");
    std::printf("Single element, L = 20 mm, tilted 30 deg about an in-plane axis at ~400 mm, camera\n"
                "fx = fy = %.4f px; 101 x 101 parent grid incl. boundary; seed = parent centroid.\n"
                "Bounds: recovered (converged, inside parent domain +-1e-10) = 100 %%; max eps < 1e-10 px\n"
                "(regular, shear), < 1e-9 px (bulge).\n\n",
                kF);
    ref::Pinhole cam;
    cam.fx = cam.fy = kF;
    cam.cx = 1231.5;
    cam.cy = 1027.5;
    cam.R = ref::matMul(ref::rotY(3.0 * kDeg), ref::rotX(-2.0 * kDeg));
    cam.t = {1.0, 0.5, 20.0};
    const double L = 20.0;
    const auto R_el = ref::matMul(ref::rotX(30.0 * kDeg), ref::rotZ(10.0 * kDeg));
    const P3 centre{3.0, -2.0, 400.0};

    std::printf("%-6s %-20s %6s %12s %12s %10s %11s %8s  %s\n", "Elem", "Case", "Points", "RMS eps[px]",
                "Max eps[px]", "Mean its", "Recovered%", "Bound", "Result");
    struct Row {
        Elem e;
        Variant v;
    };
    std::vector<Row> rows = {{Elem::Quad4, Variant::Regular}, {Elem::Quad4, Variant::Shear}};
    for (Elem e : {Elem::Tri6, Elem::Quad8, Elem::Quad9})
        for (Variant v : {Variant::Regular, Variant::Shear, Variant::BulgeIn, Variant::BulgeOut}) rows.push_back({e, v});
    for (const auto& row : rows) {
        auto planar = ref::singleElement(row.e, row.v);
        // Centre the element's nodes about their mean so that the element sits at `centre`.
        P2 mean;
        for (const auto& p : planar) mean.x += p.x / planar.size(), mean.y += p.y / planar.size();
        for (auto& p : planar) p = {(p.x - mean.x) * L, (p.y - mean.y) * L};
        const auto nodes = ref::place(planar, R_el, centre);
        V1Stats s;
        switch (row.e) {
            case Elem::Quad4: s = v1Run<dicraster::ElementType::Quad4>(row.e, nodes, cam); break;
            case Elem::Tri6: s = v1Run<dicraster::ElementType::Tri6>(row.e, nodes, cam); break;
            case Elem::Quad8: s = v1Run<dicraster::ElementType::Quad8>(row.e, nodes, cam); break;
            case Elem::Quad9: s = v1Run<dicraster::ElementType::Quad9>(row.e, nodes, cam); break;
            default: break;
        }
        const bool bulge = row.v == Variant::BulgeIn || row.v == Variant::BulgeOut;
        const double bound = bulge ? 1e-9 : 1e-10;
        const double rms = std::sqrt(s.sum2 / s.points);
        const double frac = 100.0 * s.recovered / s.points;
        const bool ok = s.recovered == s.points && s.max < bound;
        std::string cname = ref::variantName(row.v);
        if (bulge) {
            char b[32];
            std::snprintf(b, sizeof b, " %.2gL", ref::bulgeFraction(row.e, row.v));
            cname += b;
        }
        std::printf("%-6s %-20s %6ld %12s %12s %10.3f %11.3f %8.0e  %s\n", ref::name(row.e), cname.c_str(), s.points,
                    fmtErr(rms).c_str(), fmtErr(s.max).c_str(), s.iters / s.points, frac, bound, g_tally.mark(ok));
    }
}

// ===================================================================================================
// V2: single-element silhouettes
// ===================================================================================================
void caseV2() {
    std::printf("\n== V2: single-element silhouettes (paper Tables 2-3) ==\n");
    const int W = 1024, H = 1024;
    ref::Pinhole cam;
    cam.fx = cam.fy = kF;
    cam.cx = (W - 1) / 2.0;
    cam.cy = (H - 1) / 2.0;
    cam.R = ref::matMul(ref::rotZ(7.0 * kDeg), ref::matMul(ref::rotX(4.0 * kDeg), ref::rotY(-3.0 * kDeg)));
    cam.t = {5.0, -3.0, 100.0};
    const double Z0 = 500.0;       // camera-space depth of the element plane (parallel to the sensor)
    const double extent = 600.0;   // largest bounding-box side of each silhouette, pixels
    const double amb_tol = 1e-9;   // pixel centres this close to the boundary are ambiguous
    const double chord_tol = kChordTol;
    std::printf("%dx%d sensor, SS = 1, constant shader; element in the plane z_cam = %.0f mm, rotated 20 deg,\n"
                "area centroid on the optical axis, largest extent %.0f px; camera with a general pose.\n"
                "Reference: Green's theorem (area: 2-pt Gauss, exact; moments: 3-pt Gauss, exact) and a\n"
                "winding-number mask on the boundary polygon (chord error < %.0e px). 'Amb' = pixel centres\n"
                "within %.0e px (+ chord error) of the boundary, excluded from the mismatch count.\n"
                "Bounds: 0 mismatched pixels, |area err| <= 3e-3 %%. 'Ref area%%' is the area error of the\n"
                "reference mask itself (pixel-count discretisation of the exact shape); where it exceeds the\n"
                "bound too, the area is measured instead as the summed coverage of an SS = 4 render ('Area4%%',\n"
                "which converges to the true area), and that must meet 3e-3 %% (marked PASS*;\n"
                "--strict-area applies the literal bound to the SS = 1 pixel count).\n\n",
                W, H, Z0, extent, chord_tol, amb_tol);
    const dicraster::Camera core_cam = coreCamera(W, H, cam);
    std::printf("%-6s %-14s %11s %11s %11s %10s %9s %9s %4s %9s %9s %-11s  %s\n", "Elem", "Case", "Cen.err x", "Cen.err y",
                "Cen.err r", "Area err%", "Mismatch", "Mism. %", "Amb", "Ref area%", "Area4%", "Bound", "Result");
    struct Row {
        Elem e;
        Variant v;
    };
    std::vector<Row> rows;
    for (Elem e : {Elem::Tri3, Elem::Quad4, Elem::Tri6, Elem::Quad8, Elem::Quad9}) {
        rows.push_back({e, Variant::Regular});
        rows.push_back({e, Variant::Shear});
        if (ref::isQuadratic(e)) {
            rows.push_back({e, Variant::BulgeIn});
            rows.push_back({e, Variant::BulgeOut});
        }
    }
    std::vector<std::string> notes;
    for (const auto& row : rows) {
        // Planar element, unit edge, rotated 20 degrees.
        auto planar = ref::singleElement(row.e, row.v);
        const double c20 = std::cos(20 * kDeg), s20 = std::sin(20 * kDeg);
        for (auto& p : planar) p = {c20 * p.x - s20 * p.y, s20 * p.x + c20 * p.y};
        const auto gc = ref::greenAreaCentroid(row.e, planar);
        const auto coarse = ref::elementOutline2D(row.e, planar, 500, 1.0);
        double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
        for (const auto& s : coarse.segments) {
            x0 = std::min(x0, s.a.x), x1 = std::max(x1, s.a.x);
            y0 = std::min(y0, s.a.y), y1 = std::max(y1, s.a.y);
        }
        const double k = extent / std::max(x1 - x0, y1 - y0);
        // Nodes: pixel design position -> world (back-projection at depth Z0) -> reference pixel.
        ref::RefMesh mesh;
        mesh.type = row.e;
        std::vector<P2> px;
        for (const auto& p : planar) {
            const P2 design{cam.cx + k * (p.x - gc.cx), cam.cy + k * (p.y - gc.cy)};
            const P3 w = ref::backProject(cam, design, Z0);
            mesh.nodes.push_back(w);
            px.push_back(ref::project(cam, w));
        }
        for (int i = 0; i < ref::nodeCount(row.e); ++i) mesh.conn.push_back(i);
        const auto exact = ref::greenAreaCentroid(row.e, px);
        const double area = std::fabs(exact.area);
        const auto outline = ref::elementOutline2D(row.e, px, 2000, chord_tol);
        const double poly_area = std::fabs(ref::shoelaceArea(outline));
        bool ref_ok = std::fabs(poly_area - area) / area < 1e-8;
        for (const auto& s : outline.segments)
            if (s.a.x < 1 || s.a.x > W - 2 || s.a.y < 1 || s.a.y > H - 2) ref_ok = false;
        const auto ref_cov = ref::windingCoverage(outline, W, H, 1);
        const auto amb = ref::nearBoundaryPixels(outline, W, H, 1, amb_tol + outline.chord_error);
        const std::set<std::int64_t> amb_set(amb.begin(), amb.end());

        dicraster::Scene scene;
        scene.meshes.push_back(coreMesh(mesh, 1.0, "element"));
        dicraster::Image img;
        std::string err;
        try {
            img = render(core_cam, scene, 1);
        } catch (const std::exception& ex) {
            err = ex.what();
        }
        std::string cname = ref::variantName(row.v);
        if (!err.empty() || img.values.size() != static_cast<size_t>(W) * H) {
            std::printf("%-6s %-14s render failed: %s  %s\n", ref::name(row.e), cname.c_str(), err.c_str(),
                        g_tally.mark(false));
            continue;
        }
        long count = 0, mismatch = 0, ref_count = 0;
        double sx = 0, sy = 0;
        std::vector<std::string> where;
        for (int r = 0; r < H; ++r) {
            for (int c = 0; c < W; ++c) {
                const std::int64_t idx = static_cast<std::int64_t>(r) * W + c;
                const bool in = img.values[idx] > 0.5;
                const bool rin = ref_cov[idx] > 0.5;
                ref_count += rin;
                if (in) {
                    ++count;
                    sx += c;
                    sy += r;
                }
                if (in != rin && !amb_set.count(idx)) {
                    ++mismatch;
                    if (where.size() < 6) {
                        char b[96];
                        std::snprintf(b, sizeof b, "(row %d, col %d: ref %d, got %.3g)", r, c, rin ? 1 : 0,
                                      img.values[idx]);
                        where.push_back(b);
                    }
                }
            }
        }
        const double ex = sx / count - exact.cx, ey = sy / count - exact.cy;
        const double area_err = 100.0 * (count - area) / area;
        const double ref_area_err = 100.0 * (ref_count - area) / area;
        const bool area_lit = std::fabs(area_err) <= 3e-3;
        double area4_err = 0.0;
        bool area_discr = false;
        if (!area_lit && !g_strict_area && std::fabs(ref_area_err) > 3e-3) {
            // Pixel counting cannot meet the bound for this shape: measure the rendered footprint's
            // area as its sub-sampled coverage instead, which converges to the exact area.
            const dicraster::Image img4 = render(core_cam, scene, 4);
            double covered = 0.0;
            for (double v : img4.values) covered += v;
            area4_err = 100.0 * (covered - area) / area;
            area_discr = std::fabs(area4_err) <= 3e-3;
        }
        const bool ok = ref_ok && mismatch == 0 && (area_lit || area_discr);
        std::printf("%-6s %-14s %11s %11s %11s %10.4f %9ld %9.4f %4zu %9.4f %9.4f %-11s  %s%s%s\n", ref::name(row.e),
                    cname.c_str(),
                    fmtErr(ex).c_str(), fmtErr(ey).c_str(), fmtErr(std::hypot(ex, ey)).c_str(), area_err, mismatch,
                    100.0 * mismatch / (static_cast<double>(W) * H), amb.size(), ref_area_err, area4_err, "0; 3e-3%",
                    g_tally.mark(ok),
                    ok && area_discr ? "*" : "", ref_ok ? "" : " (reference self-check failed)");
        if (!where.empty()) {
            std::string n = std::string(ref::name(row.e)) + " " + cname + ": first mismatches";
            for (const auto& w : where) n += " " + w;
            notes.push_back(n);
        }
    }
    for (const auto& n : notes) std::printf("  note: %s\n", n.c_str());
}

// ===================================================================================================
// Meshes for V3 and V4
// ===================================================================================================
ref::RefMesh starMesh(Elem e, const ref::StarAnnulus& s, const std::array<double, 9>& R, const P3& t) {
    ref::RefMesh m;
    m.type = e;
    const auto planar = ref::starAnnulusPlanar(s, e, m.conn);
    m.nodes = ref::place(planar, R, t);
    return m;
}

// ===================================================================================================
// V3: sub-sample refinement
// ===================================================================================================
void caseV3() {
    std::printf("\n== V3: sub-sample refinement (paper sec. 4.3, Fig. 9) ==\n");
    const ref::StarAnnulus star;  // R = 10 mm, 5 lobes, amplitude 0.2, hole rho0 = 0.4, 3 x 40 cells
    std::printf("Star-shaped annulus (R = %.0f mm, %d lobes, amplitude %.2f, hole at rho = %.1f), %d x %d cells\n"
                "(triangles: each cell split in two); quadratic midside nodes on the curved outlines. Plane\n"
                "tilted 25 deg about x and 15 deg about y; constant shader 255, background 0. RMSE [GL] of\n"
                "SS = 1..16 against SS = 32. Bound: RMSE strictly decreasing with SS. Also reported (and\n"
                "bounded, 'Ref 1/2/4'): SS = 1, 2, 4 images vs an independent winding-number coverage of the\n"
                "same sub-samples w.r.t. the projected outline (pixels differing by > 1e-9 GL, excluding\n"
                "pixels with a sub-sample within 1e-9 px + chord error (1e-8 px) of the outline).\n\n",
                star.R, star.lobes, star.amplitude, star.rho0, star.n_rho, star.n_theta);
    const auto R_obj = ref::matMul(ref::rotY(15.0 * kDeg), ref::rotX(25.0 * kDeg));
    const int sss[6] = {1, 2, 4, 8, 16, 32};
    std::printf("%-6s %-8s %5s %9s %9s %9s %9s %9s %10s %6s %-12s  %s\n", "Elem", "Sensor", "Elems", "SS=1", "SS=2",
                "SS=4", "SS=8", "SS=16", "Ref 1/2/4", "t[s]", "Bound", "Result");
    for (const auto& res : std::vector<std::pair<int, int>>{{160, 100}, {640, 400}}) {
        const int W = res.first, H = res.second;
        ref::Pinhole cam;
        cam.fx = cam.fy = kF;
        cam.cx = (W - 1) / 2.0;
        cam.cy = (H - 1) / 2.0;
        const double span = 2.0 * star.R * (1.0 + star.amplitude);
        const double Z = kF * span / (0.8 * H);  // outline spans ~80 % of the sensor height
        const dicraster::Camera core_cam = coreCamera(W, H, cam);
        for (Elem e : {Elem::Tri3, Elem::Tri6, Elem::Quad4, Elem::Quad8, Elem::Quad9}) {
            const auto t0 = std::chrono::steady_clock::now();
            const auto mesh = starMesh(e, star, R_obj, {0.0, 0.0, Z});
            dicraster::Scene scene;
            scene.meshes.push_back(coreMesh(mesh, 255.0, "star"));
            std::vector<dicraster::Image> img;
            std::string err;
            try {
                for (int ss : sss) img.push_back(render(core_cam, scene, ss));
            } catch (const std::exception& ex) {
                err = ex.what();
            }
            if (!err.empty()) {
                std::printf("%-6s %4dx%-3d render failed: %s  %s\n", ref::name(e), W, H, err.c_str(), g_tally.mark(false));
                continue;
            }
            double rmse[5];
            for (int k = 0; k < 5; ++k) {
                double s2 = 0;
                for (size_t p = 0; p < img[k].values.size(); ++p) {
                    const double d = img[k].values[p] - img[5].values[p];
                    s2 += d * d;
                }
                rmse[k] = std::sqrt(s2 / img[k].values.size());
            }
            bool mono = true;
            for (int k = 0; k < 4; ++k) mono = mono && rmse[k + 1] < rmse[k];
            // Independent reference at SS = 1 and 2.
            const auto outline = ref::meshOutline(mesh, cam, 200, kChordTol);
            long mis[3] = {0, 0, 0};
            for (int q = 0; q < 3; ++q) {
                const int ss = sss[q];
                const auto cov = ref::windingCoverage(outline, W, H, ss);
                const auto amb = ref::nearBoundaryPixels(outline, W, H, ss, 1e-9 + outline.chord_error);
                const std::set<std::int64_t> amb_set(amb.begin(), amb.end());
                for (size_t p = 0; p < cov.size(); ++p)
                    if (std::fabs(img[q].values[p] - 255.0 * cov[p]) > 1e-9 && !amb_set.count(p)) ++mis[q];
            }
            const bool ok = mono && mis[0] == 0 && mis[1] == 0 && mis[2] == 0;
            char sz[16], ms[64];
            std::snprintf(sz, sizeof sz, "%dx%d", W, H);
            std::snprintf(ms, sizeof ms, "%ld/%ld/%ld", mis[0], mis[1], mis[2]);
            std::printf("%-6s %-8s %5d %9.4f %9.4f %9.4f %9.4f %9.4f %10s %6.1f %-12s  %s%s\n", ref::name(e), sz,
                        mesh.elements(), rmse[0], rmse[1], rmse[2], rmse[3], rmse[4], ms, seconds(t0), "decr.; 0/0/0",
                        g_tally.mark(ok), mono ? "" : " (not monotonic)");
        }
    }
}

// ===================================================================================================
// V4: visibility
// ===================================================================================================
void caseV4() {
    std::printf("\n== V4: visibility of overlapping meshes (paper sec. 4.4) ==\n");
    const int W = 640, H = 400;
    ref::Pinhole cam;
    cam.fx = cam.fy = kF;
    cam.cx = (W - 1) / 2.0;
    cam.cy = (H - 1) / 2.0;
    ref::StarAnnulus front_s;  // 5 lobes
    ref::StarAnnulus rear_s;
    rear_s.lobes = 6;
    rear_s.amplitude = 0.15;
    rear_s.rho0 = 0.45;
    const double span = 2.0 * front_s.R * (1.0 + front_s.amplitude);
    const double Zf = kF * span / (0.7 * H);
    const auto R_t = ref::rotX(20.0 * kDeg);
    const P3 tf{-4.0, -1.0, Zf}, tr{5.0, 2.5, Zf + 40.0};
    // The rear plane must lie behind the front plane along every ray: n . (tr - tf) > 0.
    const double nz[3] = {R_t[2], R_t[5], R_t[8]};
    const double sep = nz[0] * (tr.x - tf.x) + nz[1] * (tr.y - tf.y) + nz[2] * (tr.z - tf.z);
    std::printf("%dx%d sensor. Front star annulus (value 255) in a plane tilted 20 deg at z ~ %.0f mm, rear\n"
                "one (value 127.5, 6 lobes) in a parallel plane %.1f mm behind, offset so that they overlap and\n"
                "the rear shows through the front's hole. Rendered with both meshes and with the front only.\n"
                "Bounds: the set of pixels at 255 identical (count and set); no pixel of the front silhouette\n"
                "(front-only > 0) changes by more than 127.5 x (1 - front coverage) or decreases ('Leak'); the\n"
                "two-mesh image equals the independent reference, per sub-sample 255 inside the front outline,\n"
                "else 127.5 inside the rear one, else 0 ('Ref mis': pixels off by > 1e-9, excluding pixels with\n"
                "a sub-sample within 1e-9 px + chord error (1e-8 px) of an outline).\n\n",
                W, H, Zf, sep);
    const dicraster::Camera core_cam = coreCamera(W, H, cam);
    std::printf("%-6s %-6s %3s %9s %9s %8s %9s %9s %9s %-9s  %s\n", "Front", "Rear", "SS", "Full(2)", "Full(F)", "SetDiff",
                "Leak px", "Rear vis", "Ref mis", "Bound", "Result");
    const std::pair<Elem, Elem> pairs[] = {{Elem::Tri6, Elem::Tri3}, {Elem::Quad8, Elem::Quad4}, {Elem::Quad9, Elem::Quad8}};
    for (const auto& pr : pairs) {
        const auto front = starMesh(pr.first, front_s, R_t, tf);
        const auto rear = starMesh(pr.second, rear_s, R_t, tr);
        const auto fo = ref::meshOutline(front, cam, 200, kChordTol);
        const auto ro = ref::meshOutline(rear, cam, 200, kChordTol);
        for (int ss : {1, 4}) {
            dicraster::Scene both, only;
            both.meshes.push_back(coreMesh(front, 255.0, "front"));
            both.meshes.push_back(coreMesh(rear, 127.5, "rear"));
            only.meshes.push_back(coreMesh(front, 255.0, "front"));
            dicraster::Image ib, io;
            std::string err;
            try {
                ib = render(core_cam, both, ss);
                io = render(core_cam, only, ss);
            } catch (const std::exception& ex) {
                err = ex.what();
            }
            if (!err.empty()) {
                std::printf("%-6s %-6s %3d render failed: %s  %s\n", ref::name(pr.first), ref::name(pr.second), ss,
                            err.c_str(), g_tally.mark(false));
                continue;
            }
            long full_b = 0, full_o = 0, setdiff = 0, leak = 0, rear_vis = 0;
            for (size_t p = 0; p < ib.values.size(); ++p) {
                const bool fb = ib.values[p] == 255.0, fo_ = io.values[p] == 255.0;
                full_b += fb;
                full_o += fo_;
                setdiff += fb != fo_;
                const double f = io.values[p] / 255.0;  // front coverage fraction
                const double d = ib.values[p] - io.values[p];
                if (io.values[p] > 0 && (d < -1e-9 || d > 127.5 * (1.0 - f) + 1e-9)) ++leak;
                if (d > 0) ++rear_vis;
            }
            long refmis = 0;
            {
                const auto sf = ref::windingSamples(fo, W, H, ss);
                const auto sr = ref::windingSamples(ro, W, H, ss);
                std::set<std::int64_t> amb;
                for (auto p : ref::nearBoundaryPixels(fo, W, H, ss, 1e-9 + fo.chord_error)) amb.insert(p);
                for (auto p : ref::nearBoundaryPixels(ro, W, H, ss, 1e-9 + ro.chord_error)) amb.insert(p);
                const std::int64_t cols = static_cast<std::int64_t>(W) * ss;
                for (int r = 0; r < H; ++r) {
                    for (int c = 0; c < W; ++c) {
                        double sum = 0.0;
                        for (int a = 0; a < ss; ++a)
                            for (int b = 0; b < ss; ++b) {
                                const std::int64_t q = (static_cast<std::int64_t>(r) * ss + a) * cols + c * ss + b;
                                sum += sf[q] ? 255.0 : (sr[q] ? 127.5 : 0.0);
                            }
                        const std::int64_t idx = static_cast<std::int64_t>(r) * W + c;
                        if (std::fabs(ib.values[idx] - sum / (ss * ss)) > 1e-9 && !amb.count(idx)) ++refmis;
                    }
                }
            }
            const bool ok = full_b == full_o && setdiff == 0 && leak == 0 && rear_vis > 0 && refmis == 0;
            std::printf("%-6s %-6s %3d %9ld %9ld %8ld %9ld %9ld %9ld %-9s  %s\n", ref::name(pr.first),
                        ref::name(pr.second), ss, full_b, full_o, setdiff, leak, rear_vis, refmis, "=, 0, 0", g_tally.mark(ok));
        }
    }
}

// ===================================================================================================
// Camera vs OpenCV
// ===================================================================================================
void caseCamera() {
    std::printf("\n== Camera model vs OpenCV (cv::projectPoints, cv::undistortPoints with TermCriteria) ==\n");
    const int W = 2464, H = 2056, step = 8;
    std::printf("%dx%d sensor, every %dth pixel. Forward: Camera::project vs cv::projectPoints (CV_64F) for\n"
                "world points on the rays of the sampled pixels. Inverse: Camera::normalisedFromPixel then\n"
                "Camera::pixelFromNormalised round trip, and vs cv::undistortPoints (300 iterations). OpenCV\n"
                "ignores the skew term, so with skew OpenCV gets an identity camera matrix and the intrinsics\n"
                "are applied by hand. Bounds: forward < 1e-9 px, round trip < 1e-9 px, 100 %% valid, vs OpenCV\n"
                "inverse < 1e-9 px.\n\n",
                W, H, step);
    struct Set {
        const char* name;
        std::vector<double> d;
        double skew;
    };
    const std::vector<Set> sets = {{"none", {}, 0.0},
                                   {"barrel", {-0.2, 0.05, 1e-3, -1e-3, 0.01}, 0.0},
                                   {"pincushion", {0.15, 0, 0, 0, 0}, 0.0},
                                   {"skew", {}, 2.5},
                                   {"skew+barrel", {-0.2, 0.05, 1e-3, -1e-3, 0.01}, 2.5},
                                   // OpenCV's longer models: rational (8), thin prism (12), tilted sensor (14).
                                   {"rational", {-0.12, 0.05, 2e-4, -1e-4, 0.002, 0.18, -0.03, 0.01}, 0.0},
                                   {"thin prism", {-0.2, 0.06, 3e-4, -2e-4, -0.005, 0, 0, 0, 1.5e-3, -2e-4, -1e-3, 3e-4}, 0.0},
                                   {"tilted", {-0.12, 0.05, 2e-4, -1e-4, 0.002, 0.18, -0.03, 0.01, 1e-3, -5e-4, 8e-4, 3e-4,
                                               0.005, -0.008}, 0.0},
                                   {"tilted+skew", {-0.25, 0.08, 1e-3, -5e-4, -0.01, 0.05, 0.01, 0, 0.01, -0.005, 0.008,
                                                    0.002, 0.09, -0.07}, 2.5}};
    std::printf("%-12s %7s %7s %10s %10s %10s %9s %-11s  %s\n", "Distortion", "f [mm]", "Points", "Fwd max", "Round max",
                "vs OpenCV", "Valid %", "Bound", "Result");
    for (double f_mm : {50.0, 12.0}) {
        for (const auto& set : sets) {
            ref::Pinhole p;
            p.fx = p.fy = f_mm / kPixelMm;
            p.cx = 1231.7;
            p.cy = 1027.3;
            p.skew = set.skew;
            p.R = ref::matMul(ref::rotZ(12 * kDeg), ref::matMul(ref::rotY(-8 * kDeg), ref::rotX(5 * kDeg)));
            p.t = {-20.0, 15.0, 300.0};
            std::string err;
            double fwd = 0, rt = 0, vcv = 0;
            long n = 0, valid = 0, fwd_missing = 0;
            try {
                const dicraster::Camera cam = coreCamera(W, H, p, dicraster::Distortion(set.d));
                std::vector<cv::Point3d> obj;
                std::vector<cv::Point2d> pix;
                for (int v = 0; v < H; v += step)
                    for (int u = 0; u < W; u += step) {
                        pix.push_back({double(u), double(v)});
                        obj.push_back([&] {
                            const P3 w = ref::backProject(p, {double(u), double(v)}, 250.0 + 0.05 * (u + v));
                            return cv::Point3d(w.x, w.y, w.z);
                        }());
                    }
                n = static_cast<long>(pix.size());
                // Forward.
                cv::Mat Rm(3, 3, CV_64F), rvec, tvec = (cv::Mat_<double>(3, 1) << p.t[0], p.t[1], p.t[2]);
                for (int i = 0; i < 9; ++i) Rm.at<double>(i / 3, i % 3) = p.R[i];
                cv::Rodrigues(Rm, rvec);
                cv::Mat K = (cv::Mat_<double>(3, 3) << p.fx, 0, p.cx, 0, p.fy, p.cy, 0, 0, 1);
                const cv::Mat I = cv::Mat::eye(3, 3, CV_64F);
                cv::Mat D(1, static_cast<int>(set.d.size()), CV_64F);
                for (size_t i = 0; i < set.d.size(); ++i) D.at<double>(0, static_cast<int>(i)) = set.d[i];
                const bool skew = set.skew != 0.0;
                std::vector<cv::Point2d> proj;
                cv::projectPoints(obj, rvec, tvec, skew ? I : K, D, proj);
                for (size_t i = 0; i < obj.size(); ++i) {
                    cv::Point2d q = proj[i];
                    if (skew) q = {p.fx * q.x + p.skew * q.y + p.cx, p.fy * q.y + p.cy};
                    const auto c = cam.project(dicraster::Vec3(obj[i].x, obj[i].y, obj[i].z));
                    if (!c) {
                        ++fwd_missing;
                        fwd = INFINITY;
                        continue;
                    }
                    fwd = std::max(fwd, std::hypot((*c)(0) - q.x, (*c)(1) - q.y));
                }
                // Inverse.
                std::vector<cv::Point2d> src = pix, und;
                if (skew)
                    for (auto& q : src) {
                        const double yd = (q.y - p.cy) / p.fy;
                        q = {(q.x - p.cx - p.skew * yd) / p.fx, yd};
                    }
                cv::undistortPoints(src, und, skew ? I : K, D, cv::noArray(), cv::noArray(),
                                    cv::TermCriteria(cv::TermCriteria::COUNT, 300, 0.0));
                for (size_t i = 0; i < pix.size(); ++i) {
                    const auto r = cam.normalisedFromPixel(dicraster::Vec2(pix[i].x, pix[i].y));
                    if (!r.valid) continue;
                    ++valid;
                    const dicraster::Vec2 back = cam.pixelFromNormalised(r.normalised);
                    rt = std::max(rt, std::hypot(back(0) - pix[i].x, back(1) - pix[i].y));
                    vcv = std::max(vcv, p.fx * std::hypot(r.normalised(0) - und[i].x, r.normalised(1) - und[i].y));
                }
            } catch (const std::exception& ex) {
                err = ex.what();
            }
            if (!err.empty()) {
                std::printf("%-12s %7.0f failed: %s  %s\n", set.name, f_mm, err.c_str(), g_tally.mark(false));
                continue;
            }
            const double vf = 100.0 * valid / n;
            const bool ok = fwd < 1e-9 && rt < 1e-9 && vcv < 1e-9 && valid == n && fwd_missing == 0;
            std::printf("%-12s %7.0f %7ld %10s %10s %10s %9.3f %-11s  %s\n", set.name, f_mm, n, fmtErr(fwd).c_str(),
                        fmtErr(rt).c_str(), fmtErr(vcv).c_str(), vf, "1e-9; 100%", g_tally.mark(ok));
        }
    }

    // End to end: silhouettes through a distorted camera vs the independently distorted outline.
    const int RW = 640, RH = 400;
    const double f_mm = 4.0;
    std::printf("\nRendering through the distorted camera: %dx%d sensor, f = %.0f mm (fx = %.1f px), star-annulus\n"
                "mesh (as V3) tilted and off-centre towards a corner. Reference: the mesh outline mapped by\n"
                "the independent map, projection and Brown-Conrady model, winding-number coverage per sub-sample.\n"
                "Bound: 0 pixels off by > 1e-9 (excluding pixels with a sub-sample within 1e-9 px + chord\n"
                "error (1e-8 px) of the outline).\n\n",
                RW, RH, f_mm, f_mm / kPixelMm);
    std::printf("%-12s %-6s %3s %9s %9s %6s %8s %6s %6s %-5s  %s\n", "Distortion", "Elem", "SS", "Covered", "Mismatch", "Amb",
                "Invalid", "t_rnd", "t_all", "Bound", "Result");
    const ref::StarAnnulus star;
    const auto R_obj = ref::matMul(ref::rotY(15.0 * kDeg), ref::rotX(25.0 * kDeg));
    for (const auto& set : sets) {
        // The reference outline models Brown-Conrady only; the longer models are rendered against
        // OpenCV in dicraster-core-tests (DistortionRender).
        if (set.name == std::string("skew") || set.d.size() > 5) continue;
        ref::Pinhole p;
        p.fx = p.fy = f_mm / kPixelMm;
        p.cx = (RW - 1) / 2.0 + 3.3;
        p.cy = (RH - 1) / 2.0 - 2.1;
        p.skew = set.skew;
        if (!set.d.empty()) p.k1 = set.d[0], p.k2 = set.d[1], p.p1 = set.d[2], p.p2 = set.d[3], p.k3 = set.d[4];
        const double span = 2.0 * star.R * (1.0 + star.amplitude);
        const double Z = p.fx * span / (0.8 * RH);
        const P3 t{120.0 * Z / p.fx, 40.0 * Z / p.fy, Z};
        for (Elem e : {Elem::Tri6, Elem::Quad8}) {
            const auto mesh = starMesh(e, star, R_obj, t);
            const auto t_ol = std::chrono::steady_clock::now();
            const auto outline = ref::meshOutline(mesh, p, 200, kChordTol);
            const double ol_s = seconds(t_ol);
            for (int ss : {1, 2}) {
                const auto t_row = std::chrono::steady_clock::now();
                dicraster::Scene scene;
                scene.meshes.push_back(coreMesh(mesh, 255.0, "star"));
                std::string err;
                dicraster::RenderResult res;
                try {
                    dicraster::Renderer r(coreCamera(RW, RH, p), verifyOptions(ss));
                    res = r.render(scene);
                } catch (const std::exception& ex) {
                    err = ex.what();
                }
                if (!err.empty()) {
                    std::printf("%-12s %-6s %3d render failed: %s  %s\n", set.name, ref::name(e), ss, err.c_str(),
                                g_tally.mark(false));
                    continue;
                }
                const auto cov = ref::windingCoverage(outline, RW, RH, ss);
                const auto amb = ref::nearBoundaryPixels(outline, RW, RH, ss, 1e-9 + outline.chord_error);
                const std::set<std::int64_t> amb_set(amb.begin(), amb.end());
                long mis = 0, covered = 0;
                for (size_t q = 0; q < cov.size(); ++q) {
                    covered += res.image.values[q] > 0;
                    if (std::fabs(res.image.values[q] - 255.0 * cov[q]) > 1e-9 && !amb_set.count(q)) ++mis;
                }
                const bool ok = mis == 0 && covered > 1000 && res.report.invalid_sensor_points == 0;
                std::printf("%-12s %-6s %3d %9ld %9ld %6zu %8lld %6.2f %6.2f %-5s  %s\n", set.name, ref::name(e), ss,
                            covered, mis, amb.size(), static_cast<long long>(res.report.invalid_sensor_points),
                            res.report.geometry_seconds + res.report.raster_seconds, seconds(t_row) + ol_s, "0, 0",
                            g_tally.mark(ok));
            }
        }
    }
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> cases;
    bool hard = false, quick = false;  // --hard [--quick]: the hard-case suite (hard_cases.hpp)
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--hard") == 0) {
            hard = true;
        } else if (std::strcmp(argv[i], "--quick") == 0) {
            quick = true;
        } else if (std::strcmp(argv[i], "--case") == 0 && i + 1 < argc) {
            cases.push_back(argv[++i]);
        } else if (std::strncmp(argv[i], "--case=", 7) == 0) {
            cases.push_back(argv[i] + 7);
        } else if (std::strcmp(argv[i], "--raw") == 0) {
            g_raw = true;
        } else if (std::strcmp(argv[i], "--strict-area") == 0) {
            g_strict_area = true;
        } else if (std::strcmp(argv[i], "--perturb") == 0 && i + 1 < argc) {
            g_perturb_px = std::atof(argv[++i]);
        } else {
            std::fprintf(stderr, "usage: %s [--case V1|V2|V3|V4|camera]... [--strict-area] [--raw] [--perturb PX] | --hard [--quick]\n"
                         "  --raw          print errors below 1e-12 as numbers\n"
                         "  --strict-area  V2: apply the literal 3e-3 %% area bound everywhere\n"
                         "  --perturb PX   self-test: shift Core's principal point by PX pixels (must fail)\n"
                         "  --hard [--quick]  the hard-case suite; --quick: the make-test subset\n",
                         argv[0]);
            return 2;
        }
    }
    if (hard) return verify::hard::runHardCases(quick) > 0 ? 1 : 0;
    if (cases.empty()) cases = {"V1", "V2", "V3", "V4", "camera"};
    const auto t0 = std::chrono::steady_clock::now();
    if (g_perturb_px != 0.0)
        std::printf("SELF-TEST: Core's principal point shifted by %g px; rendering cases must FAIL.\n", g_perturb_px);
    for (const auto& c : cases) {
        const auto tc = std::chrono::steady_clock::now();
        try {
            if (c == "V1") caseV1();
            else if (c == "V2") caseV2();
            else if (c == "V3") caseV3();
            else if (c == "V4") caseV4();
            else if (c == "camera") caseCamera();
            else {
                std::fprintf(stderr, "unknown case '%s' (V1|V2|V3|V4|camera)\n", c.c_str());
                return 2;
            }
        } catch (const std::exception& ex) {
            std::printf("case %s aborted: %s  %s\n", c.c_str(), ex.what(), g_tally.mark(false));
        }
        std::printf("(%s: %.1f s)\n", c.c_str(), seconds(tc));
    }
    std::printf("\ndicraster-verify: %d passed, %d failed (%.1f s)\n", g_tally.passed, g_tally.failed, seconds(t0));
    return g_tally.failed > 0 ? 1 : 0;
}
