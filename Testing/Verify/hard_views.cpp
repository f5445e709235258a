// dicraster-verify --hard: views that stress the projection: grazing angles, elements crossing or
// reaching towards the camera plane z = 0, edge-on elements, and strong lens distortion including
// the sensor regions where the Brown-Conrady model folds over. See hard_cases.hpp.
#include "hard_cases.hpp"

#include <cmath>
#include <cstdio>
#include <map>

namespace verify::hard {

using ref::Elem;
using ref::P2;
using ref::P3;

namespace {

ref::RefMesh single(Elem e, std::vector<P3> nodes) {
    ref::RefMesh m;
    m.type = e;
    m.nodes = std::move(nodes);
    for (int i = 0; i < ref::nodeCount(e); ++i) m.conn.push_back(i);
    return m;
}
}  // namespace

ref::RefMesh plateMesh(Elem e, int nx, int ny, double hx, double hy, double warp, const std::array<double, 9>& R,
                       const P3& t) {
    std::map<std::pair<int, int>, int> id;
    std::vector<P2> pts;
    auto node = [&](int a, int b) {
        auto it = id.find({a, b});
        if (it != id.end()) return it->second;
        const double x = -hx + hx * a / nx, y = -hy + hy * b / ny;
        pts.push_back({x + warp * std::sin(2.1 * y / hy + 0.3), y + warp * std::sin(1.7 * x / hx - 0.2)});
        id[{a, b}] = static_cast<int>(pts.size()) - 1;
        return id[{a, b}];
    };
    ref::RefMesh m;
    m.type = e;
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j) {
            const int a = 2 * i, b = 2 * j;
            if (!ref::isTriangle(e)) {
                m.conn.insert(m.conn.end(), {node(a, b), node(a + 2, b), node(a + 2, b + 2), node(a, b + 2)});
                if (ref::isQuadratic(e))
                    m.conn.insert(m.conn.end(), {node(a + 1, b), node(a + 2, b + 1), node(a + 1, b + 2), node(a, b + 1)});
                if (e == Elem::Quad9) m.conn.push_back(node(a + 1, b + 1));
            } else {
                m.conn.insert(m.conn.end(), {node(a, b), node(a + 2, b), node(a + 2, b + 2)});
                if (ref::isQuadratic(e)) m.conn.insert(m.conn.end(), {node(a + 1, b), node(a + 2, b + 1), node(a + 1, b + 1)});
                m.conn.insert(m.conn.end(), {node(a, b), node(a + 2, b + 2), node(a, b + 2)});
                if (ref::isQuadratic(e)) m.conn.insert(m.conn.end(), {node(a + 1, b + 1), node(a + 1, b + 2), node(a, b + 1)});
            }
        }
    m.nodes = ref::place(pts, R, t);
    return m;
}

// =====================================================================================================
void familyGrazing(bool quick, std::vector<Outcome>& out) {
    printHeader("Grazing views (element normal at theta to the view ray through its centroid)",
                "Planar element, 300 px wide, rotated by theta about the camera x axis (after 15 deg in-plane),\n"
                "centroid on the optical axis at z = 400 mm, fx = 1000 px (strong perspective: the element spans\n"
                "z = 400 +- 60 sin(theta) mm), 384 x 384, SS = 4. References: winding mask and forward sampling.");
    struct Shape {
        Elem e;
        double f;  // bulge fraction of the limit
    };
    const Shape shapes[] = {{Elem::Quad8, 0.0}, {Elem::Tri6, 0.5}, {Elem::Quad9, -0.5}};
    const double angles[] = {80.0, 85.0, 88.0, 89.0, 89.5, 89.9};
    for (const auto& sh : shapes)
        for (double th : angles) {
            const bool in_quick = th == 85.0 || th == 89.9;
            if (quick && !in_quick) continue;
            const double f = sh.f == 0.0 ? 0.0 : sh.f * bulgeLimit(sh.e, sh.f > 0 ? 1.0 : -1.0);
            const auto planar = bulgedElement(sh.e, f);
            Case c;
            c.family = "grazing";
            c.elem = ref::name(sh.e);
            c.param = fmt("theta %.1f deg", th) + (f == 0.0 ? "" : fmt(f > 0 ? " out %.3fL" : " in %.3fL", std::fabs(f)));
            c.W = c.H = 384;
            c.S = 4;
            c.cam = standardCamera(c.W, c.H, 1000.0);
            c.meshes = {placeElement(sh.e, planar, c.cam, 300.0, 400.0, ref::matMul(ref::rotX(th * kDeg), ref::rotZ(15 * kDeg)))};
            c.min_det = minDetJ2D(sh.e, planar, 400);
            c.quick = in_quick;
            out.push_back(evaluate(c));
        }
}

