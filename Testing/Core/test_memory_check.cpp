// Impossible sizes: availableMemory from /proc/meminfo and cgroup v1/v2 files (fake
// trees written here), and the refusal of a render whose estimate cannot fit: InsufficientMemory
// with the numbers, before anything is allocated, from Renderer::render and renderFrames.
#include "test_scenes.hpp"

#include <dicraster/memory.hpp>
#include <dicraster/render.hpp>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

using namespace dicraster;
using dicraster::testing::frontCamera;
using dicraster::testing::gridMesh;

namespace {

namespace fs = std::filesystem;

// A fresh directory under the test's temporary directory.
fs::path scratch(const std::string& name) {
    const fs::path p = fs::temp_directory_path() / ("dicraster_memory_check_" + std::to_string(::getpid())) / name;
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}

void write(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
}

const char* kMeminfo = "MemTotal:       24683768 kB\nMemFree:        20000000 kB\nMemAvailable:   1000000 kB\n";

TEST(MemoryCheck, MemAvailableWithoutCgroupLimit) {
    const fs::path root = scratch("plain");
    write(root / "proc/meminfo", kMeminfo);
    write(root / "proc/self/cgroup", "0::/\n");
    write(root / "cg/memory.max", "max\n");
    const AvailableMemory a = availableMemory((root / "proc").string(), (root / "cg").string());
    ASSERT_TRUE(a.known);
    EXPECT_EQ(a.bytes, 1000000ull * 1024);
    EXPECT_NE(a.source.find("MemAvailable"), std::string::npos);
}

TEST(MemoryCheck, CgroupV2LimitLowersIt) {
    const fs::path root = scratch("v2");
    write(root / "proc/meminfo", kMeminfo);
    write(root / "proc/self/cgroup", "0::/user.slice/job\n");
    // The job's own limit is loose; its parent's is the tight one: 500 MiB, 300 MiB used of which
    // 100 MiB is reclaimable file cache -> 300 MiB of room.
    write(root / "cg/user.slice/job/memory.max", "max\n");
    write(root / "cg/user.slice/memory.max", std::to_string(500u << 20) + "\n");
    write(root / "cg/user.slice/memory.current", std::to_string(300u << 20) + "\n");
    write(root / "cg/user.slice/memory.stat", "anon 1\ninactive_file " + std::to_string(100u << 20) + "\nactive_file 7\n");
    const AvailableMemory a = availableMemory((root / "proc").string(), (root / "cg").string());
    ASSERT_TRUE(a.known);
    EXPECT_EQ(a.bytes, std::size_t{300} << 20);
    EXPECT_NE(a.source.find("/user.slice"), std::string::npos) << a.source;
}

TEST(MemoryCheck, CgroupV1LimitAndNamespacedPath) {
    const fs::path root = scratch("v1");
    write(root / "proc/meminfo", kMeminfo);
    // A container: the path /process_api/x does not exist under the mount, which is the cgroup itself.
    write(root / "proc/self/cgroup", "9:name=systemd:/\n4:memory:/process_api/x\n0::/\n");
    write(root / "cg/memory/memory.limit_in_bytes", std::to_string(256u << 20) + "\n");
    write(root / "cg/memory/memory.usage_in_bytes", std::to_string(56u << 20) + "\n");
    write(root / "cg/memory/memory.stat", "cache 5\ntotal_inactive_file 0\n");
    AvailableMemory a = availableMemory((root / "proc").string(), (root / "cg").string());
    ASSERT_TRUE(a.known);
    EXPECT_EQ(a.bytes, std::size_t{200} << 20);
    // v1's "unlimited" (2^63 rounded to a page) is no limit.
    write(root / "cg/memory/memory.limit_in_bytes", "9223372036854771712\n");
    a = availableMemory((root / "proc").string(), (root / "cg").string());
    EXPECT_EQ(a.bytes, 1000000ull * 1024);
}

TEST(MemoryCheck, NothingReadableRefusesNothing) {
    const fs::path root = scratch("none");
    const AvailableMemory a = availableMemory((root / "proc").string(), (root / "cg").string());
    EXPECT_FALSE(a.known);
    EXPECT_NO_THROW(requireMemory(MemoryEstimate{0, 0, 0, 0, std::size_t{1} << 60}, "x", RenderOptions{}, a));
}

TEST(MemoryCheck, ThisMachineHasSome) {
    const AvailableMemory a = availableMemory();
    ASSERT_TRUE(a.known);  // Linux with /proc
    EXPECT_GT(a.bytes, std::size_t{1} << 20);
}

TEST(MemoryCheck, MessageNamesTheNumbersAndTheLargestPartFirst) {
    RenderOptions o;
    o.truth = true;
    o.subsampling = 3;
    const MemoryEstimate m{1000, 5000000000, 2000, 4, 1000 + 5000000000ull + 8000};
    const AvailableMemory a{true, 1000000000, "test"};
    try {
        requireMemory(m, "camera 'left' (9 x 9 px)", o, a);
        FAIL() << "not refused";
    } catch (const InsufficientMemory& e) {
        const std::string s = e.what();
        EXPECT_EQ(e.needed, m.total);
        EXPECT_EQ(e.available, a.bytes);
        EXPECT_EQ(s.rfind("camera 'left' (9 x 9 px) needs about 4.66 GiB of memory (5000009000 bytes) but only "
                          "954 MiB (1000000000 bytes) is available (test)",
                          0),
                  0u)
            << s;
        const auto images = s.find("the images take 4.66 GiB (100 %): a smaller image size, no truth arrays");
        const auto workers = s.find("the workers' tile buffers 7.81 KiB (4 threads x 1.95 KiB, <1 %)");
        const auto geometry = s.find("the geometry 1000 B (<1 %)");
        ASSERT_NE(images, std::string::npos) << s;
        ASSERT_NE(workers, std::string::npos) << s;
        ASSERT_NE(geometry, std::string::npos) << s;
        EXPECT_LT(images, workers);
        EXPECT_LT(workers, geometry);
        EXPECT_NE(s.find("sub-sampling (now 3)"), std::string::npos) << s;
    }
    EXPECT_NO_THROW(requireMemory(m, "x", o, AvailableMemory{true, m.total, "test"}));  // exactly fits
}

Scene quadScene() {
    return Scene{{gridMesh(ElementType::Quad4, 2, 2, -1, 1, -1, 1, [](double x, double y) { return Vec3(x, y, 5.0); })}};
}

TEST(MemoryCheck, ImpossibleCameraIsRefusedBeforeAllocating) {
    // 200000 x 200000 px: 320 GB of intensities alone; more than twice what this machine has,
    // whatever it has (the side grows with the memory so that the test cannot pass by luck).
    const AvailableMemory a = availableMemory();
    ASSERT_TRUE(a.known);
    int side = 200000;
    while (static_cast<double>(side) * side * 8 < 2.0 * static_cast<double>(a.bytes)) side *= 2;
    const Renderer r(frontCamera(side, side, 1e5), RenderOptions{});
    try {
        (void)r.render(quadScene());
        FAIL() << "a " << side << " x " << side << " px render was not refused";
    } catch (const InsufficientMemory& e) {
        const std::string s = e.what();
        EXPECT_NE(s.find(std::to_string(side) + " x " + std::to_string(side) + " px camera needs about"), std::string::npos) << s;
        EXPECT_NE(s.find("is available (MemAvailable"), std::string::npos) << s;
        EXPECT_GE(e.needed, static_cast<std::size_t>(side) * side * 8);
        EXPECT_NE(s.find("a smaller image size"), std::string::npos) << s;
    } catch (const std::bad_alloc&) {
        FAIL() << "std::bad_alloc reached the caller";
    }
    // The same through the sequence entry, and through an InputError handler.
    EXPECT_THROW(renderFrames(quadScene(), {frontCamera(64, 48, 60.0), frontCamera(side, side, 1e5)}, RenderOptions{},
                              [](int, int, RenderResult&&) {}),
                 InputError);
}

TEST(MemoryCheck, PossibleRenderStillRenders) {
    RenderOptions o;
    o.cull_back_faces = false;
    const Renderer r(frontCamera(64, 48, 60.0), o);
    const RenderResult out = r.render(quadScene());
    EXPECT_EQ(out.image.width, 64);
    EXPECT_GT(out.report.rasterised, 0);
}

}  // namespace
