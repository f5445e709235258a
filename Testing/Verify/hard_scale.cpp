// dicraster-verify --hard: extreme sizes (sub-pixel, huge, slivers of aspect 1000), nearly
// coincident meshes (depth fighting) and elements that occlude themselves (twisted and curved
// shells whose projection folds). See hard_cases.hpp.
#include "hard_cases.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

namespace verify::hard {

using ref::Elem;
using ref::P2;
using ref::P3;

namespace {

// Deterministic uniform numbers in [0, 1) (a fixed LCG: the suite must not vary between runs).
struct Lcg {
    std::uint64_t s = 0x9E3779B97F4A7C15ull;
    double operator()() {
        s = s * 6364136223846793005ull + 1442695040888963407ull;
        return static_cast<double>(s >> 11) * (1.0 / 9007199254740992.0);
    }
};

// Elements given by their pixel-space nodes, in the plane z = Z0 parallel to the sensor of an
// identity-pose camera: the projection is a similarity, so Green's theorem on the pixel nodes is
// the exact projected area.
ref::RefMesh parallelMesh(Elem e, const std::vector<std::vector<P2>>& px, const ref::Pinhole& cam, double Z0,
                          double& area) {
    ref::RefMesh m;
    m.type = e;
    area = 0.0;
    for (const auto& el : px) {
        for (const auto& p : el) {
            m.conn.push_back(static_cast<int>(m.nodes.size()));
            m.nodes.push_back(ref::backProject(cam, p, Z0));
        }
        area += std::fabs(ref::greenAreaCentroid(e, el).area);
    }
    return m;
}

// Planar element (unit construction) rotated by `angle`, scaled to `size` px, centred at c.
std::vector<P2> pixelElement(Elem e, double f, double size, double angle, P2 c) {
    auto p = bulgedElement(e, f);
    P2 mean;
    double ext = 0.0;
    for (const auto& q : p) mean.x += q.x / p.size(), mean.y += q.y / p.size();
    for (const auto& q : p) ext = std::max({ext, std::fabs(q.x - mean.x), std::fabs(q.y - mean.y)});
    const double k = 0.5 * size / ext, cs = std::cos(angle), sn = std::sin(angle);
    for (auto& q : p) {
        const double x = k * (q.x - mean.x), y = k * (q.y - mean.y);
        q = {c.x + cs * x - sn * y, c.y + sn * x + cs * y};
    }
    return p;
}
}  // namespace

// =====================================================================================================
void familyScale(bool quick, std::vector<Outcome>& out) {
    printHeader("Scale: sub-pixel elements, a huge element, slivers of aspect ratio 1000",
                "Elements in a plane parallel to the sensor (z = 500 mm, fx = 9434 px, identity pose), so the\n"
                "exact projected area is Green's theorem on the pixel-space nodes ('Area%' = covered sub-\n"
                "samples / SS^2 against it). Sub-pixel: 12 x 12 separate elements of the given size at random\n"
                "rotations and sub-pixel offsets, outward bulge 0.3 f*, SS = 8. Huge: one quad9 over > 1e7\n"
                "sub-samples (2000 x 2000, SS = 2; full run only; winding reference only). Slivers: 600 x 0.6 px\n"
                "at several angles (straight, and bent by 20 px), 640 x 640, SS = 4.");
    const double Z0 = 500.0;
    for (Elem e : {Elem::Tri6, Elem::Quad8, Elem::Quad9}) {
        const double f = 0.3 * bulgeLimit(e, 1.0);
        for (double size : {0.1, 0.3, 0.5, 1.0}) {
            Case c;
            c.family = "sub-pixel";
            c.elem = ref::name(e);
            c.param = fmt("%.1f px x 144", size);
            c.W = c.H = 40;
            c.S = 8;
            c.cam = standardCamera(c.W, c.H, 9434.0);
            Lcg rnd;
            std::vector<std::vector<P2>> els;
            for (int i = 0; i < 12; ++i)
                for (int j = 0; j < 12; ++j)
                    els.push_back(pixelElement(e, f, size, 2.0 * kPi * rnd(), {3.0 + 3.0 * i + rnd(), 3.0 + 3.0 * j + rnd()}));
            c.meshes = {parallelMesh(e, els, c.cam, Z0, c.area)};
            c.min_det = minDetJ2D(e, bulgedElement(e, f), 200);
            c.quick = size == 0.1 || size == 0.5;
            if (quick && !c.quick) continue;
            out.push_back(evaluate(c));
        }
    }
    // Large (quick) and huge (full) single elements.
    for (int big = 0; big < 2; ++big) {
        if (quick && big) continue;
        Case c;
        const Elem e = big ? Elem::Quad9 : Elem::Quad8;
        c.family = big ? "huge" : "large";
        c.elem = ref::name(e);
        c.W = c.H = big ? 2000 : 512;
        c.S = big ? 2 : 4;
        const double size = big ? 1900.0 : 480.0;
        c.param = fmt("%.0f px", size) + fmt(", SS %.0f", c.S);
        c.cam = standardCamera(c.W, c.H, 9434.0);
        const double f = 0.3 * bulgeLimit(e, 1.0);
        c.meshes = {parallelMesh(e, {pixelElement(e, f, size / 1.1, 0.05, {c.cam.cx + 0.37, c.cam.cy - 0.21})}, c.cam, Z0, c.area)};
        c.min_det = minDetJ2D(e, bulgedElement(e, f), 200);
        c.splat = !big;  // the winding mask is the reference for 1.6e7 sub-samples
        c.quick = !big;
        out.push_back(evaluate(c));
    }
    // Slivers: 600 x 0.6 px.
    struct Sliver {
        Elem e;
        double bend;
    };
    for (const Sliver sl : {Sliver{Elem::Quad8, 0.0}, Sliver{Elem::Quad8, 20.0}, Sliver{Elem::Quad9, 20.0},
                            Sliver{Elem::Tri6, 0.0}, Sliver{Elem::Tri6, 20.0}}) {
        for (double ang : {0.0, 0.05, 30.0, 45.0, 90.0}) {
            const bool in_quick = ang == 0.05 || ang == 30.0;
            if (quick && !in_quick) continue;
            const double L = 600.0, w = 0.6, a = ang * kDeg;
            const P2 c0{319.5 + 0.13, 319.5 + 0.29};
            auto at = [&](double x, double y) {  // sliver frame -> pixels
                const double yb = y + sl.bend * (1.0 - 4.0 * x * x / (L * L));
                return P2{c0.x + std::cos(a) * x - std::sin(a) * yb, c0.y + std::sin(a) * x + std::cos(a) * yb};
            };
            std::vector<P2> px;
            if (ref::isTriangle(sl.e)) {
                // Base 600 px, apex 0.6 px above the point 40 % along it.
                const double xa = -L / 2 + 0.4 * L;
                px = {at(-L / 2, 0), at(L / 2, 0), at(xa, w), at(0, 0), at(0.5 * (L / 2 + xa), w / 2),
                      at(0.5 * (xa - L / 2), w / 2)};
            } else {
                px = {at(-L / 2, -w / 2), at(L / 2, -w / 2), at(L / 2, w / 2), at(-L / 2, w / 2),
                      at(0, -w / 2),      at(L / 2, 0),      at(0, w / 2),     at(-L / 2, 0)};
                if (sl.e == Elem::Quad9) px.push_back(at(0, 0));
            }
            Case c;
            c.family = "sliver";
            c.elem = ref::name(sl.e);
            c.param = fmt("1000:1 at %.2f deg", ang) + (sl.bend ? ", bent" : "");
            c.W = c.H = 640;
            c.S = 4;
            c.cam = standardCamera(c.W, c.H, 9434.0);
            c.meshes = {parallelMesh(sl.e, {px}, c.cam, Z0, c.area)};
            c.min_det = minDetJ2D(sl.e, px, 400);
            c.admissible = c.min_det > 0.0;
            c.quick = in_quick;
            out.push_back(evaluate(c));
        }
    }
}

// =====================================================================================================
void familyDepthFight(bool quick, std::vector<Outcome>& out) {
    printHeader("Depth fighting: two nearly coincident meshes, the front one must win everywhere",
                "640 x 400, SS = 2, fx = 9434 px. Front: a quad8/quad9 star annulus (value 1); rear: the same\n"
                "outline grown by 3 % (visible around it) as another element type and tessellation (value 5),\n"
                "in a parallel plane tilted 25/15 deg, delta = eps x (scene depth range) behind along the\n"
                "normal. Reference: forward sampling with depth test, and the winding masks composed front over\n"
                "rear. Also rendered with threads = 1 and tile 5, and with the mesh order reversed: the images\n"
                "must be bit-identical (eps = 0, identical surfaces: threads and tiles only; which surface wins\n"
                "then may depend on the mesh order, which is noted).");
    const auto R = ref::matMul(ref::rotY(15 * kDeg), ref::rotX(25 * kDeg));
    const double nz[3] = {R[2], R[5], R[8]};  // plane normal in camera coordinates
    struct Pair {
        Elem front, rear;
        int rear_theta;
    };
    for (const Pair pr : {Pair{Elem::Quad8, Elem::Tri6, 36}, Pair{Elem::Quad9, Elem::Quad9, 40}}) {
        for (double eps : {1e-6, 1e-9, 0.0}) {
            const bool in_quick = true;  // all pass today; kept cheap
            if (quick && !in_quick) continue;
            Case c;
            c.family = "depth fight";
            c.elem = ref::name(pr.front);
            c.param = std::string("rear ") + ref::name(pr.rear) + fmt(", eps %.0e", eps);
            c.W = 640, c.H = 400;
            c.cam = standardCamera(c.W, c.H, 9434.0);
            ref::StarAnnulus fs, rs;
            rs.R = eps == 0.0 ? fs.R : 1.03 * fs.R;
            rs.n_theta = eps == 0.0 ? fs.n_theta : pr.rear_theta;
            const Elem rear_e = eps == 0.0 ? pr.front : pr.rear;
            const double Z = 9434.0 * 2.0 * fs.R * 1.2 / (0.7 * c.H);
            ref::RefMesh f, r;
            f.type = pr.front;
            r.type = rear_e;
            f.nodes = ref::place(ref::starAnnulusPlanar(fs, pr.front, f.conn), R, {0.0, 0.0, Z});
            const auto rp = ref::starAnnulusPlanar(rs, rear_e, r.conn);
            double zmin = 1e300, zmax = -1e300;
            for (const auto& p : f.nodes) zmin = std::min(zmin, p.z), zmax = std::max(zmax, p.z);
            r.nodes = ref::place(rp, R, {0.0, 0.0, Z});
            for (const auto& p : r.nodes) zmin = std::min(zmin, p.z), zmax = std::max(zmax, p.z);
            const double delta = eps * (zmax - zmin);
            for (auto& p : r.nodes) p.x += delta * nz[0], p.y += delta * nz[1], p.z += delta * nz[2];
            c.meshes = {f, r};
            c.min_det = NAN;
            c.determinism = true;
            c.solver = false;
            c.winding = eps > 0.0;
            c.quick = in_quick;
            c.tie = eps == 0.0;
            if (c.tie) c.param += " (tie)";
            out.push_back(evaluate(c));
        }
    }
}

// =====================================================================================================
void familySelfOcclusion(bool quick, std::vector<Outcome>& out) {
    printHeader("Self-occlusion: curved shells and twisted elements whose projection folds",
                "One element, 200 px across at z = 400 mm, fx = 1000 px, 320 x 320, SS = 1 (truth at every\n"
                "sample). Dome: corners in a plane, midside nodes raised by h/2 and quad9's centre by h (tri6:\n"
                "midsides by h), viewed at phi from its normal: phi < 90 looks at the convex side, so that near\n"
                "grazing the bulge hides the element's far part; phi > 90 at the concave side. Twist: the\n"
                "hyperbolic paraboloid z = tau x y / a. Reference: forward sampling with depth test; 'Far' =\n"
                "pixels where the engine shows a farther sheet of the element than the nearest one.");
    struct Shell {
        Elem e;
        bool twist;
        double h;  // dome height / half-width, or twist tau
    };
    const Shell shells[] = {{Elem::Quad9, false, 0.3}, {Elem::Quad9, false, 0.6}, {Elem::Quad8, false, 0.6},
                            {Elem::Tri6, false, 0.6},  {Elem::Quad9, true, 0.5},  {Elem::Quad8, true, 1.0}};
    for (const auto& sh : shells)
        for (double phi : {60.0, 75.0, 85.0, 90.0, 100.0, 120.0}) {
            // Quick: both sides and the edge-on view (the twist's fold runs through the element).
            const bool in_quick = phi == 60.0 || phi == 90.0 || phi == 120.0;
            if (quick && !in_quick) continue;
            const double a = 1.0;
            auto planar = bulgedElement(sh.e, 0.0);
            P2 g;
            const int nc = ref::cornerCount(sh.e);
            for (int k = 0; k < nc; ++k) g.x += planar[k].x / nc, g.y += planar[k].y / nc;
            std::vector<P3> local;
            for (std::size_t i = 0; i < planar.size(); ++i) {
                const double x = 2.0 * (planar[i].x - g.x), y = 2.0 * (planar[i].y - g.y);
                double z;
                if (sh.twist) z = sh.h * x * y / a;
                else if (ref::isTriangle(sh.e)) z = static_cast<int>(i) >= nc ? sh.h : 0.0;
                else z = static_cast<int>(i) < nc ? 0.0 : (i == 8 ? sh.h : 0.5 * sh.h);
                local.push_back({x, y, z});
            }
            // Scale to 200 px at z = 400, rotate about x by phi (the normal +z turns away from
            // the camera axis), centre the element's nodes on the optical axis.
            const double k = 100.0 * 400.0 / 1000.0;
            const auto Rm = ref::rotX(phi * kDeg);
            ref::RefMesh m;
            m.type = sh.e;
            P3 mean;
            for (const auto& p : local) {
                const P3 q{k * p.x, k * p.y, k * p.z};
                const P3 r{Rm[0] * q.x + Rm[1] * q.y + Rm[2] * q.z, Rm[3] * q.x + Rm[4] * q.y + Rm[5] * q.z,
                           Rm[6] * q.x + Rm[7] * q.y + Rm[8] * q.z};
                m.nodes.push_back(r);
                mean.x += r.x / local.size(), mean.y += r.y / local.size(), mean.z += r.z / local.size();
            }
            for (auto& p : m.nodes) p.x -= mean.x, p.y -= mean.y, p.z += 400.0 - mean.z;
            for (int i = 0; i < ref::nodeCount(sh.e); ++i) m.conn.push_back(i);
            Case c;
            c.family = sh.twist ? "twist" : "dome";
            c.elem = ref::name(sh.e);
            c.param = fmt(sh.twist ? "tau %.1f" : "h/a %.1f", sh.h) + fmt(", phi %.0f deg", phi);
            c.W = c.H = 320;
            c.S = 1;
            c.cam = standardCamera(c.W, c.H, 1000.0);
            c.meshes = {m};
            c.min_det = minDetJ3D(sh.e, m.nodes.data(), 200);
            c.admissible = c.min_det > 0.0;
            c.winding = false;  // the projection folds: the boundary does not bound the image
            c.quick = in_quick;
            out.push_back(evaluate(c));
        }
}

}  // namespace verify::hard
