// The resolve (eq. 4) at S = 1, one channel: each pixel is its one sample, or the background where
// no element won it. SIMD with streaming stores: the image is written once and not read back by
// the raster loop, so its cache lines need not be fetched first (most of what this step cost, the
// image being larger than the caches). The scalar reference is resolveSingleScalar below.
#pragma once

#include <cstddef>
#include <cstdint>

namespace dicraster::detail {

// rows x n pixels: value and winner rows `stride` apart (the tile buffers), out rows `out_stride`
// apart (the image). Visible to other threads once the call returns.
void resolveSingle(const double* value, const std::int32_t* winner, std::size_t stride, std::size_t rows,
                   std::size_t n, double background, double* out, std::size_t out_stride);

// A tile no element reaches (any S, one channel): every pixel the background, streamed likewise.
void fillBackgroundRows(std::size_t rows, std::size_t n, double background, double* out, std::size_t out_stride);

inline void resolveSingleScalar(const double* value, const std::int32_t* winner, std::size_t stride,
                                std::size_t rows, std::size_t n, double background, double* out,
                                std::size_t out_stride) {
    for (std::size_t j = 0; j < rows; ++j)
        for (std::size_t i = 0; i < n; ++i)
            out[j * out_stride + i] = winner[j * stride + i] >= 0 ? value[j * stride + i] : background;
}

}  // namespace dicraster::detail
