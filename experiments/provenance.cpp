#include "experiments/provenance.h"

#include "core/checksum.h"

#include <OpenEXR/OpenEXRConfig.h>
#include <OpenImageIO/oiioversion.h>
#include <Eigen/Core>
#include <openvdb/version.h>
#include <oneapi/tbb/version.h>
#include <png.h>
#include <sys/utsname.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <thread>

#ifndef IBATM_BUILD_TYPE
#error "experiments/CMakeLists.txt defines IBATM_BUILD_TYPE, IBATM_CXX_FLAGS, IBATM_YAML_CPP_VERSION"
#endif

namespace ibatm {

namespace {

/// The output of a shell command without its trailing newline; "" on failure.
std::string commandOutput(const std::string& cmd, bool* ok = nullptr)
{
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(::popen(cmd.c_str(), "r"), ::pclose);
    if (!pipe) {
        if (ok) *ok = false;
        return "";
    }
    std::string out;
    std::array<char, 256> buf{};
    while (std::fgets(buf.data(), int(buf.size()), pipe.get())) out += buf.data();
    const int status = ::pclose(pipe.release());
    if (ok) *ok = status == 0;
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    return out;
}

std::string shellQuote(const std::string& s)
{
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string cpuModel()
{
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("model name", 0) == 0) {
            const size_t colon = line.find(':');
            if (colon != std::string::npos) return line.substr(colon + 2);
        }
    return "";
}

int64_t memoryKb()
{
    std::ifstream in("/proc/meminfo");
    std::string key;
    int64_t kb = 0;
    in >> key >> kb;
    return key == "MemTotal:" ? kb : 0;
}

}  // namespace

GitState gitState(const std::string& repo)
{
    GitState g;
    if (repo.empty()) return g;
    bool ok = false;
    g.commit = commandOutput("git -C " + shellQuote(repo) + " rev-parse HEAD 2>/dev/null", &ok);
    if (!ok) {
        g.commit.clear();
        return g;
    }
    g.dirty = !commandOutput("git -C " + shellQuote(repo) + " status --porcelain --untracked-files=no 2>/dev/null")
                   .empty();
    return g;
}

void writeBuildAndMachine(JsonWriter& json)
{
    json.key("build").beginObject();
#if defined(__clang__)
    json.field("compiler", std::string("clang ") + __clang_version__);
#elif defined(__GNUC__)
    json.field("compiler", std::string("gcc ") + __VERSION__);
#endif
    json.field("build_type", IBATM_BUILD_TYPE);
    json.field("cxx_flags", IBATM_CXX_FLAGS);
    json.field("cxx_standard", int64_t(__cplusplus));
    json.field("executable", executableChecksum());
    json.endObject();

    json.key("libraries").beginObject();
    json.field("openexr", OPENEXR_VERSION_STRING);
    json.field("libpng", PNG_LIBPNG_VER_STRING);
    json.field("openimageio", OIIO_VERSION_STRING);  // modules/oiio, loaded on demand
    json.field("openvdb", OPENVDB_LIBRARY_VERSION_STRING);
    json.field("tbb", TBB_VERSION_STRING);
    json.field("eigen", std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                            std::to_string(EIGEN_MINOR_VERSION));
    json.field("yaml_cpp", IBATM_YAML_CPP_VERSION);
    json.endObject();

    json.key("machine").beginObject();
    utsname u{};
    if (::uname(&u) == 0) {
        json.field("hostname", u.nodename);
        json.field("os", std::string(u.sysname) + " " + u.release);
        json.field("arch", u.machine);
    }
    json.field("cpu", cpuModel());
    json.field("hardware_threads", int64_t(std::thread::hardware_concurrency()));
    json.field("memory_kb", memoryKb());
    json.endObject();
}

std::string utcNow()
{
    const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

const std::string& executableChecksum()
{
    static const std::string kChecksum = [] {
        try {
            return checksumFiles({"/proc/self/exe"});
        } catch (const std::exception&) {
            return std::string();  // not Linux, or unreadable: results carry no code identity
        }
    }();
    return kChecksum;
}

std::string sourceDir() { return IBATM_SOURCE_DIR; }

}  // namespace ibatm
