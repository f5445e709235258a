// The one place where the independent references (references.hpp) are converted to Core types,
// shared by dicraster-verify's cases and the hard-case suite.
#pragma once

#include "references.hpp"

#include <dicraster/camera.hpp>
#include <dicraster/element.hpp>
#include <dicraster/mesh.hpp>
#include <dicraster/shader.hpp>

#include <string>

namespace verify {

inline dicraster::ElementType toCore(ref::Elem e) {
    switch (e) {
        case ref::Elem::Tri3: return dicraster::ElementType::Tri3;
        case ref::Elem::Tri6: return dicraster::ElementType::Tri6;
        case ref::Elem::Quad4: return dicraster::ElementType::Quad4;
        case ref::Elem::Quad8: return dicraster::ElementType::Quad8;
        case ref::Elem::Quad9: return dicraster::ElementType::Quad9;
    }
    return dicraster::ElementType::Tri3;
}

// The reference pinhole as a Core camera; its Brown-Conrady terms unless `d` is given.
// `principal_shift_px` moves the principal point: the self-tests that show the checks can fail.
inline dicraster::Camera coreCamera(int w, int h, const ref::Pinhole& p, dicraster::Distortion d = {},
                                    double principal_shift_px = 0.0) {
    if (d.isIdentity() && (p.k1 != 0 || p.k2 != 0 || p.p1 != 0 || p.p2 != 0 || p.k3 != 0))
        d = dicraster::Distortion::brownConrady(p.k1, p.k2, p.p1, p.p2, p.k3);
    const dicraster::Intrinsics in{p.fx, p.fy, p.cx + principal_shift_px, p.cy + principal_shift_px, p.skew};
    dicraster::Pose pose;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) pose.R(i, j) = p.R[3 * i + j];
    pose.t = dicraster::Vec3(p.t[0], p.t[1], p.t[2]);
    return dicraster::Camera(w, h, in, pose, std::move(d));
}

// The reference mesh as a Core mesh shaded with the constant `value`.
inline dicraster::Mesh coreMesh(const ref::RefMesh& m, double value, std::string name = {}) {
    dicraster::Mesh out;
    out.name = std::move(name);
    out.type = toCore(m.type);
    for (const auto& p : m.nodes) out.points.insert(out.points.end(), {p.x, p.y, p.z});
    out.connectivity.assign(m.conn.begin(), m.conn.end());
    dicraster::AnalyticShader s;
    s.function = dicraster::AnalyticFunction::Constant;
    s.parameters = {value, 0, 0, 0, 0, 0};
    out.shader = s;
    return out;
}

}  // namespace verify
