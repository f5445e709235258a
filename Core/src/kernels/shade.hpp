// Shading after visibility (sec. 3.4): each sub-sample is shaded once, by the element that won its
// depth test, from the parent coordinate stored with it (eq. 31, 33, 34).
#pragma once

#include "../geometry.hpp"
#include "tile_scratch.hpp"
#include "../simd/nodal_shade.hpp"

#include <dicraster/shader.hpp>

namespace dicraster::detail {

template <ElementType T>
Vec3 surfaceNormalTowardsCamera(const PreparedElement<T>& el, double xi, double eta) {
    Vec3 a, b;
    const Vec3 p = surfacePointAndTangents(el.clip, xi, eta, a, b);
    Vec3 normal = a.cross(b);
    const double len = normal.norm();
    if (!(len > 0.0)) return Vec3(0, 0, -1);
    normal /= len;
    return normal.dot(p) > 0.0 ? Vec3(-normal) : normal;
}

// Textures are sampled in a batch per element, so that the sampler can use its SIMD path; with
// `simd`, the texture coordinates of a grey texture are interpolated and compacted by uvRow.
template <ElementType T>
void shadeTexture(const PreparedMesh& mesh, std::size_t element_index, const Overlap& o, std::int32_t k,
                  int channels, bool simd, TileScratch& s) {
    constexpr int n = ElementTraits<T>::kNodes;
    const double* attr = mesh.attributes.data() + element_index * n * mesh.stride;
    if (simd && channels == 1) {
        const auto w = static_cast<std::size_t>(o.x1 - o.x0);
        const std::size_t room = w * static_cast<std::size_t>(o.y1 - o.y0) + kUvRowPadding;
        s.shade_u.resize(room), s.shade_v.resize(2 * room), s.shade_sample.resize(room);
        std::size_t count = 0;
        for (int j = o.y0; j < o.y1; ++j) {
            const std::size_t t = s.index(o.x0, j);
            count += uvRow<T>(attr, s.xi.data() + t, s.eta.data() + t, s.winner.data() + t, w, k, t,
                              s.shade_u.data() + count, s.shade_v.data() + count, s.shade_sample.data() + count);
        }
        if (count == 0) return;
        double* values = s.shade_v.data() + room;
        mesh.sampler->sampleBatch(s.shade_u.data(), s.shade_v.data(), count, values);
        for (std::size_t q = 0; q < count; ++q) s.value[s.shade_sample[q]] = values[q];
        return;
    }
    s.shade_u.clear(), s.shade_v.clear(), s.shade_sample.clear();
    for (int j = o.y0; j < o.y1; ++j) {
        for (int i = o.x0; i < o.x1; ++i) {
            const std::size_t t = s.index(i, j);
            if (s.winner[t] != k) continue;
            double N[n];
            ElementTraits<T>::shape(s.xi[t], s.eta[t], N);
            double u = 0.0, v = 0.0;
            for (int q = 0; q < n; ++q) u += N[q] * attr[2 * q], v += N[q] * attr[2 * q + 1];
            s.shade_u.push_back(u);
            s.shade_v.push_back(v);
            s.shade_sample.push_back(t);
        }
    }
    const std::size_t count = s.shade_sample.size();
    if (count == 0) return;
    if (channels == 1) {
        // Grey: write straight into a gathered buffer, then scatter.
        s.shade_v.resize(2 * count);  // second half: the sampled values
        double* values = s.shade_v.data() + count;
        mesh.sampler->sampleBatch(s.shade_u.data(), s.shade_v.data(), count, values);
        for (std::size_t q = 0; q < count; ++q) s.value[s.shade_sample[q]] = values[q];
        return;
    }
    for (std::size_t q = 0; q < count; ++q)
        mesh.sampler->sample(s.shade_u[q], s.shade_v[q], s.value.data() + s.shade_sample[q] * channels);
}

// Nodal and analytic shading; textures go through shadeTexture.
template <ElementType T, ShaderKind Kind>
    requires(Kind != ShaderKind::Texture)
void shadeSamples(const PreparedMesh& mesh, const PreparedElement<T>& el, std::size_t element_index,
                  const Overlap& o, std::int32_t k, int channels, TileScratch& s) {
    constexpr int n = ElementTraits<T>::kNodes;
    const double* attr = mesh.attributes.data() + element_index * n * mesh.stride;
    const bool lambertian = mesh.analytic && mesh.analytic->function == AnalyticFunction::Lambertian;
    for (int j = o.y0; j < o.y1; ++j) {
        for (int i = o.x0; i < o.x1; ++i) {
            const std::size_t t = s.index(i, j);
            if (s.winner[t] != k) continue;
            double* out = s.value.data() + t * channels;
            const double xi = s.xi[t], eta = s.eta[t];
            double N[n];
            ElementTraits<T>::shape(xi, eta, N);
            if constexpr (Kind == ShaderKind::Nodal) {
                for (int c = 0; c < channels; ++c) {
                    double v = 0.0;
                    for (int q = 0; q < n; ++q) v += N[q] * attr[q * channels + c];
                    out[c] = v;
                }
            } else {
                double u = 0.0, v = 0.0;
                if constexpr (Kind != ShaderKind::AnalyticParent) {
                    for (int q = 0; q < n; ++q) u += N[q] * attr[2 * q], v += N[q] * attr[2 * q + 1];
                }
                const Vec3 normal = lambertian ? surfaceNormalTowardsCamera(el, xi, eta) : Vec3(0, 0, -1);
                const double a = Kind == ShaderKind::AnalyticParent ? xi : u;
                const double b = Kind == ShaderKind::AnalyticParent ? eta : v;
                out[0] = evaluateAnalytic(*mesh.analytic, a, b, normal);
            }
        }
    }
}

// One-channel nodal fields, the common case, go row by row to the SIMD kernel.
template <ElementType T>
void shadeNodalSimd(const PreparedMesh& mesh, std::size_t element_index, const Overlap& o, std::int32_t k,
                    TileScratch& s) {
    const double* attr = mesh.attributes.data() + element_index * ElementTraits<T>::kNodes * mesh.stride;
    const auto n = static_cast<std::size_t>(o.x1 - o.x0);
    for (int j = o.y0; j < o.y1; ++j) {
        const std::size_t t = s.index(o.x0, j);
        shadeNodalRow<T>(attr, s.xi.data() + t, s.eta.data() + t, s.winner.data() + t, n, k, s.value.data() + t);
    }
}

template <ElementType T>
void shade(const PreparedMesh& mesh, const PreparedElement<T>& el, std::size_t element_index,
           const Overlap& o, std::int32_t k, int channels, bool simd, TileScratch& s) {
    switch (mesh.shader) {
        case ShaderKind::Nodal:
            if (simd && channels == 1) return shadeNodalSimd<T>(mesh, element_index, o, k, s);
            return shadeSamples<T, ShaderKind::Nodal>(mesh, el, element_index, o, k, channels, s);
        case ShaderKind::Texture:
            return shadeTexture<T>(mesh, element_index, o, k, channels, simd, s);
        case ShaderKind::AnalyticParent:
            return shadeSamples<T, ShaderKind::AnalyticParent>(mesh, el, element_index, o, k, channels, s);
        case ShaderKind::AnalyticTexture:
            return shadeSamples<T, ShaderKind::AnalyticTexture>(mesh, el, element_index, o, k, channels, s);
    }
}

}  // namespace dicraster::detail
