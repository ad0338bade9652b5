// What the `ibatm` binary loads (README.md, "Libraries"): OpenImageIO, whose package
// pulls in some 260 shared libraries, and OpenVDB are neither linked (DT_NEEDED) nor
// loaded by --help, measures or a render of a built-in volume that writes EXR and PNG;
// only a command that needs one (compare of a TIFF, a montage, a .vdb volume) loads it,
// from the module beside the executable.
#include <gtest/gtest.h>

#include "common/tiff_fixture.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <elf.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace ibatm {
namespace {

namespace fs = std::filesystem;

struct ProcessRun {
    int exitCode = -1;
    std::string out, err;
};

std::string slurp(const fs::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// The DT_NEEDED entries of the ELF file @a path, read from its dynamic section.
std::vector<std::string> neededLibraries(const std::string& path)
{
    const std::string elf = slurp(path);
    Elf64_Ehdr eh{};
    if (elf.size() < sizeof(eh)) return {};
    std::memcpy(&eh, elf.data(), sizeof(eh));
    std::vector<Elf64_Shdr> sections(eh.e_shnum);
    for (std::size_t i = 0; i < sections.size(); ++i)
        std::memcpy(&sections[i], elf.data() + eh.e_shoff + i * eh.e_shentsize, sizeof(Elf64_Shdr));
    std::vector<std::string> needed;
    for (const Elf64_Shdr& s : sections) {
        if (s.sh_type != SHT_DYNAMIC) continue;
        const Elf64_Shdr& strings = sections.at(s.sh_link);
        for (std::size_t at = s.sh_offset; at + sizeof(Elf64_Dyn) <= s.sh_offset + s.sh_size; at += sizeof(Elf64_Dyn)) {
            Elf64_Dyn d{};
            std::memcpy(&d, elf.data() + at, sizeof(d));
            if (d.d_tag == DT_NEEDED) needed.emplace_back(elf.c_str() + strings.sh_offset + d.d_un.d_val);
        }
    }
    return needed;
}

class StartupLibraries : public ::testing::Test {
protected:
    void SetUp() override
    {
        static std::atomic<int> counter{0};
        mDir = fs::temp_directory_path() / ("ibatm_startup_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
        fs::create_directories(mDir);
        std::ofstream(mDir / "tiny.yaml") << "volume: {generator: marschner_lobb, size: 12}\n"
                                             "camera: {type: orbit, width: 16, height: 12}\n"
                                             "compositing: {mode: ibatm, weights: {max_intensity: 1.0}}\n"
                                             "output: {hdr: out.exr, ldr: out.png}\n";
    }
    void TearDown() override
    {
        std::error_code ec;
        fs::remove_all(mDir, ec);
    }

    /// Runs `ibatm ARGS...` in the scratch folder with LD_DEBUG=libs, so that stderr
    /// lists every shared library the dynamic loader maps.
    ProcessRun ibatm(const std::vector<std::string>& args) const
    {
        const fs::path outPath = mDir / ".stdout", errPath = mDir / ".stderr";
        const pid_t pid = ::fork();
        if (pid == 0) {
            if (::chdir(mDir.c_str()) != 0) ::_exit(120);
            ::dup2(::open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 1);
            ::dup2(::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 2);
            ::setenv("LD_DEBUG", "libs", 1);
            std::vector<char*> argv{const_cast<char*>(IBATM_EXE)};
            for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
            argv.push_back(nullptr);
            ::execv(IBATM_EXE, argv.data());
            ::_exit(121);
        }
        int status = 0;
        ::waitpid(pid, &status, 0);
        ProcessRun r;
        r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        r.out = slurp(outPath);
        r.err = slurp(errPath);
        return r;
    }

    static bool loaded(const ProcessRun& r, const std::string& library)
    {
        return r.err.find("calling init: ") != std::string::npos &&
               r.err.find("/" + library) != std::string::npos;
    }

    fs::path mDir;
};

TEST_F(StartupLibraries, TheExecutableDoesNotLinkOpenImageIoOrOpenVdb)
{
    const std::vector<std::string> needed = neededLibraries(IBATM_EXE);
    ASSERT_FALSE(needed.empty()) << "no DT_NEEDED entries read from " << IBATM_EXE;
    bool libc = false;
    for (const std::string& lib : needed) {
        EXPECT_EQ(lib.find("OpenImageIO"), std::string::npos) << lib;
        EXPECT_EQ(lib.find("openvdb"), std::string::npos) << lib;
        libc = libc || lib.rfind("libc.so", 0) == 0;
    }
    EXPECT_TRUE(libc) << "the parser found no libc.so: it did not read the list";
}

TEST_F(StartupLibraries, HelpMeasuresAndARenderDoNotLoadOpenImageIoOrOpenVdb)
{
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"--help"}, {"measures"}, {"render", "tiny.yaml", "--quiet"}}) {
        const ProcessRun r = ibatm(args);
        EXPECT_EQ(r.exitCode, 0) << args[0] << ": " << r.err.substr(r.err.size() > 2000 ? r.err.size() - 2000 : 0);
        EXPECT_TRUE(loaded(r, "libc.so.6")) << "LD_DEBUG=libs printed nothing for " << args[0];
        EXPECT_FALSE(loaded(r, "libOpenImageIO.so")) << args[0] << " loaded OpenImageIO";
        EXPECT_FALSE(loaded(r, "libopenvdb.so")) << args[0] << " loaded OpenVDB";
    }
    EXPECT_TRUE(fs::exists(mDir / "out.exr"));
    EXPECT_TRUE(fs::exists(mDir / "out.png"));
}

