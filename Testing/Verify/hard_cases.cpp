// dicraster-verify --hard: row evaluation against the independent references, the driver, and the
// midside-node bulge sweeps with their admissibility limits. See hard_cases.hpp.
#include "hard_cases.hpp"
#include "core_bridge.hpp"

#include <dicraster/camera.hpp>
#include <dicraster/element.hpp>
#include <dicraster/inverse_map.hpp>
#include <dicraster/mesh.hpp>
#include <dicraster/render.hpp>
#include <dicraster/shader.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>

namespace verify::hard {

using ref::Elem;
using verify::toCore;
using ref::P2;
using ref::P3;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
std::vector<std::string> g_failures;  // every failing row with its numbers, repeated at the end

// Self-test: DICRASTER_HARD_PERTURB=PX shifts Core's principal point; rows must then fail.
dicraster::Camera coreCamera(int W, int H, const ref::Pinhole& p) {
    const char* perturb = std::getenv("DICRASTER_HARD_PERTURB");
    return verify::coreCamera(W, H, p, {}, perturb ? std::atof(perturb) : 0.0);
}

// An inadmissible element must be reported per element: the list must agree with the count, and
// `degenerate` (skipped: zero projected area) is counted with it.
std::int64_t inadmissibleCount(const dicraster::RenderReport& r) {
    if (static_cast<std::int64_t>(r.inadmissible_elements.size()) != r.inadmissible) return -1;
    return r.degenerate + r.inadmissible;
}

// --- Core's solver on a dense parent grid, seeded as the renderer seeds it --------------------------
struct SolverStats {
    std::int64_t points = 0, recovered = 0, escaped = 0, fold_points = 0;
    double max_reproj = 0.0;
};

// Core's inverse map as the renderer runs it (dicraster::ElementInverse: the affine seed, the
// centroid and fallback seeds, and the sub-cells of an element that reaches the camera plane or
// whose projection may fold, nearest root), on a dense parent grid: every grid point that projects
// onto the sensor must be found again, i.e. a root must be returned that reprojects onto it (the
// nearest one where several sheets cover the point).
template <dicraster::ElementType T>
void solverElement(Elem e, const P3* x, const ref::Pinhole& cam, int W, int H, int n, SolverStats& st) {
    using Tr = dicraster::ElementTraits<T>;
    dicraster::ClipNodes<T> clip;
    for (int i = 0; i < Tr::kNodes; ++i) {
        const P3 c = ref::toCamera(cam, x[i]);
        clip.X[i] = c.x, clip.Y[i] = c.y, clip.W[i] = c.z;
    }
    const dicraster::RenderOptions o;
    dicraster::NewtonSettings ns{.step_tolerance = o.step_tolerance,
                                 .residual_tolerance_px = o.residual_tolerance_px,
                                 .det_tolerance = o.det_tolerance,
                                 .max_iterations = o.max_newton_iterations,
                                 .focal = std::max(cam.fx, cam.fy)};
    const dicraster::ElementInverse<T> inverse(clip, ns, o.domain_tolerance);
    const double h = Tr::kTriangle ? 1.0 / n : 2.0 / n;
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
            if (Tr::kTriangle && i + j > n) continue;
            const double xi0 = Tr::kTriangle ? i * h : -1.0 + i * h, eta0 = Tr::kTriangle ? j * h : -1.0 + j * h;
            const P3 w = ref::mapPoint(e, x, xi0, eta0);
            P2 px;
            double z;
            if (!sensorPoint(cam, w, px, z)) continue;
            if (px.x < -0.5 || px.y < -0.5 || px.x > W - 0.5 || px.y > H - 0.5) continue;  // off the sensor
            const P3 c = ref::toCamera(cam, w);
            const double xn = c.x / c.z, yn = c.y / c.z;
            const double iqx = cam.fx * xn + cam.skew * yn + cam.cx, iqy = cam.fy * yn + cam.cy;
            // A point on a fold (the view ray tangent to the surface, own derivatives) has no
            // isolated root: the projected Jacobian vanishes there. Not counted.
            {
                double dxi[9], deta[9];
                shapeDerivatives(e, xi0, eta0, dxi, deta);
                P3 a, b;
                for (int k = 0; k < Tr::kNodes; ++k) {
                    const P3 q = ref::toCamera(cam, x[k]);
                    a.x += dxi[k] * q.x, a.y += dxi[k] * q.y, a.z += dxi[k] * q.z;
                    b.x += deta[k] * q.x, b.y += deta[k] * q.y, b.z += deta[k] * q.z;
                }
                const P3 nrm{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
                const double len = std::sqrt((nrm.x * nrm.x + nrm.y * nrm.y + nrm.z * nrm.z) * (c.x * c.x + c.y * c.y + c.z * c.z));
                if (!(std::fabs(nrm.x * c.x + nrm.y * c.y + nrm.z * c.z) > 1e-7 * len)) {
                    ++st.fold_points;
                    continue;
                }
            }
            ++st.points;
            const auto r = inverse.solve(xn, yn);
            if (r.escaped && !r.converged) ++st.escaped;
            if (!r.converged || !ref::insideParent(e, r.xi, r.eta, 1e-10)) continue;
            const P3 back = ref::toCamera(cam, ref::mapPoint(e, x, r.xi, r.eta));
            const double bqx = cam.fx * back.x / back.z + cam.skew * back.y / back.z + cam.cx;
            const double bqy = cam.fy * back.y / back.z + cam.cy;
            const double eps = std::hypot(bqx - iqx, bqy - iqy);
            st.max_reproj = std::max(st.max_reproj, eps);
            if (eps < 1e-6 && back.z <= c.z * (1.0 + 1e-9) + 1e-9) ++st.recovered;
            else if (std::getenv("DICRASTER_HARD_DEBUG")) std::printf("    unrecovered (%g, %g): got (%g, %g) eps %g z %g vs %g conv %d\n", xi0, eta0, r.xi, r.eta, eps, back.z, c.z, r.converged);
        }
}

SolverStats solverStats(const Case& c, int n) {
    SolverStats st;
    for (const auto& mesh : c.meshes) {
        const int nn = ref::nodeCount(mesh.type);
        const int count = std::min(mesh.elements(), 400);
        std::vector<P3> x(nn);
        for (int el = 0; el < count; ++el) {
            for (int i = 0; i < nn; ++i) x[i] = mesh.nodes[mesh.conn[el * nn + i]];
            switch (mesh.type) {
                case Elem::Quad4: solverElement<dicraster::ElementType::Quad4>(mesh.type, x.data(), c.cam, c.W, c.H, n, st); break;
                case Elem::Tri6: solverElement<dicraster::ElementType::Tri6>(mesh.type, x.data(), c.cam, c.W, c.H, n, st); break;
                case Elem::Quad8: solverElement<dicraster::ElementType::Quad8>(mesh.type, x.data(), c.cam, c.W, c.H, n, st); break;
                case Elem::Quad9: solverElement<dicraster::ElementType::Quad9>(mesh.type, x.data(), c.cam, c.W, c.H, n, st); break;
                default: break;  // tri3 is not solved by Newton
            }
        }
    }
    return st;
}

}  // namespace

