// availableMemory (MemAvailable lowered to the cgroup limits) and requireMemory (the refusal of a
// render whose eq. 37 estimate does not fit, with the numbers): see dicraster/memory.hpp.
#include <dicraster/memory.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <sys/stat.h>
#include <utility>
#include <vector>

namespace dicraster {
namespace {

bool isDirectory(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

// The first line of a small file, or nothing when it cannot be read.
std::optional<std::string> firstLine(const std::string& path) {
    std::ifstream in(path);
    std::string line;
    if (!in || !std::getline(in, line)) return std::nullopt;
    return line;
}

std::optional<std::size_t> parseBytes(const std::string& text) {
    std::size_t value = 0;
    std::size_t used = 0;
    try {
        value = std::stoull(text, &used);
    } catch (const std::exception&) {
        return std::nullopt;
    }
    return used > 0 ? std::optional(value) : std::nullopt;
}

// "key value" lines (memory.stat), or "Key:   value kB" lines (meminfo): the value of `key`.
std::optional<std::size_t> keyedValue(const std::string& path, const std::string& key) {
    std::ifstream in(path);
    std::string name;
    std::size_t value = 0;
    std::string rest;
    while (in >> name >> value) {
        std::getline(in, rest);
        if (name == key) return rest.find("kB") != std::string::npos ? value * 1024 : value;
    }
    return std::nullopt;
}

// A limit this large is no limit (v1 writes 2^63 rounded down to a page for "unlimited").
constexpr std::size_t kNoLimit = std::size_t{1} << 62;

// The room under the limit of one cgroup directory: limit - (usage - inactive file cache).
std::optional<std::size_t> cgroupRoom(const std::string& dir, bool v2) {
    const auto limit = firstLine(dir + (v2 ? "/memory.max" : "/memory.limit_in_bytes"));
    if (!limit || *limit == "max") return std::nullopt;
    const auto bytes = parseBytes(*limit);
    if (!bytes || *bytes >= kNoLimit) return std::nullopt;
    std::size_t usage = 0;
    if (const auto u = firstLine(dir + (v2 ? "/memory.current" : "/memory.usage_in_bytes")))
        usage = parseBytes(*u).value_or(0);
    const std::size_t cache =
        keyedValue(dir + "/memory.stat", v2 ? "inactive_file" : "total_inactive_file").value_or(0);
    usage -= std::min(usage, cache);
    return *bytes > usage ? *bytes - usage : 0;
}

// The smallest room over the cgroup at `relative` under the hierarchy mounted at `root` and every
// cgroup above it. A cgroup namespace (a container) shows its own cgroup as "/" and mounts it at
// `root`, so a path that does not exist under `root` is looked up from `root` itself.
std::optional<std::pair<std::size_t, std::string>> hierarchyRoom(const std::string& root, std::string relative,
                                                                  bool v2) {
    if (!isDirectory(root)) return std::nullopt;
    while (!relative.empty() && relative.back() == '/') relative.pop_back();
    if (!isDirectory(root + relative)) relative.clear();
    std::optional<std::pair<std::size_t, std::string>> best;
    for (;;) {
        const std::string dir = root + relative;
        if (const auto room = cgroupRoom(dir, v2); room && (!best || *room < best->first))
            best = std::pair{*room, std::string(v2 ? "the cgroup v2 limit memory.max of " : "the cgroup v1 limit of ") +
                                        (relative.empty() ? std::string("/") : relative) + ", less its usage"};
        if (relative.empty()) break;
        relative.erase(relative.rfind('/'));
    }
    return best;
}

}  // namespace

AvailableMemory availableMemory(const std::string& proc, const std::string& cgroup) {
    AvailableMemory a;
    if (const auto free = keyedValue(proc + "/meminfo", "MemAvailable:")) {
        a = {true, *free, "MemAvailable in /proc/meminfo"};
    }
    std::ifstream lines(proc + "/self/cgroup");
    std::string line;
    while (std::getline(lines, line)) {
        // hierarchy-id:controllers:path; v2's line is "0::path".
        const auto c1 = line.find(':');
        const auto c2 = c1 == std::string::npos ? c1 : line.find(':', c1 + 1);
        if (c2 == std::string::npos) continue;
        const std::string controllers = line.substr(c1 + 1, c2 - c1 - 1);
        const std::string path = line.substr(c2 + 1);
        std::vector<std::pair<std::string, bool>> roots;
        if (line.compare(0, c1, "0") == 0 && controllers.empty())
            roots = {{cgroup, true}, {cgroup + "/unified", true}};
        else {
            std::stringstream names(controllers);
            for (std::string name; std::getline(names, name, ',');)
                if (name == "memory") roots = {{cgroup + "/memory", false}};
        }
        for (const auto& [root, v2] : roots)
            if (const auto room = hierarchyRoom(root, path, v2); room && (!a.known || room->first < a.bytes))
                a = {true, room->first, room->second};
    }
    return a;
}

AvailableMemory availableMemory() { return availableMemory("/proc", "/sys/fs/cgroup"); }

AvailableMemory availableMemoryFor(std::size_t needed) {
    static std::mutex mutex;
    static AvailableMemory last;
    static std::chrono::steady_clock::time_point when;
    const auto now = std::chrono::steady_clock::now();
    {
        const std::lock_guard lock(mutex);
        if (last.known && now - when < std::chrono::seconds(1) && needed < last.bytes / 8) return last;
    }
    AvailableMemory fresh = availableMemory();
    const std::lock_guard lock(mutex);
    last = fresh;
    when = now;
    return fresh;
}

std::string formatBytes(std::size_t bytes) {
    static const char* const units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    double n = static_cast<double>(bytes);
    std::size_t u = 0;
    while (n >= 1024.0 && u + 1 < std::size(units)) {
        n /= 1024.0;
        ++u;
    }
    char text[32];
    if (u == 0)
        std::snprintf(text, sizeof text, "%zu B", bytes);
    else
        std::snprintf(text, sizeof text, "%.3g %s", n, units[u]);
    return text;
}

void requireMemory(const MemoryEstimate& needed, const std::string& what, const RenderOptions& options,
                   const AvailableMemory& available) {
    if (!available.known || needed.total <= available.bytes) return;
    const auto share = [&](std::size_t part) {
        const double percent = 100.0 * static_cast<double>(part) / static_cast<double>(std::max<std::size_t>(needed.total, 1));
        char text[16];
        std::snprintf(text, sizeof text, percent < 1.0 ? "<1 %%" : "%.0f %%", percent);
        return std::string(text);
    };
    const std::size_t workers = needed.threads * needed.per_thread;
    std::vector<std::pair<std::size_t, std::string>> parts = {
        {needed.frames, "the images take " + formatBytes(needed.frames) + " (" + share(needed.frames) +
                            "): a smaller image size" +
                            (options.truth ? ", no truth arrays (36 bytes a pixel)" : std::string()) +
                            " or fewer images held at once (cameras, frames or jobs in flight)"},
        {workers, "the workers' tile buffers " + formatBytes(workers) + " (" + std::to_string(needed.threads) +
                      " threads x " + formatBytes(needed.per_thread) + ", " + share(workers) +
                      "): fewer threads, smaller tiles or a lower sub-sampling (now " +
                      std::to_string(options.subsampling) + ")"},
        {needed.geometry, "the geometry " + formatBytes(needed.geometry) + " (" + share(needed.geometry) +
                              "): a smaller mesh or fewer jobs in flight"},
    };
    std::stable_sort(parts.begin(), parts.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    std::string message = what + " needs about " + formatBytes(needed.total) + " of memory (" +
                          std::to_string(needed.total) + " bytes) but only " + formatBytes(available.bytes) + " (" +
                          std::to_string(available.bytes) + " bytes) is available (" + available.source +
                          "); to fit, lower what takes the most: ";
    for (std::size_t k = 0; k < parts.size(); ++k) message += (k ? "; " : "") + parts[k].second;
    throw InsufficientMemory(message, needed.total, available.bytes);
}

void requireMemory(const MemoryEstimate& needed, const std::string& what, const RenderOptions& options) {
    requireMemory(needed, what, options, availableMemoryFor(needed.total));
}

}  // namespace dicraster