TEST_F(StartupLibraries, CompareOfATiffLoadsOpenImageIoOnDemand)
{
    // The render's PNG against the same pixels in a TIFF: the module reads the TIFF.
    ASSERT_EQ(ibatm({"render", "tiny.yaml", "--quiet"}).exitCode, 0);
    std::vector<unsigned char> rgb;
    for (int i = 0; i < 16 * 12 * 3; ++i) rgb.push_back((unsigned char)(i % 251));
    test::writeTiff((mDir / "a.tif").string(), 16, 12, rgb);
    const ProcessRun same = ibatm({"compare", "a.tif", "a.tif", "--json"});
    ASSERT_EQ(same.exitCode, 0) << same.err.substr(same.err.size() > 2000 ? same.err.size() - 2000 : 0);
    EXPECT_NE(same.out.find("\"mse\": 0"), std::string::npos) << same.out;
    EXPECT_TRUE(loaded(same, "libOpenImageIO.so")) << "compare of a TIFF did not load OpenImageIO";
    const ProcessRun other = ibatm({"compare", "a.tif", "out.png", "--json"});
    EXPECT_EQ(other.exitCode, 0);
    EXPECT_NE(other.out.find("\"ssim\""), std::string::npos) << other.out;
    // Two PNGs need no OpenImageIO.
    const ProcessRun png = ibatm({"compare", "out.png", "out.png", "--json"});
    EXPECT_EQ(png.exitCode, 0);
    EXPECT_FALSE(loaded(png, "libOpenImageIO.so"));
}

TEST_F(StartupLibraries, AVdbVolumeLoadsOpenVdbOnDemand)
{
    // A .vdb written here with OpenVDB (this test program links it), rendered by ibatm.
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    auto acc = grid->getAccessor();
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 5; ++j)
            for (int k = 0; k < 4; ++k) acc.setValue(openvdb::Coord(i, j, k), float(i + j + k) / 13.0f);
    openvdb::GridPtrVec grids{grid};
    openvdb::io::File((mDir / "v.vdb").string()).write(grids);
    std::ofstream(mDir / "vdb.yaml") << "volume: {path: v.vdb}\n"
                                        "camera: {type: orbit, width: 16, height: 12}\n"
                                        "compositing: {mode: ibatm, weights: {max_gradient: 1.0}}\n"
                                        "output: {hdr: vdb.exr, ldr: vdb.png}\n";
    const ProcessRun r = ibatm({"render", "vdb.yaml", "--quiet"});
    ASSERT_EQ(r.exitCode, 0) << r.err.substr(r.err.size() > 2000 ? r.err.size() - 2000 : 0);
    EXPECT_TRUE(loaded(r, "libibatm_vdb.so"));
    EXPECT_TRUE(loaded(r, "libopenvdb.so"));
    EXPECT_FALSE(loaded(r, "libOpenImageIO.so"));
    EXPECT_TRUE(fs::exists(mDir / "vdb.png"));
}

}  // namespace
}  // namespace ibatm
