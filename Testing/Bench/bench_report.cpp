// --json output of dicraster-bench: every measured row with the machine it ran on, so that runs on
// different machines (and against riley-raster) can be compared without re-reading the tables.
#include "bench_common.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>
#include <thread>

namespace dicraster::bench {
namespace {

std::vector<Row>& rows() {
    static std::vector<Row> r;
    return r;
}

std::string escaped(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += c;
        }
    }
    return "\"" + out + "\"";
}

// JSON has no inf/nan: write null for them.
std::string number(double v) {
    if (!std::isfinite(v)) return "null";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

}  // namespace

void record(Row row) { rows().push_back(std::move(row)); }
const std::vector<Row>& recorded() { return rows(); }

std::string cpuModel() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("model name", 0) == 0) {
            const auto colon = line.find(':');
            if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
        }
    return "unknown";
}

int coreCount() { return static_cast<int>(std::thread::hardware_concurrency()); }

std::string machineTag(bool simd) {
    return cpuModel() + ", " + (simd ? "SIMD " + activeSimdTarget() : std::string("scalar reference kernels"));
}

bool writeJson(const std::string& path, const std::string& command) {
    std::ostringstream o;
    const std::time_t now = std::time(nullptr);
    char date[64];
    std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    o << "{\n  \"tool\": \"dicraster-bench\",\n  \"command\": " << escaped(command) << ",\n  \"date\": \"" << date
      << "\",\n  \"machine\": {\"cpu\": " << escaped(cpuModel()) << ", \"cores\": " << coreCount()
      << ", \"active_simd_target\": " << escaped(activeSimdTarget()) << ", \"simd_targets\": [";
    const auto targets = simdTargets();
    for (std::size_t i = 0; i < targets.size(); ++i) o << (i ? ", " : "") << escaped(targets[i]);
    o << "]},\n  \"rows\": [\n";
    for (std::size_t i = 0; i < rows().size(); ++i) {
        const Row& r = rows()[i];
        o << "    {\"benchmark\": " << escaped(r.benchmark) << ", \"element\": " << escaped(r.element)
          << ", \"shader\": " << escaped(r.shader) << ", \"config\": " << escaped(r.config)
          << ", \"timed\": " << escaped(r.timed) << ", \"median_s\": " << number(r.median)
          << ", \"mad_s\": " << number(r.mad) << ", \"mpx_per_s\": " << number(r.mpx)
          << ", \"mpx_per_s_mad\": " << number(r.mpx_mad) << ", \"error_name\": " << escaped(r.error_name)
          << ", \"error\": " << number(r.error);
        for (const auto& [k, v] : r.extra) o << ", " << escaped(k) << ": " << number(v);
        o << "}" << (i + 1 < rows().size() ? "," : "") << "\n";
    }
    o << "  ]\n}\n";
    std::ofstream f(path);
    f << o.str();
    return static_cast<bool>(f);
}

}  // namespace dicraster::bench
