// Bad input end to end through the `ibatm` binary (issue 4 §3): every failure prints
// exactly one line naming the file (and line and key where they apply), exits with
// its documented code (ibatm --help: 3 config, 4 input/output file, 5 value, 130
// interrupted), leaves no output file and no temporary behind, and never replaces an
// existing result. The binary runs in a scratch folder that already holds "old"
// out.exr, out.png and stats.json, which every failing run must leave byte for byte.
#include "core/errors.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <gtest/gtest.h>
#include <zlib.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace ibatm {
namespace {

namespace fs = std::filesystem;

const char* kOld = "old result, must survive\n";

/// A render that succeeds in a fraction of a second.
const char* kGoodConfig = R"(volume: {generator: marschner_lobb, size: 12}
camera: {type: orbit, width: 24, height: 20}
sampling: {step: 1.0}
compositing:
  mode: ibatm
  weights: {max_intensity: 1.0}
output: {hdr: out.exr, ldr: out.png}
)";

struct CliRun {
    int exitCode = -1;   ///< exit status, or 128 + signal
    std::string stderrText;
};

std::string readFile(const fs::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void writeFile(const fs::path& p, const std::string& bytes)
{
    std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

class BadInput : public ::testing::Test {
protected:
    void SetUp() override
    {
        static std::atomic<int> counter{0};
        mDir = fs::temp_directory_path() / ("ibatm_cli_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
        fs::create_directories(mDir);
        writeFile(mDir / "good.yaml", kGoodConfig);
        for (const char* f : {"out.exr", "out.png", "stats.json"}) writeFile(mDir / f, kOld);
    }
    void TearDown() override
    {
        for (const auto& m : mMounts) ::umount2(m.c_str(), MNT_DETACH);
        std::error_code ec;
        fs::remove_all(mDir, ec);
    }

    /// Runs `ibatm ARGS...` in the scratch folder (optionally with a file-size limit and
    /// a callback that gets the child's pid), stdout discarded, stderr captured.
    CliRun ibatm(const std::vector<std::string>& args, rlim_t fileSizeLimit = RLIM_INFINITY,
              const std::function<void(pid_t)>& whileRunning = {}) const
    {
        const fs::path errPath = mDir / ".stderr";
        const pid_t pid = ::fork();
        if (pid == 0) {
            if (::chdir(mDir.c_str()) != 0) ::_exit(120);
            const int err = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            const int null = ::open("/dev/null", O_WRONLY);
            ::dup2(err, 2);
            ::dup2(null, 1);
            if (fileSizeLimit != RLIM_INFINITY) {
                const rlimit lim{fileSizeLimit, fileSizeLimit};
                ::setrlimit(RLIMIT_FSIZE, &lim);
                ::signal(SIGXFSZ, SIG_IGN);  // let write() fail with EFBIG, like a full disk
            }
            std::vector<char*> argv{const_cast<char*>(IBATM_EXE)};
            for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
            argv.push_back(nullptr);
            ::execv(IBATM_EXE, argv.data());
            ::_exit(121);
        }
        if (whileRunning) whileRunning(pid);
        int status = 0;
        ::waitpid(pid, &status, 0);
        CliRun r;
        r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        r.stderrText = readFile(errPath);
        fs::remove(errPath);
        return r;
    }

    /// `ibatm render good.yaml` with overrides.
    CliRun render(const std::vector<std::string>& sets, const std::string& config = "good.yaml",
               rlim_t fileSizeLimit = RLIM_INFINITY) const
    {
        std::vector<std::string> args{"render", config, "--stats", "stats.json"};
        for (const auto& s : sets) args.insert(args.end(), {"--set", s});
        return ibatm(args, fileSizeLimit);
    }

    /// The failure contract: the exit code, one line on stderr holding every `needle`,
    /// the old results untouched and nothing else left in the folder.
    void expectFailure(const CliRun& r, int code, const std::vector<std::string>& needles,
                       const fs::path& folder = {}) const
    {
        EXPECT_EQ(r.exitCode, code) << r.stderrText;
        EXPECT_EQ(std::count(r.stderrText.begin(), r.stderrText.end(), '\n'), 1) << r.stderrText;
        EXPECT_EQ(r.stderrText.rfind("ibatm: error: ", 0), 0u) << r.stderrText;
        for (const auto& n : needles) EXPECT_NE(r.stderrText.find(n), std::string::npos) << "no \"" << n << "\" in " << r.stderrText;
        const fs::path dir = folder.empty() ? mDir : folder;
        for (const char* f : {"out.exr", "out.png", "stats.json"}) {
            if (fs::exists(dir / f)) {
                EXPECT_EQ(readFile(dir / f), kOld) << f << " was replaced";
            }
        }
        for (const auto& e : fs::directory_iterator(dir)) {
            const std::string name = e.path().filename().string();
            EXPECT_FALSE(name.find(".tmp.") != std::string::npos || name.find(".old.") != std::string::npos)
                << "left behind: " << name;
        }
    }

    std::string path(const std::string& name) const { return (mDir / name).string(); }

    /// Mounts a tmpfs at `name` (root only; false when not permitted).
    bool mountTmpfs(const std::string& name, const std::string& options)
    {
        const fs::path p = mDir / name;
        fs::create_directories(p);
        if (::geteuid() != 0 || ::mount("tmpfs", p.c_str(), "tmpfs", 0, options.c_str()) != 0) return false;
        mMounts.push_back(p.string());
        return true;
    }

    fs::path mDir;
    std::vector<std::string> mMounts;
};

TEST_F(BadInput, TheGoodConfigRendersAndReplacesTheOldResults)
{
    const CliRun r = render({});
    ASSERT_EQ(r.exitCode, kExitOk) << r.stderrText;
    EXPECT_TRUE(r.stderrText.empty());
    for (const char* f : {"out.exr", "out.png", "stats.json"}) EXPECT_NE(readFile(mDir / f), kOld) << f;
}

TEST_F(BadInput, DataPathsResolveUnderTheDataRootOrNameTheMissingFile)
{
    // A 4 × 3 × 2 float raw under a data root given on the command line.
    fs::create_directories(mDir / "root" / "ct");
    std::string bytes(4 * 3 * 2 * sizeof(float), '\0');
    for (size_t i = 0; i < 24; ++i) {
        const float v = float(i) / 23.0f;
        std::memcpy(bytes.data() + 4 * i, &v, 4);
    }
    writeFile(mDir / "root" / "ct" / "tiny.raw", bytes);
    writeFile(mDir / "data.yaml", R"(volume: {path: "data:ct/tiny.raw", dims: [4, 3, 2], type: float32}
camera: {type: axis, axis: +z}
output: {hdr: out.exr, ldr: out.png}
)");
    const CliRun ok = ibatm({"render", "data.yaml", "--data-root", path("root")});
    ASSERT_EQ(ok.exitCode, kExitOk) << ok.stderrText;
    EXPECT_NE(readFile(mDir / "out.png"), kOld);

    for (const char* f : {"out.exr", "out.png"}) writeFile(mDir / f, kOld);
    const CliRun missing = ibatm({"render", "data.yaml", "--data-root", path("elsewhere")});
    expectFailure(missing, kExitConfig, {"data.yaml:1:", "volume.path", "data:ct/tiny.raw", "elsewhere"});
}

// --- raw files -------------------------------------------------------------------------

TEST_F(BadInput, RawTruncatedOversizedEmptyWrongDimsWrongType)
{
    const std::string vol = "--set=volume={path: v.raw, dims: [4, 4, 4], type: uint8}";
    writeFile(mDir / "v.raw", std::string(10, '\1'));
    expectFailure(render({vol.substr(6)}), kExitIo, {"v.raw", "truncated", "expected 64 bytes", "found 10"});
    writeFile(mDir / "v.raw", std::string(65, '\1'));
    expectFailure(render({vol.substr(6)}), kExitIo, {"v.raw", "larger than described"});
    writeFile(mDir / "v.raw", "");
    expectFailure(render({vol.substr(6)}), kExitIo, {"v.raw", "file is empty"});
    writeFile(mDir / "v.raw", std::string(64, '\1'));
    expectFailure(render({"volume={path: v.raw, dims: [4, 4, 5], type: uint8}"}), kExitIo, {"v.raw", "truncated"});
    expectFailure(render({"volume={path: v.raw, dims: [4, 4, 4], type: uint16}"}), kExitIo, {"v.raw", "uint16"});
    expectFailure(render({"volume={path: v.raw, dims: [4, 4, 4], type: uint9}"}), kExitConfig,
                  {"volume.type", "did you mean \"uint8\""});
    expectFailure(render({"volume={path: v.raw, dims: [4, 0, 4], type: uint8}"}), kExitConfig, {"volume.dims"});
    expectFailure(render({"volume={path: v.raw, dims: [4, 4], type: uint8}"}), kExitConfig,
                  {"volume.dims", "expected 3"});
    expectFailure(render({"volume={path: missing.raw, dims: [4, 4, 4], type: uint8}"}), kExitIo, {"missing.raw"});
}

// --- NRRD ------------------------------------------------------------------------------

TEST_F(BadInput, MalformedNrrdHeadersAndBadGzip)
{
    writeFile(mDir / "v.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nencoding: raw\n\n");
    expectFailure(render({"volume={path: v.nrrd}"}), kExitIo, {"v.nrrd", "sizes"});
    writeFile(mDir / "v.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 two\nencoding: raw\n\n");
    expectFailure(render({"volume={path: v.nrrd}"}), kExitIo, {"v.nrrd:4"});
    writeFile(mDir / "v.nrrd", "not a nrrd\n");
    expectFailure(render({"volume={path: v.nrrd}"}), kExitIo, {"v.nrrd:1", "not a NRRD file"});
    writeFile(mDir / "v.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\n"
                               "\x1f\x8b\x08\x00garbage that is not deflate");
    expectFailure(render({"volume={path: v.nrrd}"}), kExitIo, {"v.nrrd", "gzip"});
    // A valid gzip stream cut short.
    std::string data(8, '\7');
    uLongf n = compressBound(uLong(data.size())) + 32;
    std::string z(n, '\0');
    compress2(reinterpret_cast<Bytef*>(z.data()), &n, reinterpret_cast<const Bytef*>(data.data()), uLong(data.size()), 9);
    writeFile(mDir / "v.nrrd", "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\n" + z.substr(0, n / 2));
    expectFailure(render({"volume={path: v.nrrd}"}), kExitIo, {"v.nrrd", "truncated"});
}

// --- VDB -------------------------------------------------------------------------------

TEST_F(BadInput, NotAVdbFileAndVdbWithoutScalarGrid)
{
    writeFile(mDir / "v.vdb", "this is not an OpenVDB file at all");
    expectFailure(render({"volume={path: v.vdb}"}), kExitIo, {"v.vdb", "not a readable OpenVDB file"});

    openvdb::initialize();
    auto vec = openvdb::Vec3SGrid::create(openvdb::Vec3s(0));
    vec->setName("velocity");
    vec->tree().setValue(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1, 0, 0));
    openvdb::io::File(path("vec.vdb")).write({vec});
    expectFailure(render({"volume={path: vec.vdb}"}), kExitIo, {"vec.vdb", "no scalar", "velocity"});
    expectFailure(render({"volume={path: vec.vdb, grid: velocity}"}), kExitIo, {"vec.vdb", "velocity", "vec3s"});
    expectFailure(render({"volume={path: vec.vdb, grid: density}"}), kExitIo, {"vec.vdb", "no grid named \"density\""});
}

// --- configs ---------------------------------------------------------------------------

TEST_F(BadInput, YamlSyntaxErrorNamesFileLineAndColumn)
{
    writeFile(mDir / "bad.yaml", "volume: {generator: sphere\ncamera: [1, 2\n");
    expectFailure(render({}, "bad.yaml"), kExitConfig, {"bad.yaml:", "YAML syntax error"});
    writeFile(mDir / "tab.yaml", "volume:\n  generator: sphere\n   size: 8\n");
    expectFailure(render({}, "tab.yaml"), kExitConfig, {"tab.yaml:3:"});
    expectFailure(render({}, "no_such.yaml"), kExitIo, {"no_such.yaml", "cannot open"});
}

TEST_F(BadInput, UnknownMisspeltKeysWrongTypesNamesLineAndKey)
{
    writeFile(mDir / "typo.yaml", std::string(kGoodConfig) + "campera: {width: 3}\n");
    expectFailure(render({}, "typo.yaml"), kExitConfig, {"typo.yaml:8:", "campera", "did you mean \"camera\""});
    expectFailure(render({"sampling.stpe=2"}), kExitConfig, {"sampling.stpe", "did you mean \"step\""});
    writeFile(mDir / "type.yaml", std::string(kGoodConfig).replace(std::string(kGoodConfig).find("width: 24"), 9, "width: wide"));
    expectFailure(render({}, "type.yaml"), kExitConfig, {"type.yaml:2:", "camera.width", "expected an integer", "wide"});
    expectFailure(render({"camera=[1, 2]"}), kExitConfig, {"camera", "expected a map"});
    expectFailure(render({"sampling.jitter=maybe"}), kExitConfig, {"sampling.jitter", "true or false"});
    // A list as a map key (found by the config fuzzer: it escaped as a yaml-cpp exception).
    writeFile(mDir / "key.yaml", std::string(kGoodConfig) + "shading: {[1, 2]: 3}\n");
    expectFailure(render({}, "key.yaml"), kExitConfig, {"key.yaml:8:", "shading", "plain name"});
}

TEST_F(BadInput, NanNegativeAndHugeWeightsAndOutOfRangeValues)
{
    expectFailure(render({"compositing.weights.max_intensity=.nan"}), kExitConfig,
                  {"compositing.weights.max_intensity", "finite"});
    expectFailure(render({"compositing.weights.max_intensity=-1"}), kExitConfig,
                  {"compositing.weights.max_intensity", "≥ 0"});
    expectFailure(render({"compositing.weights.depth=1e39"}), kExitConfig, {"compositing.weights.depth", "at most"});
    expectFailure(render({"sampling.step=0"}), kExitConfig, {"sampling.step", "out of range"});
    expectFailure(render({"compositing.gamma=2"}), kExitConfig, {"compositing.gamma", "out of range"});
    expectFailure(render({"camera.width=0"}), kExitConfig, {"camera.width", "out of range"});
    expectFailure(render({"transfer_function.points=[[0, 0, 0, 0, 0], [1, 1e300, 1, 1, 1]]"}), kExitConfig,
                  {"transfer_function.points", "at most"});
    expectFailure(render({"volume.window=[1, 1]"}), kExitConfig, {"volume.window"});
    // Spacing so anisotropic that an orbit ray would take 10^18 samples.
    expectFailure(render({"volume.spacing=[1e-9, 1, 1e9]"}), kExitValue, {"sampling.step", "samples"});
}

TEST_F(BadInput, UnknownModeOrMeasureSuggestsTheNearestName)
{
    expectFailure(render({"compositing.mode=ibtam"}), kExitConfig, {"compositing.mode", "did you mean \"ibatm\"", "mgmp"});
    expectFailure(render({"compositing.weights={max_intensty: 1}"}), kExitConfig,
                  {"max_intensty", "did you mean \"max_intensity\"", "Registered measures"});
    expectFailure(render({"volume.generator=shep_logan"}), kExitConfig, {"volume.generator", "shepp_logan"});
}

// --- outputs ---------------------------------------------------------------------------

TEST_F(BadInput, MissingOrUnwritableOutputFolder)
{
    expectFailure(render({"output.hdr=missing/out.exr"}), kExitIo, {"missing/out.exr", "does not exist"});
    expectFailure(render({"output.ldr=good.yaml/out.png"}), kExitIo, {"good.yaml/out.png"});
    expectFailure(render({"output.hdr=out.tif"}), kExitConfig, {"output.hdr", ".exr"});
    // Read-only: a read-only tmpfs as root (root ignores permission bits), else chmod.
    fs::create_directories(mDir / "ro");
    for (const char* f : {"out.exr", "out.png", "stats.json"}) writeFile(mDir / "ro" / f, kOld);
    const bool mounted = mountTmpfs("ro", "size=64k,mode=0755");
    if (mounted) {
        for (const char* f : {"out.exr", "out.png", "stats.json"}) writeFile(mDir / "ro" / f, kOld);
        ASSERT_EQ(::mount(nullptr, (mDir / "ro").c_str(), nullptr, MS_REMOUNT | MS_RDONLY, nullptr), 0);
    } else if (::geteuid() == 0) {
        GTEST_SKIP() << "running as root without permission to mount a read-only tmpfs";
    } else {
        fs::permissions(mDir / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    }
    expectFailure(render({"output.hdr=ro/out.exr", "output.ldr=ro/out.png"}), kExitIo, {"ro/out.exr"}, mDir / "ro");
    if (!mounted) fs::permissions(mDir / "ro", fs::perms::owner_all);
}

/// A full disk while writing the PNG, after the EXR's temporary was written: the
/// two-phase commit keeps both old files (writing the EXR and renaming it before the
/// PNG failed would have lost the old EXR).
TEST_F(BadInput, FullDiskKeepsEveryOldResult)
{
    const std::vector<std::string> big{"camera.width=256", "camera.height=256", "volume.size=32"};
    // Learn the sizes of the outputs in an ordinary folder.
    ASSERT_EQ(render(big).exitCode, kExitOk);
    const auto exr = fs::file_size(mDir / "out.exr"), png = fs::file_size(mDir / "out.png");
    ASSERT_GT(png, 8192u);
    const auto pages = [](uintmax_t b) { return (b + 4095) / 4096; };
    // Room for the three old files and the EXR's temporary, but not also the PNG's.
    const uintmax_t room = 4096 * (3 + pages(exr) + pages(png) / 2);
    if (!mountTmpfs("full", "size=" + std::to_string(room))) GTEST_SKIP() << "cannot mount a tmpfs (needs root)";
    for (const char* f : {"out.exr", "out.png", "stats.json"}) writeFile(mDir / "full" / f, kOld);
    std::vector<std::string> sets = big;
    sets.insert(sets.end(), {"output.hdr=full/out.exr", "output.ldr=full/out.png"});
    std::vector<std::string> args{"render", "good.yaml", "--stats", "full/stats.json"};
    for (const auto& s : sets) args.insert(args.end(), {"--set", s});
    expectFailure(ibatm(args), kExitIo, {"full/out.png"}, mDir / "full");
}

/// The same without root: a file-size limit makes write() fail as a full disk does.
TEST_F(BadInput, FileSizeLimitKeepsEveryOldResult)
{
    expectFailure(render({"camera.width=128", "camera.height=128"}, "good.yaml", 8192), kExitIo, {"out.exr"});
}

TEST_F(BadInput, InterruptDuringRenderExits130AndWritesNothing)
{
    // A render of ~14 s on one thread here (float64 path, fine step), so that a faster
    // machine still cannot finish it before the interrupt (a 0.6 s render once did).
    const std::vector<std::string> args{"render", "good.yaml", "--stats", "stats.json",
                                        "--set", "sampling.precision=double", "--set", "sampling.step=0.002",
                                        "--set", "volume.size=32", "--set", "camera.width=256",
                                        "--set", "camera.height=256", "--threads", "1"};
    const auto start = std::chrono::steady_clock::now();
    const CliRun r = ibatm(args, RLIM_INFINITY, [](pid_t pid) {
        std::this_thread::sleep_for(std::chrono::milliseconds(700));
        ::kill(pid, SIGINT);
    });
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(r.exitCode, kExitInterrupted) << r.stderrText;
    EXPECT_LT(seconds, 5.0) << "the interrupt did not stop the render";
    for (const char* f : {"out.exr", "out.png", "stats.json"}) EXPECT_EQ(readFile(mDir / f), kOld) << f;
    for (const auto& e : fs::directory_iterator(mDir))
        EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

// --- keys twice, sizes that cannot fit ----------------------------------------------------

TEST_F(BadInput, AKeyGivenTwiceNamesBothLines)
{
    writeFile(mDir / "twice.yaml", std::string(kGoodConfig) + "sampling: {step: 0.5}\n");
    expectFailure(render({}, "twice.yaml"), kExitConfig, {"twice.yaml:8:", "sampling", "lines 3 and 8"});
    writeFile(mDir / "inner.yaml", "volume: {generator: sphere, size: 8}\ncamera:\n  width: 24\n  height: 20\n  width: 64\n");
    expectFailure(render({}, "inner.yaml"), kExitConfig, {"inner.yaml:5:", "camera.width", "lines 3 and 5"});
    // In an experiment file and in the base config it names.
    writeFile(mDir / "exp.yaml", "experiment: twice\nbase: twice.yaml\nmetrics: [coverage]\nmetrics: [psnr]\n");
    expectFailure(ibatm({"run", "exp.yaml", "--out", "results", "--no-plots"}), kExitConfig,
                  {"exp.yaml:4:", "metrics", "lines 3 and 4"});
    writeFile(mDir / "exp2.yaml", "experiment: twice\nbase: twice.yaml\n");
    expectFailure(ibatm({"run", "exp2.yaml", "--out", "results", "--no-plots"}), kExitConfig,
                  {"twice.yaml:8:", "sampling", "lines 3 and 8"});
    EXPECT_FALSE(fs::exists(mDir / "results")) << "nothing may be written before the check";
}

/// Sets IBATM_MEMORY_LIMIT for the runs of one test (the child inherits it).
struct MemoryLimit {
    explicit MemoryLimit(const char* v) { ::setenv("IBATM_MEMORY_LIMIT", v, 1); }
    ~MemoryLimit() { ::unsetenv("IBATM_MEMORY_LIMIT"); }
};

TEST_F(BadInput, AnImageOrVolumeThatCannotFitIsRefusedBeforeAllocation)
{
    const MemoryLimit limit("64M");
    writeFile(mDir / "wide.yaml", "volume: {generator: sphere, size: 8}\ncamera: {width: 4096, height: 4096}\n");
    expectFailure(render({}, "wide.yaml"), kExitConfig, {"wide.yaml:2:", "camera.height", "4096 × 4096 pixels need"});
    writeFile(mDir / "deep.yaml", "volume: {generator: sphere, size: 3000}\ncamera: {width: 8, height: 8}\n");
    expectFailure(render({}, "deep.yaml"), kExitConfig, {"deep.yaml:1:", "volume.size", "voxels need"});
    writeFile(mDir / "dims.yaml", "volume: {generator: sphere, dims: [100000, 100000, 100000]}\n");
    expectFailure(render({}, "dims.yaml"), kExitConfig, {"dims.yaml:1:", "volume.dims", "voxels need"});
    // The same image renders within the machine's own limit.
    ::unsetenv("IBATM_MEMORY_LIMIT");
    EXPECT_EQ(render({"camera.width=64", "camera.height=64"}).exitCode, kExitOk);
}

TEST_F(BadInput, ASweepPastAMillionRendersIsRefusedBeforeExpanding)
{
    const std::string head = "experiment: big\nbase: good.yaml\nmetrics: [coverage]\n";
    writeFile(mDir / "grid.yaml", head + "sweep:\n  grid:\n    compositing.weights.max_intensity: {linspace: [0, 1, 1001]}\n"
                                         "    sampling.step: {linspace: [1, 2, 1000]}\n");
    expectFailure(ibatm({"run", "grid.yaml", "--out", "results", "--no-plots"}), kExitConfig,
                  {"grid.yaml:5:", "sweep", "1001 × 1000 renders, more than the limit of 1000000"});
    writeFile(mDir / "count.yaml", head + "sweep:\n  grid:\n    sampling.step: {linspace: [1, 2, 1e12]}\n");
    expectFailure(ibatm({"run", "count.yaml", "--out", "results", "--no-plots"}), kExitConfig,
                  {"count.yaml:6:", "sampling.step.linspace", "1000000"});
    writeFile(mDir / "lhs.yaml", head + "sweep:\n  random: {samples: 2000000000, ranges: {sampling.step: [1, 2]}}\n");
    expectFailure(ibatm({"run", "lhs.yaml", "--out", "results", "--no-plots"}), kExitConfig,
                  {"lhs.yaml:5:", "sweep.random.samples", "at most 1000000"});
    writeFile(mDir / "cross.yaml", head + "variants: {a: {}, b: {}}\nsweep:\n"
                                          "  - {grid: {sampling.step: {linspace: [1, 2, 1000]}, camera.zoom: {linspace: [1, 2, 600]}}}\n");
    expectFailure(ibatm({"run", "cross.yaml", "--out", "results", "--no-plots"}), kExitConfig,
                  {"cross.yaml:6:", "sweep[0]", "2 variants × 1000 × 600 renders"});
    EXPECT_FALSE(fs::exists(mDir / "results"));
}

}  // namespace
}  // namespace ibatm