// =====================================================================================================
void familyCameraPlane(bool quick, std::vector<Outcome>& out) {
    printHeader("Camera plane: elements crossing z = 0, curved edges reaching towards it, edge-on elements",
                "384 x 384, SS = 2. Crossing: a 200 mm quad8/tri6/quad9 (and tri3/quad4) plate tilted 70 deg\n"
                "about x with its centroid at z = 50 mm (part of it behind the camera): its visible part must be\n"
                "drawn (the reference keeps roots with z > 0 only). Near: every node and the\n"
                "whole element in front (min z = 20 mm), but the projected Bezier control point of one curved\n"
                "edge is behind the camera. Edge-on: planar element in a plane through the optical centre.");
    // Crossing z = 0.
    for (Elem e : {Elem::Quad8, Elem::Tri6, Elem::Quad9, Elem::Tri3, Elem::Quad4}) {
        {
            const Expect ex = Expect::Recover;
            const bool in_quick = e == Elem::Quad8 || e == Elem::Tri3;
            if (quick && !in_quick) continue;
            Case c;
            c.family = "crossing z=0";
            c.elem = ref::name(e);
            c.param = "tilt 70, z_c 50 mm";
            c.W = c.H = 384;
            c.cam = standardCamera(c.W, c.H, 400.0);
            const auto planar = bulgedElement(e, 0.0);
            P2 g;  // corner centroid: the plate's centre sits at z_c
            for (int k = 0; k < ref::cornerCount(e); ++k)
                g.x += planar[k].x / ref::cornerCount(e), g.y += planar[k].y / ref::cornerCount(e);
            std::vector<P2> q;
            for (const auto& p : planar) q.push_back({200.0 * (p.x - g.x), 200.0 * (p.y - g.y)});
            auto m = single(e, ref::place(q, ref::matMul(ref::rotX(70 * kDeg), ref::rotZ(5 * kDeg)), {5.0, 0.0, 50.0}));
            P2 mean;
            for (auto& p : m.nodes) mean.x += p.x / m.nodes.size(), mean.y += p.y / m.nodes.size();
            for (auto& p : m.nodes) p.x -= mean.x, p.y -= mean.y;
            c.meshes = {m};
            c.min_det = minDetJ3D(e, m.nodes.data(), 200);
            c.expect = ex;
            c.winding = false;  // the boundary passes through infinity
            c.quick = in_quick;
            out.push_back(evaluate(c));
        }
    }
    // Curved edge towards the camera: corners at z = 60, the midside node of edge 0 at z_m.
    for (Elem e : {Elem::Quad8, Elem::Quad9, Elem::Tri6}) {
        for (double zm : {35.0, 20.0}) {
            const bool in_quick = true;
            if (quick && !in_quick) continue;
            auto planar = bulgedElement(e, 0.0);
            std::vector<P3> nodes;
            P2 g;
            for (int k = 0; k < ref::cornerCount(e); ++k) g.x += planar[k].x / ref::cornerCount(e), g.y += planar[k].y / ref::cornerCount(e);
            for (std::size_t i = 0; i < planar.size(); ++i)
                nodes.push_back({80.0 * (planar[i].x - g.x), 80.0 * (planar[i].y - g.y), 60.0});
            const int m = ref::cornerCount(e);  // midside node of edge 0
            nodes[m].z = zm;
            Case c;
            c.family = "near z=0";
            c.elem = ref::name(e);
            c.param = fmt("edge z_m %.0f (W_ctrl %.0f)", zm) + "";
            c.param = fmt("z_mid %.0f, ", zm) + fmt("W_ctrl %.0f", 2 * zm - 60.0);
            c.W = c.H = 384;
            c.cam = standardCamera(c.W, c.H, 250.0);
            c.meshes = {single(e, nodes)};
            c.min_det = minDetJ3D(e, nodes.data(), 200);
            c.winding = false;  // part of the boundary is far off the sensor
            c.quick = in_quick;
            out.push_back(evaluate(c));
        }
    }
    // Edge-on: the plane y_cam = 0 holds the optical centre; its image is the line v = cy = 191.5,
    // which no sub-sample row (v = k/2 + 1/4 - 1/2) lies on: nothing may be drawn.
    for (Elem e : {Elem::Quad8, Elem::Tri6, Elem::Quad9}) {
        const auto planar = bulgedElement(e, e == Elem::Quad8 ? 0.0 : 0.1);
        std::vector<P3> nodes;
        for (const auto& p : planar) nodes.push_back({60.0 * p.x, 0.0, 400.0 + 60.0 * p.y});
        Case c;
        c.family = "edge-on";
        c.elem = ref::name(e);
        c.param = "plane through centre";
        c.W = c.H = 384;
        c.cam = standardCamera(c.W, c.H, 1000.0);
        c.meshes = {single(e, nodes)};
        c.min_det = NAN;
        c.solver = false;  // every parent point projects onto one line
        c.quick = true;
        out.push_back(evaluate(c));
    }
}

