#include <dicraster/mesh.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace dicraster {
namespace {

std::string meshLabel(const Mesh& mesh, std::size_t index) {
    std::ostringstream os;
    os << "mesh " << index;
    if (!mesh.name.empty()) os << " ('" << mesh.name << "')";
    return os.str();
}

[[noreturn]] void fail(const std::string& label, const std::string& what) {
    throw InputError(label + ": " + what);
}

// Largest magnitudes accepted. Finite inputs near DBL_MAX overflow to +-inf downstream: nodal
// values and texels are interpolated with weights of magnitude ~1 and summed over up to 64^2
// sub-samples (so 1e300 stays finite); texture coordinates and analytic parameters meet in
// products of up to three factors (the quadratic analytic shader), coordinates in the geometry's
// cubic bounds (x . (x_xi x x_eta)), so those must stay below 1e100. Real data is many orders of
// magnitude inside either bound.
constexpr double kMaxValue = 1e300;
constexpr double kMaxFactor = 1e100;

void requireFinite(const std::vector<double>& values, const std::string& label, const char* array,
                   double limit = kMaxFactor) {
    for (std::size_t i = 0; i < values.size(); ++i) {
        if (!std::isfinite(values[i]))
            fail(label, std::string(array) + "[" + std::to_string(i) + "] is not finite (" +
                            std::to_string(values[i]) + ")");
        if (std::fabs(values[i]) > limit) {
            std::ostringstream os;
            os << array << "[" << i << "] = " << values[i] << " is too large (|value| > " << limit
               << ": it would overflow in the rendering)";
            fail(label, os.str());
        }
    }
}

void requireSize(const std::vector<double>& values, std::size_t expected, const std::string& label,
                 const char* array) {
    if (values.size() != expected)
        fail(label, std::string(array) + " has " + std::to_string(values.size()) +
                        " values, expected " + std::to_string(expected));
}

void validateShader(const Mesh& mesh, const std::string& label) {
    const auto nodes = static_cast<std::size_t>(mesh.nodeCount());
    if (const auto* nodal = std::get_if<NodalShader>(&mesh.shader)) {
        if (nodal->channels < 1 || nodal->channels > 8)
            fail(label, "nodal shader has " + std::to_string(nodal->channels) +
                            " channels; 1 to 8 are supported");
        requireSize(nodal->values, nodes * nodal->channels, label, "nodal values");
        requireFinite(nodal->values, label, "nodal values", kMaxValue);
    } else if (const auto* tex = std::get_if<TextureShader>(&mesh.shader)) {
        if (!tex->texture) fail(label, "texture shader has no texture");
        if (tex->texture->isPrefiltered() && tex->texture->prefilterKernel() != tex->kernel)
            fail(label, "texture holds B-spline coefficients prefiltered for another kernel than the "
                        "shader's; sample it with the kernel it was prefiltered for");
        requireSize(tex->uv, nodes * 2, label, "texture coordinates");
        requireFinite(tex->uv, label, "texture coordinates");
    } else if (const auto* fn = std::get_if<AnalyticShader>(&mesh.shader)) {
        for (std::size_t i = 0; i < fn->parameters.size(); ++i) {
            if (!std::isfinite(fn->parameters[i]))
                fail(label, "analytic shader parameter " + std::to_string(i) + " is not finite");
            if (std::fabs(fn->parameters[i]) > kMaxFactor)
                fail(label, "analytic shader parameter " + std::to_string(i) + " is too large (|value| > 1e100: "
                            "it would overflow in the rendering)");
        }
        if (fn->function == AnalyticFunction::Checkerboard && !(fn->parameters[2] > 0.0))
            fail(label, "checkerboard square size (parameter 2) must be positive");
        if (fn->domain == AnalyticDomain::Texture) {
            requireSize(fn->uv, nodes * 2, label, "texture coordinates");
            requireFinite(fn->uv, label, "texture coordinates");
        }
    }
}

}  // namespace

