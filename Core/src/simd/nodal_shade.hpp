// Nodal shading of one row of sub-samples, SIMD across samples (eq. 31: I = sum_i N_i(xi, eta) I_i).
// The scalar reference is shadeSamples<T, ShaderKind::Nodal> (kernels/shade.hpp) with the shape
// functions of ElementTraits<T> (element.hpp); the SIMD file spells the same polynomials out for
// vectors, term for term, so the two agree to rounding.
#pragma once

#include <dicraster/element.hpp>

#include <cstddef>
#include <cstdint>

namespace dicraster::detail {

// For samples [0, n) of a row of the tile buffers: where winner[i] == k, value[i] = the one-channel
// nodal field with node values attr[0 .. nodes) at (xi[i], eta[i]). Other samples are untouched.
template <ElementType T>
void shadeNodalRow(const double* attr, const double* xi, const double* eta, const std::int32_t* winner,
                   std::size_t n, std::int32_t k, double* value);

// The texture coordinates of the samples k won, compacted: for each, in row order, u[c], v[c] and
// sample[c] = first + its offset in the row (the tile index). Returns the count. The outputs must
// have room for n + kUvRowPadding entries.
constexpr std::size_t kUvRowPadding = 8;  // one vector: the widest target's double lanes
template <ElementType T>
std::size_t uvRow(const double* attr, const double* xi, const double* eta, const std::int32_t* winner, std::size_t n,
                  std::int32_t k, std::size_t first, double* u, double* v, std::size_t* sample);

}  // namespace dicraster::detail