// =====================================================================================================
void familyDistortion(bool quick, std::vector<Outcome>& out) {
    printHeader("Strong lens distortion (|k1| up to 0.5 with k2, k3, p1, p2), including the folded region",
                "480 x 360, SS = 2, principal point off-centre. 'plate': an 8 x 8 wavy plate filling the whole\n"
                "field of view beyond the fold radius; reference: forward sampling through the own Brown-\n"
                "Conrady model keeping only roots on the unfolded branch (|x_n| < r*, det > 0), so sensor\n"
                "points where the model folds must stay background and be counted invalid. 'star': a star\n"
                "annulus inside the valid region near a corner, against the forward-distorted boundary's\n"
                "winding mask as well.");
    struct Set {
        const char* name;
        double k1, k2, p1, p2, k3, fx;
    };
    const Set sets[] = {{"barrel k1=-0.5", -0.5, 0.12, 2e-3, -1.5e-3, -0.01, 300.0},
                        {"pincush k1=+0.5", 0.5, -0.35, 1e-3, 1e-3, 0.02, 200.0},
                        {"k1=-0.3 tang", -0.3, 0.05, -3e-3, 2e-3, 0.0, 300.0}};
    for (const auto& d : sets) {
        ref::Pinhole cam = standardCamera(480, 360, d.fx);
        cam.cx += 3.3, cam.cy -= 2.1;
        cam.k1 = d.k1, cam.k2 = d.k2, cam.p1 = d.p1, cam.p2 = d.p2, cam.k3 = d.k3;
        const double rf = foldRadius(d.k1, d.k2, d.k3);
        for (Elem e : {Elem::Quad8, Elem::Tri6}) {
            Case c;
            c.family = "distortion";
            c.elem = ref::name(e);
            c.param = std::string(d.name) + " plate";
            c.W = 480, c.H = 360;
            c.cam = cam;
            c.meshes = {plateMesh(e, 8, 8, 190.0, 150.0, 4.0, ref::rotY(10 * kDeg), {0.0, 0.0, 100.0})};
            c.min_det = NAN;
            c.winding = false;  // the outline is beyond the fold
            c.check_invalid = true;
            // Quick: the plates that pass today (not the pincushion: its inverse misses 330 points).
            c.quick = e == Elem::Quad8 && d.k1 < 0.0;
            if (quick && !c.quick) continue;
            out.push_back(evaluate(c));
        }
        for (Elem e : {Elem::Quad8, Elem::Tri6}) {
            ref::StarAnnulus star;
            ref::RefMesh m;
            m.type = e;
            const auto planar = ref::starAnnulusPlanar(star, e, m.conn);
            // Centre at normalised (0.45, 0.3) r*-scaled, span 0.3 in normalised units.
            const double k = std::isfinite(rf) ? std::min(1.0, 0.55 / 0.6 * rf / 1.05) : 1.0;
            const double z = 2.0 * star.R * (1.0 + star.amplitude) / (0.3 * k);
            m.nodes = ref::place(planar, ref::matMul(ref::rotY(15 * kDeg), ref::rotX(25 * kDeg)),
                                 {0.45 * k * z, 0.3 * k * z, z});
            Case c;
            c.family = "distortion";
            c.elem = ref::name(e);
            c.param = std::string(d.name) + " star";
            c.W = 480, c.H = 360;
            c.cam = cam;
            c.meshes = {m};
            c.min_det = NAN;
            c.quick = true;
            if (quick && !c.quick) continue;
            out.push_back(evaluate(c));
        }
    }
}

}  // namespace verify::hard
