// Scene builders shared by the Core rendering tests.
#pragma once

#include <dicraster/camera.hpp>
#include <dicraster/mesh.hpp>

#include <functional>

namespace dicraster::testing {

// A structured grid of nx x ny cells of `type` over [x0, x1] x [y0, y1] in parameter space,
// mapped to world by `place` (midside and centre nodes at the mapped parameter midpoints, so an
// affine `place` gives exactly flat elements). Triangles split each cell along its diagonal.
// Nodes run counter-clockwise in (x, y).
inline Mesh gridMesh(ElementType type, int nx, int ny, double x0, double x1, double y0, double y1,
                     const std::function<Vec3(double, double)>& place) {
    Mesh mesh;
    mesh.type = type;
    // A (2 nx + 1) x (2 ny + 1) lattice holds every corner, midside and centre node.
    const int lx = 2 * nx + 1, ly = 2 * ny + 1;
    for (int j = 0; j < ly; ++j)
        for (int i = 0; i < lx; ++i) {
            const Vec3 p = place(x0 + (x1 - x0) * i / (lx - 1), y0 + (y1 - y0) * j / (ly - 1));
            mesh.points.insert(mesh.points.end(), {p.x(), p.y(), p.z()});
        }
    auto id = [lx](int i, int j) { return static_cast<std::int64_t>(j) * lx + i; };
    for (int cj = 0; cj < ny; ++cj)
        for (int ci = 0; ci < nx; ++ci) {
            const int i = 2 * ci, j = 2 * cj;
            const auto a = id(i, j), b = id(i + 2, j), c = id(i + 2, j + 2), d = id(i, j + 2);
            const auto ab = id(i + 1, j), bc = id(i + 2, j + 1), cd = id(i + 1, j + 2), da = id(i, j + 1);
            const auto ac = id(i + 1, j + 1);
            auto& k = mesh.connectivity;
            switch (type) {
                case ElementType::Tri3: k.insert(k.end(), {a, b, c, a, c, d}); break;
                case ElementType::Tri6: k.insert(k.end(), {a, b, c, ab, bc, ac, a, c, d, ac, cd, da}); break;
                case ElementType::Quad4: k.insert(k.end(), {a, b, c, d}); break;
                case ElementType::Quad8: k.insert(k.end(), {a, b, c, d, ab, bc, cd, da}); break;
                case ElementType::Quad9: k.insert(k.end(), {a, b, c, d, ab, bc, cd, da, ac}); break;
            }
        }
    // Drop lattice nodes no element uses (tri3/quad4 use corners only) would change indices;
    // unused nodes are legal input, so they stay.
    return mesh;
}

// Camera at the origin looking along +z (R = I), fx = fy = f, principal point at the centre.
inline Camera frontCamera(int w, int h, double f, Distortion d = {}) {
    return Camera(w, h, Intrinsics{f, f, (w - 1) / 2.0, (h - 1) / 2.0, 0.0}, Pose{}, std::move(d));
}

}  // namespace dicraster::testing