std::string fmt(const char* f, double v) {
    char b[48];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

ref::Pinhole standardCamera(int W, int H, double fx) {
    ref::Pinhole p;
    p.fx = p.fy = fx;
    p.cx = (W - 1) / 2.0;
    p.cy = (H - 1) / 2.0;
    return p;
}

ref::RefMesh placeElement(Elem e, const std::vector<P2>& planar, const ref::Pinhole& cam, double size_px, double z,
                          const std::array<double, 9>& R) {
    P2 mean;
    double x0 = kInf, x1 = -kInf, y0 = kInf, y1 = -kInf;
    for (const auto& p : planar) {
        mean.x += p.x / planar.size(), mean.y += p.y / planar.size();
        x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    }
    const double k = size_px * z / cam.fx / std::max(x1 - x0, y1 - y0);
    std::vector<P2> q;
    for (const auto& p : planar) q.push_back({k * (p.x - mean.x), k * (p.y - mean.y)});
    ref::RefMesh m;
    m.type = e;
    m.nodes = ref::place(q, R, {0.0, 0.0, z});
    for (int i = 0; i < ref::nodeCount(e); ++i) m.conn.push_back(i);
    return m;
}

void printHeader(const char* title, const char* description) {
    std::printf("\n== %s ==\n%s\n", title, description);
    std::printf("%-13s %-5s %-24s %9s %3s %8s %9s %8s %7s %6s %5s %5s %8s %8s %-15s %s\n", "Family", "Elem",
                "Parameter", "minDetJ", "Adm", "Solver%", "RefSamp", "Rec%", "Missed", "Extra", "Far", "Amb",
                "Area%", "Reproj", "Report b/d/n/i", "Result");
}

Outcome evaluate(const Case& c) {
    // DICRASTER_HARD_ONLY=text runs only the rows whose "family elem parameter" contains text.
    if (const char* only = std::getenv("DICRASTER_HARD_ONLY");
        only && (c.family + " " + c.elem + " " + c.param).find(only) == std::string::npos)
        return {true, true, ""};
    const auto t0 = std::chrono::steady_clock::now();
    const int W = c.W, H = c.H, S = c.S;
    const std::int64_t cols = static_cast<std::int64_t>(W) * S;
    const double v1 = S * S + 1.0;
    Outcome out;
    std::vector<std::string> problems;

    dicraster::RenderResult res;
    dicraster::Scene scene;
    // Mesh m carries the constant (S^2 + 1)^m, so a pixel's value times S^2 encodes how many of its
    // sub-samples each of (at most two) meshes won.
    for (std::size_t m = 0; m < c.meshes.size(); ++m) scene.meshes.push_back(coreMesh(c.meshes[m], m == 0 ? 1.0 : v1));
    dicraster::RenderOptions opt;
    opt.subsampling = S;
    opt.background = 0.0;
    opt.cull_back_faces = false;
    opt.truth = true;
    std::string err;
    try {
        dicraster::Renderer r(coreCamera(W, H, c.cam), opt);
        res = r.render(scene);
        if (c.determinism) {
            dicraster::RenderOptions o2 = opt;
            o2.threads = 1;
            o2.tile_size = 5;
            dicraster::Scene rev;
            for (auto it = scene.meshes.rbegin(); it != scene.meshes.rend(); ++it) rev.meshes.push_back(*it);
            const auto a = dicraster::Renderer(coreCamera(W, H, c.cam), o2).render(scene).image.values;
            const auto b = dicraster::Renderer(coreCamera(W, H, c.cam), opt).render(rev).image.values;
            if (a != res.image.values) problems.push_back("image differs with threads=1, tile 5");
            // Between exactly coincident surfaces either may win; then the order only is reported.
            if (b != res.image.values && !c.tie) problems.push_back("image differs with the mesh order reversed");
            if (b != res.image.values && c.tie)
                std::printf("    note: exact tie; reversing the mesh order changes which surface wins (input-order tie-break)\n");
        }
    } catch (const std::exception& ex) {
        err = ex.what();
    }
    const auto& rep = res.report;

    // References.
    SampleRef sref;
    if (c.splat) sref = sampleReference(c.meshes, c.cam, W, H, S, c.max_cell_px, c.check_invalid);
    std::vector<std::int16_t> wmesh;
    std::vector<std::uint8_t> amb(static_cast<std::size_t>(W) * H, 0);
    double area = c.area;
    if (c.winding) {
        wmesh.assign(static_cast<std::size_t>(cols) * H * S, -1);
        for (int m = static_cast<int>(c.meshes.size()) - 1; m >= 0; --m) {  // mesh 0 is in front
            const auto ol = ref::meshOutline(c.meshes[m], c.cam, 64, 1e-8);
            const auto ws = ref::windingSamples(ol, W, H, S);
            for (std::size_t s = 0; s < ws.size(); ++s)
                if (ws[s]) wmesh[s] = static_cast<std::int16_t>(m);
            for (auto p : ref::nearBoundaryPixels(ol, W, H, S, 1e-9 + ol.chord_error)) amb[p] = 1;
            if (area < 0 && c.meshes.size() == 1) area = std::fabs(ref::shoelaceArea(ol));
        }
    }
    if (c.splat)
        for (std::size_t s = 0; s < sref.ambiguous.size(); ++s)
            if (sref.ambiguous[s]) amb[(s / cols / S) * W + (s % cols) / S] = 1;

    std::int64_t ref_total = 0, missed = 0, extra = 0, wrong = 0, far = 0, refdiff = 0, amb_px = 0, got_all = 0;
    double reproj = 0.0;
    std::string example, refdiff_example;
    if (err.empty()) {
        for (int py = 0; py < H; ++py)
            for (int px = 0; px < W; ++px) {
                const std::size_t p = static_cast<std::size_t>(py) * W + px;
                const std::int64_t G = std::llround(res.image.values[p] * S * S);
                const std::int64_t g1 = G / static_cast<std::int64_t>(v1), g0 = G - g1 * static_cast<std::int64_t>(v1);
                got_all += g0 + g1;
                if (amb[p]) {
                    ++amb_px;
                    continue;
                }
                std::int64_t r0 = 0, r1 = 0;
                for (int b = 0; b < S; ++b)
                    for (int a = 0; a < S; ++a) {
                        const std::size_t s = (static_cast<std::size_t>(py) * S + b) * cols + px * S + a;
                        const int m = c.splat ? sref.mesh[s] : wmesh[s];
                        r0 += m == 0, r1 += m == 1;
                        if (c.splat && c.winding && sref.mesh[s] != wmesh[s] && refdiff++ == 0)
                            refdiff_example = "sample (" + std::to_string(py * S + b) + ", " + std::to_string(px * S + a) +
                                              "): splat " + std::to_string(sref.mesh[s]) + ", winding " +
                                              std::to_string(wmesh[s]);
                    }
                ref_total += r0 + r1;
                const std::int64_t d = (g0 + g1) - (r0 + r1);
                missed += std::max<std::int64_t>(0, -d);
                extra += std::max<std::int64_t>(0, d);
                wrong += std::max<std::int64_t>(0, g1 - r1 - std::max<std::int64_t>(0, d));
                if ((g0 != r0 || g1 != r1) && example.empty())
                    example = "pixel (row " + std::to_string(py) + ", col " + std::to_string(px) + "): ref " +
                              std::to_string(r0) + "+" + std::to_string(r1) + ", got " + std::to_string(g0) + "+" +
                              std::to_string(g1) + " of " + std::to_string(S * S);
            }
        // The engine's own answer at each pixel's representative sub-sample (S/2, S/2): it must
        // reproject onto that sub-sample, and be the nearest surface there.
        for (int py = 0; py < H; ++py)
            for (int px = 0; px < W; ++px) {
                const std::size_t p = static_cast<std::size_t>(py) * W + px;
                const std::int64_t el = res.image.element_id[p];
                if (el < 0) continue;
                const auto& mesh = c.meshes[res.image.mesh_id[p]];
                const int nn = ref::nodeCount(mesh.type);
                std::vector<P3> x(nn);
                for (int i = 0; i < nn; ++i) x[i] = mesh.nodes[mesh.conn[el * nn + i]];
                const P3 w = ref::mapPoint(mesh.type, x.data(), res.image.parent[2 * p], res.image.parent[2 * p + 1]);
                P2 q;
                double z;
                const std::int64_t si = static_cast<std::int64_t>(px) * S + S / 2, sj = static_cast<std::int64_t>(py) * S + S / 2;
                if (!sensorPoint(c.cam, w, q, z)) {
                    reproj = kInf;
                    continue;
                }
                reproj = std::max(reproj, std::hypot(q.x - sampleCoord(si, S), q.y - sampleCoord(sj, S)));
                if (c.splat && !amb[p]) {
                    const std::size_t s = static_cast<std::size_t>(sj) * cols + si;
                    if (sref.mesh[s] >= 0 && res.image.depth[p] > sref.depth[s] * (1.0 + 1e-9) + 1e-9) {
                        if (far++ == 0 && example.empty())
                            example = "pixel (row " + std::to_string(py) + ", col " + std::to_string(px) +
                                      "): engine depth " + fmt("%.9g", res.image.depth[p]) + ", nearest " +
                                      fmt("%.9g", sref.depth[s]);
                    }
                }
            }
    }

    // Sensor points with no preimage on the lens model's unfolded branch (own inverse).
    std::int64_t my_invalid = 0;
    if (c.check_invalid) {
        my_invalid = sref.invalid_count;  // computed there once per sub-sample
        if (my_invalid > 0 && rep.invalid_sensor_points == 0)
            problems.push_back("fold region (" + std::to_string(my_invalid) + " sub-samples) not reported invalid");
    }

    SolverStats st;
    if (c.solver && err.empty()) st = solverStats(c, 80);
    const double solver_pct = st.points ? 100.0 * st.recovered / st.points : NAN;
    const double rec_pct = ref_total ? 100.0 * (ref_total - missed) / ref_total : 100.0;
    const double area_err = area > 0 ? 100.0 * (static_cast<double>(got_all) / (S * S) - area) / area : NAN;
    const std::int64_t inadm = inadmissibleCount(rep);

    if (!err.empty()) problems.push_back("render threw: " + err);
    if (refdiff) problems.push_back("REFERENCE self-check: splat and winding disagree at " + std::to_string(refdiff) +
                                    " samples, e.g. " + refdiff_example);
    if (c.expect == Expect::Recover) {
        if (missed) problems.push_back(std::to_string(missed) + " covered sub-samples missed");
        if (st.points && st.recovered != st.points)
            problems.push_back("solver recovered " + std::to_string(st.recovered) + "/" + std::to_string(st.points) +
                               " parent points (" + std::to_string(st.escaped) + " escaped)");
        if (!(reproj < 1e-6)) problems.push_back("reprojection " + fmt("%.3g", reproj) + " px");
    } else {
        const std::int64_t reported = rep.behind_camera + inadm;
        if (reported == 0) problems.push_back("not reported (behind_camera = degenerate = 0, no inadmissible counter)");
    }
    if (extra) problems.push_back(std::to_string(extra) + " sub-samples rendered outside the reference");
    if (wrong) problems.push_back(std::to_string(wrong) + " sub-samples show the rear mesh");
    if (far) problems.push_back(std::to_string(far) + " pixels show a farther surface");
    out.pass = problems.empty();

    char report[48];
    std::snprintf(report, sizeof report, "%lld/%lld/%lld/%lld", static_cast<long long>(rep.behind_camera),
                  static_cast<long long>(inadm), static_cast<long long>(rep.newton_failures),
                  static_cast<long long>(rep.invalid_sensor_points));
    const std::string mdet = std::isnan(c.min_det) ? "-" : fmt("%.2e", c.min_det);
    const std::string ares = std::isnan(area_err) ? "-" : fmt("%.4f", area_err);
    const std::string spct = std::isnan(solver_pct) ? "-" : fmt("%.3f", solver_pct);
    std::printf("%-13s %-5s %-24s %9s %3s %8s %9lld %8.4f %7lld %6lld %5lld %5lld %8s %8s %-15s %s%s (%.1fs)\n",
                c.family.c_str(), c.elem.c_str(), c.param.c_str(), mdet.c_str(), c.admissible ? "yes" : "no",
                spct.c_str(), static_cast<long long>(ref_total), rec_pct, static_cast<long long>(missed),
                static_cast<long long>(extra), static_cast<long long>(far), static_cast<long long>(amb_px), ares.c_str(),
                reproj == 0.0 ? "0" : fmt("%.1e", reproj).c_str(), report, out.pass ? "PASS" : "FAIL",
                c.expect == Expect::Report ? "[report]" : "",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (std::getenv("DICRASTER_HARD_PATHS"))
        std::printf("    paths: linear %lld, bilinear %lld, subdivided %lld, tested %lld, overlaps %lld\n",
                    static_cast<long long>(rep.linear_elements), static_cast<long long>(rep.bilinear_elements),
                    static_cast<long long>(rep.subdivided_elements), static_cast<long long>(rep.samples_tested),
                    static_cast<long long>(rep.tile_overlaps));
    if (std::getenv("DICRASTER_HARD_TIMING"))
        std::printf("    timing: render %.2f s, splat %.2f s (%lld solves)\n", rep.geometry_seconds + rep.raster_seconds,
                    sref.seconds, static_cast<long long>(sref.solves));
    std::fflush(stdout);
    if (c.check_invalid)
        std::printf("    invalid sub-samples (fold): engine %lld, independent inverse %lld\n",
                    static_cast<long long>(rep.invalid_sensor_points), static_cast<long long>(my_invalid));
    if (!out.pass) {
        std::string n = c.family + " " + c.elem + " " + c.param + ": ";
        for (std::size_t k = 0; k < problems.size(); ++k) n += (k ? "; " : "") + problems[k];
        if (!example.empty()) n += "; first mismatch " + example;
        out.note = n;
        std::printf("    FAIL: %s\n", n.c_str());
        std::fflush(stdout);
        g_failures.push_back(n);
    }
    return out;
}

// =====================================================================================================
// Midside-node bulge sweeps
// =====================================================================================================
void familyBulge(bool quick, std::vector<Outcome>& out) {
    std::printf("\n== Admissibility limits (independent: bisection on min det J over a 201^2 parent grid,\n"
                "   refined around the minimum, own shape-function derivatives; unit edge) ==\n");
    std::printf("%-6s %-9s %14s\n", "Elem", "Bulge", "limit f*/L");
    const Elem elems[3] = {Elem::Tri6, Elem::Quad8, Elem::Quad9};
    double limit[3][2];
    for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 2; ++d) {
            limit[k][d] = bulgeLimit(elems[k], d == 0 ? 1.0 : -1.0);
            std::printf("%-6s %-9s %14.10f\n", ref::name(elems[k]), d == 0 ? "outward" : "inward", limit[k][d]);
        }
    printHeader("Bulge sweeps (midside nodes moved radially by f, up to and past the limit f*)",
                "Single element, largest extent 300 px, tilted 30 deg about x and 10 deg about z at z = 400 mm,\n"
                "fx = 9434 px, 384 x 384, SS = 2. Reference: winding mask of the projected boundary (chord error\n"
                "< 1e-8 px) and the forward-sampling reference; solver: 81^2 parent grid. Past f* the element\n"
                "is inadmissible: it must be reported per element and nothing may be rendered wrongly.\n"
                "Columns: Report b/d/n/i = behind_camera / degenerate+inadmissible / newton_failures / invalid.");
    const double factors[] = {0.25, 0.5, 0.75, 0.9, 0.99, 0.999, 1.05, 1.25};
    // Quick: admissible rows near the limit and the first inadmissible one (reported per element).
    for (int k = 0; k < 3; ++k)
        for (int d = 0; d < 2; ++d)
            for (double f : factors) {
                const bool in_quick = f == 0.5 || f == 0.99 || f == 0.999 || f == 1.05;
                if (quick && !in_quick) continue;
                const double frac = f * limit[k][d] * (d == 0 ? 1.0 : -1.0);
                const auto planar = bulgedElement(elems[k], frac);
                Case c;
                c.family = "bulge";
                c.elem = ref::name(elems[k]);
                c.param = fmt(d == 0 ? "out %.4g f*" : "in %.4g f*", f) + fmt(" (%.4f L)", std::fabs(frac));
                c.W = c.H = quick ? 256 : 384;
                c.cam = standardCamera(c.W, c.H, 9434.0);
                c.meshes = {placeElement(elems[k], planar, c.cam, quick ? 200.0 : 300.0, 400.0,
                                         ref::matMul(ref::rotX(30 * kDeg), ref::rotZ(10 * kDeg)))};
                c.min_det = minDetJ2D(elems[k], planar, 400);
                c.admissible = c.min_det > 0.0;
                c.expect = c.admissible ? Expect::Recover : Expect::Report;
                c.winding = c.admissible;
                c.quick = in_quick;
                out.push_back(evaluate(c));
            }
}

int runHardCases(bool quick) {
    const auto t0 = std::chrono::steady_clock::now();
    std::printf("dicraster-verify --hard%s: the hard-case suite.\n", quick ? " --quick" : "");
    if (quick)
        std::printf("QUICK SUBSET (make test): a cheap selection of every family's rows; the full suite is\n"
                    "`dicraster-verify --hard`.\n");
    std::vector<Outcome> out;
    using Family = void (*)(bool, std::vector<Outcome>&);
    const std::pair<const char*, Family> families[] = {
        {"bulge", familyBulge},         {"grazing", familyGrazing},       {"camera plane", familyCameraPlane},
        {"distortion", familyDistortion}, {"scale", familyScale},         {"depth fight", familyDepthFight},
        {"self-occlusion", familySelfOcclusion}, {"tolerance", familyTolerance}};
    for (const auto& [name, fn] : families) {
        const auto tf = std::chrono::steady_clock::now();
        try {
            fn(quick, out);
        } catch (const std::exception& ex) {
            std::printf("family %s aborted: %s  FAIL\n", name, ex.what());
            out.push_back({false, false, std::string(name) + " aborted"});
            g_failures.push_back(std::string(name) + " aborted: " + ex.what());
        }
        std::printf("(%s: %.1f s)\n", name, std::chrono::duration<double>(std::chrono::steady_clock::now() - tf).count());
    }
    int passed = 0, failed = 0;
    for (const auto& o : out)
        if (!o.skipped) (o.pass ? passed : failed)++;
    if (!g_failures.empty()) {
        std::printf("\nFailing rows (findings for the engine):\n");
        for (const auto& f : g_failures) std::printf("  - %s\n", f.c_str());
    }
    std::printf("\ndicraster-verify --hard%s: %d passed, %d failed (%.1f s)\n", quick ? " --quick" : "", passed, failed,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return failed;
}

}  // namespace verify::hard
