// Shader descriptions (sec. 2.5, eq. 31–34): what intensity a visible parent coordinate gets.
#pragma once

#include <dicraster/texture.hpp>

#include <array>
#include <memory>
#include <variant>
#include <vector>

namespace dicraster {

// Eq. 31: nodal attributes interpolated by the shape functions (perspective-correct for tri3).
struct NodalShader {
    int channels = 1;            // 1–8
    std::vector<double> values;  // node-major: values[node * channels + c]
};

// Eq. 33: a texture sampled at the interpolated nodal texture coordinate.
struct TextureShader {
    std::vector<double> uv;  // node-major (s, t) pairs, VTK/OpenGL convention (texture.hpp)
    std::shared_ptr<const Texture> texture;
    TextureKernel kernel = TextureKernel::CatmullRom;
    KernelEvaluation evaluation = KernelEvaluation::Direct;
};

enum class AnalyticFunction {
    Constant,     // p0
    Linear,       // p0 + p1 a + p2 b
    Quadratic,    // p0 + p1 a + p2 b + p3 a^2 + p4 a b + p5 b^2
    Sinusoidal,   // p0 + p1 sin(2 pi (p2 a + p3 b) + p4)
    Checkerboard, // p0 + p1 * tanh(sin(pi a / p2) sin(pi b / p2) * p3): squares of side p2, edge
                  // sharpness p3 (smoothed so that sub-sampling converges)
    Lambertian,   // p0 + p1 * max(0, n . l), l = -(p2, p3, p4) normalised (light travels along
                  // (p2, p3, p4) in camera coordinates), n the unit surface normal towards the camera
};

// Which coordinates (a, b) the analytic function is evaluated in (eq. 34).
enum class AnalyticDomain { Parent, Texture };

struct AnalyticShader {
    AnalyticFunction function = AnalyticFunction::Constant;
    AnalyticDomain domain = AnalyticDomain::Parent;
    std::array<double, 6> parameters{1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    std::vector<double> uv;  // node-major (s, t) pairs; required for AnalyticDomain::Texture
};

using Shader = std::variant<NodalShader, TextureShader, AnalyticShader>;

// Number of output channels a shader writes.
int shaderChannels(const Shader& shader);

// Evaluates an analytic function at (a, b) with unit normal n (camera coordinates); pure, shared by
// the renderer and by tests that build independent reference images.
double evaluateAnalytic(const AnalyticShader& shader, double a, double b, const Vec3& normal);

}  // namespace dicraster
