#include <dicraster/shader.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dicraster {

int shaderChannels(const Shader& shader) {
    if (const auto* nodal = std::get_if<NodalShader>(&shader)) return nodal->channels;
    if (const auto* tex = std::get_if<TextureShader>(&shader))
        return tex->texture ? tex->texture->channels() : 1;
    return 1;
}

double evaluateAnalytic(const AnalyticShader& shader, double a, double b, const Vec3& normal) {
    const auto& p = shader.parameters;
    switch (shader.function) {
        case AnalyticFunction::Constant: return p[0];
        case AnalyticFunction::Linear: return p[0] + p[1] * a + p[2] * b;
        case AnalyticFunction::Quadratic:
            return p[0] + p[1] * a + p[2] * b + p[3] * a * a + p[4] * a * b + p[5] * b * b;
        case AnalyticFunction::Sinusoidal:
            return p[0] + p[1] * std::sin(2.0 * std::numbers::pi * (p[2] * a + p[3] * b) + p[4]);
        case AnalyticFunction::Checkerboard: {
            // tanh of the product of sines: +-1 on the squares, a smooth ramp of width ~1/p3 at
            // their edges, so the image is band-limited enough for sub-sampling to converge.
            const double s = std::sin(std::numbers::pi * a / p[2]) * std::sin(std::numbers::pi * b / p[2]);
            return p[0] + p[1] * std::tanh(p[3] * s);
        }
        case AnalyticFunction::Lambertian: {
            Vec3 light(p[2], p[3], p[4]);
            const double len = light.norm();
            if (!(len > 0.0)) return p[0];
            return p[0] + p[1] * std::max(0.0, normal.dot(-light / len));
        }
    }
    return p[0];
}

}  // namespace dicraster
