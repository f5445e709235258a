// Scene input: node-major surface meshes with time-series displacement (sec. 3.2).
#pragma once

#include <dicraster/element.hpp>
#include <dicraster/shader.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace dicraster {

struct Mesh {
    std::string name;
    ElementType type = ElementType::Tri3;
    std::vector<double> points;             // reference coordinates, node-major (x, y, z)
    std::vector<std::int64_t> connectivity; // element-major, nodeCount(type) per element, VTK order
    // displacements[frame] holds node-major (ux, uy, uz); empty = static mesh, one frame.
    std::vector<std::vector<double>> displacements;
    Shader shader = AnalyticShader{};

    std::int64_t nodeCount() const { return static_cast<std::int64_t>(points.size() / 3); }
    std::int64_t elementCount() const {
        return static_cast<std::int64_t>(connectivity.size()) / dicraster::nodeCount(type);
    }
    int frameCount() const { return displacements.empty() ? 1 : static_cast<int>(displacements.size()); }
};

struct Scene {
    std::vector<Mesh> meshes;

    // Frames in the scene: the largest frame count of its meshes; a static mesh is shown in all.
    int frameCount() const;
    // Channels of the output image; all meshes must agree.
    int channels() const;
};

// World position of parent point (xi, eta) of `element` at `frame` (eq. 19 on the deformed nodes);
// frame < 0 gives the reference configuration, as does any frame of a static mesh. What a truth image needs to know where a pixel's
// material point was and is. Throws InputError for an element or frame index out of range.
Vec3 surfacePoint(const Mesh& mesh, std::int64_t element, double xi, double eta, int frame);

// Throws InputError naming the mesh, array and index of the first problem: point or displacement
// arrays not a multiple of 3 or not matching the node count, non-finite values, connectivity not a
// multiple of the node count or out of range, shader arrays of the wrong size, a missing texture,
// channel counts that differ between meshes, animated meshes whose frame counts differ.
void validate(const Scene& scene);

}  // namespace dicraster
