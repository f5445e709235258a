// The memory this machine has for a render, and the refusal of a render that cannot fit (impossible
// sizes): availableMemory() reads /proc/meminfo's MemAvailable and lowers it to the
// room left under this process's cgroup memory limits (cgroup v2 memory.max, v1
// memory.limit_in_bytes, at every level of the hierarchy); requireMemory() compares eq. 37's
// estimate (estimateMemory) with it before anything is allocated and throws InsufficientMemory
// with the numbers: what is needed, what is available, for which camera, and which setting to
// lower. Renderer::render and renderFrames call it, so that std::bad_alloc is never what a user
// is told; the VTK filter calls it with its own estimate of an update.
#pragma once

#include <dicraster/math.hpp>
#include <dicraster/render.hpp>

#include <cstddef>
#include <string>

namespace dicraster {

struct AvailableMemory {
    bool known = false;     // false: nothing could be read (no /proc): nothing is refused
    std::size_t bytes = 0;  // what new allocations can still get, in bytes
    std::string source;     // where `bytes` comes from, for messages ("MemAvailable in /proc/meminfo")
};

// MemAvailable of /proc/meminfo, or less when a memory cgroup of this process (v2 or v1, any level
// up to its hierarchy's root) leaves less room: its limit minus its usage, not counting the
// reclaimable inactive file cache (memory.stat's inactive_file / total_inactive_file). Read anew
// on every call (a few small files; ~20 us).
AvailableMemory availableMemory();
// availableMemory(), or the figure it gave less than a second ago when `needed` (bytes) is under
// an eighth of that: reading costs a few small files (measured 0.43 ms in this project's sandboxed
// VM, where a file read takes ~0.1 ms), more than a small render, and only an estimate near the
// limit needs a fresh figure. Thread-safe.
AvailableMemory availableMemoryFor(std::size_t needed);
// The same from other files: `proc` stands for /proc (meminfo and self/cgroup are read), `cgroup`
// for /sys/fs/cgroup (v2 at cgroup/ or cgroup/unified/, v1 at cgroup/memory/). For tests.
AvailableMemory availableMemory(const std::string& proc, const std::string& cgroup);

// A render refused because its estimate exceeds the available memory (an InputError: the caller's
// sizes and settings are what cannot be honoured).
class InsufficientMemory : public InputError {
public:
    InsufficientMemory(const std::string& message, std::size_t needed_bytes, std::size_t available_bytes)
        : InputError(message), needed(needed_bytes), available(available_bytes) {}
    std::size_t needed, available;
};

// Throws InsufficientMemory when `needed`.total exceeds `available`.bytes (when known):
// "<what> needs about 298 GiB (320000000000 bytes: ...) but 22.9 GiB (...) is available (...);
// to fit, lower ..." naming the parts of the estimate, largest first, with the settings that
// lower each (image size, truth arrays, images held at once; threads, tile size, sub-sampling; the
// mesh). `what` names the render, e.g. "camera 'cam0' (200000 x 200000 px)".
void requireMemory(const MemoryEstimate& needed, const std::string& what, const RenderOptions& options,
                   const AvailableMemory& available);
// The same against availableMemoryFor(needed.total).
void requireMemory(const MemoryEstimate& needed, const std::string& what, const RenderOptions& options);

// "1.5 KiB", "298 GiB": binary units, three significant figures (the Python package's format_bytes).
std::string formatBytes(std::size_t bytes);

}  // namespace dicraster
