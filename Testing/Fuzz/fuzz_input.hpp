// Decoding fuzzer bytes into parameters, shared by the harnesses. Compiler-independent (clang's
// FuzzedDataProvider is not available to the GCC replay build), and total: every byte string,
// including the empty one, decodes to something, and an exhausted input reads as zeros, so a
// truncated input still decodes to the prefix it shares with the full one.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace dicraster::fuzz {

// A finding: the fuzzer records the input (abort is a crash to libFuzzer), the replay test fails.
[[noreturn]] inline void finding(const char* what, double a = 0.0, double b = 0.0) {
    std::fprintf(stderr, "FUZZ FINDING: %s (%.17g, %.17g)\n", what, a, b);
    std::fflush(stderr);
    std::abort();
}

class FuzzInput {
public:
    FuzzInput(const std::uint8_t* data, std::size_t size) : p_(data), n_(size) {}

    bool exhausted() const { return n_ == 0; }

    std::uint8_t byte() {
        if (n_ == 0) return 0;
        --n_;
        return *p_++;
    }
    std::uint32_t u32() {
        std::uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v = (v << 8) | byte();
        return v;
    }
    // lo..hi inclusive, from one byte when the range fits in one (keeps inputs short).
    int intIn(int lo, int hi) {
        if (hi <= lo) return lo;
        const std::uint32_t range = static_cast<std::uint32_t>(hi - lo) + 1u;
        const std::uint32_t raw = range <= 256 ? byte() : u32();
        return lo + static_cast<int>(raw % range);
    }
    bool flag() { return byte() & 1u; }
    // True for about `percent` % of byte values; a zero byte (exhausted input) reads as false.
    bool chance(int percent) { return byte() >= 256 - percent * 256 / 100; }

    double unit() { return u32() / 4294967296.0; }  // [0, 1)
    double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }

    // Values a solver's output or a hand-edited file may hold, chosen to reach overflow in squares
    // (1e160), cancellation (1e15), denormals and the non-finite values validation must refuse.
    double special() {
        static constexpr double kInf = std::numeric_limits<double>::infinity();
        static constexpr double kValues[] = {
            0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 1e-300, -1e-300,
            std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::min(),
            std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
            1e160, -1e160, 1e15, -1e15, 1e8, -1e8, 1e-8, 3e9, -3e9,
            kInf, -kInf, std::numeric_limits<double>::quiet_NaN()};
        return kValues[byte() % (sizeof(kValues) / sizeof(kValues[0]))];
    }
    double raw() {
        std::uint64_t bits = (static_cast<std::uint64_t>(u32()) << 32) | u32();
        double v;
        std::memcpy(&v, &bits, sizeof v);
        return v;
    }
    // Mostly uniform in [lo, hi]; about 1 in 10 a special value, 1 in 40 any bit pattern.
    double value(double lo, double hi) {
        const std::uint8_t tag = byte();
        if (tag < 230) return uniform(lo, hi);
        if (tag < 250) return special();
        return raw();
    }
    // Like value() but never non-finite or beyond +-limit: for parameters whose extremes are not
    // the point of the test (they would only be refused by validation).
    double bounded(double lo, double hi, double limit) {
        const double v = value(lo, hi);
        return std::isfinite(v) && std::abs(v) <= limit ? v : lo;
    }

private:
    const std::uint8_t* p_;
    std::size_t n_;
};

}  // namespace dicraster::fuzz