Vec3 surfacePoint(const Mesh& mesh, std::int64_t element, double xi, double eta, int frame) {
    if (element < 0 || element >= mesh.elementCount())
        throw InputError("element " + std::to_string(element) + " is out of range (the mesh has " +
                         std::to_string(mesh.elementCount()) + " elements)");
    // A static mesh is shown unchanged in every frame of a scene, as the renderer does.
    if (!mesh.displacements.empty() && frame >= mesh.frameCount())
        throw InputError("frame " + std::to_string(frame) + " is out of range (the mesh has " +
                         std::to_string(mesh.frameCount()) + " frames)");
    const double* disp = frame >= 0 && !mesh.displacements.empty() ? mesh.displacements[frame].data() : nullptr;
    return dispatchElement(mesh.type, [&]<ElementType T>() {
        constexpr int n = ElementTraits<T>::kNodes;
        double N[n];
        ElementTraits<T>::shape(xi, eta, N);
        Vec3 p = Vec3::Zero();
        for (int i = 0; i < n; ++i) {
            const std::int64_t node = mesh.connectivity[element * n + i];
            Vec3 x(mesh.points[3 * node], mesh.points[3 * node + 1], mesh.points[3 * node + 2]);
            if (disp) x += Vec3(disp[3 * node], disp[3 * node + 1], disp[3 * node + 2]);
            p += N[i] * x;
        }
        return p;
    });
}

int Scene::frameCount() const {
    int frames = 1;
    for (const auto& m : meshes) frames = std::max(frames, m.frameCount());
    return frames;
}

int Scene::channels() const { return meshes.empty() ? 1 : shaderChannels(meshes.front().shader); }

void validate(const Scene& scene) {
    int animated_frames = 0;
    std::size_t animated_mesh = 0;
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        const std::string label = meshLabel(mesh, m);
        if (mesh.points.size() % 3 != 0)
            fail(label, "points has " + std::to_string(mesh.points.size()) +
                            " values, not a multiple of 3");
        requireFinite(mesh.points, label, "points");
        const int per = nodeCount(mesh.type);
        if (mesh.connectivity.empty()) fail(label, "has no elements");
        if (mesh.connectivity.size() % per != 0)
            fail(label, "connectivity has " + std::to_string(mesh.connectivity.size()) +
                            " entries, not a multiple of " + std::to_string(per) + " (" +
                            std::string(elementName(mesh.type)) + ")");
        const std::int64_t nodes = mesh.nodeCount();
        for (std::size_t i = 0; i < mesh.connectivity.size(); ++i) {
            const std::int64_t id = mesh.connectivity[i];
            if (id < 0 || id >= nodes)
                fail(label, "connectivity[" + std::to_string(i) + "] = " + std::to_string(id) +
                                " is out of range (the mesh has " + std::to_string(nodes) + " nodes)");
        }
        for (std::size_t e = 0; e * per < mesh.connectivity.size(); ++e) {
            const auto* c = mesh.connectivity.data() + e * per;
            for (int i = 0; i < per; ++i)
                for (int j = i + 1; j < per; ++j)
                    if (c[i] == c[j])
                        fail(label, "element " + std::to_string(e) + " uses node " +
                                        std::to_string(c[i]) + " twice");
        }
        for (std::size_t f = 0; f < mesh.displacements.size(); ++f) {
            const std::string array = "displacements[" + std::to_string(f) + "]";
            requireSize(mesh.displacements[f], mesh.points.size(), label, array.c_str());
            requireFinite(mesh.displacements[f], label, array.c_str());
        }
        if (!mesh.displacements.empty()) {
            if (animated_frames == 0) {
                animated_frames = mesh.frameCount();
                animated_mesh = m;
            } else if (animated_frames != mesh.frameCount()) {
                fail(label, "has " + std::to_string(mesh.frameCount()) + " displacement frames but " +
                                meshLabel(scene.meshes[animated_mesh], animated_mesh) + " has " +
                                std::to_string(animated_frames));
            }
        }
        validateShader(mesh, label);
        if (shaderChannels(mesh.shader) != scene.channels())
            fail(label, "shader has " + std::to_string(shaderChannels(mesh.shader)) +
                            " channels but mesh 0 has " + std::to_string(scene.channels()) +
                            "; all meshes of a scene must agree");
    }
}

}  // namespace dicraster
