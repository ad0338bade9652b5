// `ibatm run` in-process (experiments/experiment_runner.h) on tiny built-in volumes:
// resume after an interruption, metrics.csv integrity, failing variants, config errors
// that name file:line:key, and the data-root fallback.
#include "core/checksum.h"
#include "experiments/experiment.h"
#include "experiments/experiment_runner.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace ibatm {
namespace {

namespace fs = std::filesystem;

/// A 3 × 2 sweep plus a reference variant on a 24³ sphere at 32 × 32 pixels: quick.
const char* kExperiment = R"(experiment: tiny
base:
  volume: {generator: sphere, size: 24}
  camera: {type: orbit, width: 32, height: 32}
  shading: {enabled: true}
variants:
  dvr: {caption: DVR, set: {compositing.mode: dvr}}
  atm: {caption: ATM, set: {compositing.mode: ibatm, compositing.weights: {}}}
sweep:
  grid:
    compositing.weights.max_intensity: [0, 0.5, 1]
    sampling.step: [1, 2]
reference: dvr+max_intensity=0,step=1
metrics: [psnr, ssim, mean_brightness, coverage]
)";

class ExperimentRun : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() /
               ("ibatm_run_test_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }

    std::string write(const std::string& yaml, const std::string& name = "tiny.yaml")
    {
        const fs::path p = mDir / name;
        std::ofstream(p) << yaml;
        return p.string();
    }
    RunSummary run(const std::string& file, std::vector<std::string> overrides = {}, std::string only = "",
                   bool force = false)
    {
        RunOptions o;
        o.force = force;
        o.experimentFile = file;
        o.overrides = std::move(overrides);
        o.only = std::move(only);
        o.outRoot = (mDir / "results").string();
        o.dataRoot = (mDir / "no_data").string();
        o.plots = false;
        o.out = &mLog;
        return runExperiment(o);
    }
    std::vector<std::string> csvLines(const std::string& experiment = "tiny") const
    {
        std::ifstream in(mDir / "results" / experiment / "metrics.csv");
        std::vector<std::string> lines;
        for (std::string l; std::getline(in, l);) lines.push_back(l);
        return lines;
    }
    fs::path variantDir(const std::string& name) const { return mDir / "results" / "tiny" / name; }

    fs::path mDir;
    std::ostringstream mLog;
};

TEST_F(ExperimentRun, WritesEveryFileAndACompleteTable)
{
    const RunSummary s = run(write(kExperiment));
    EXPECT_EQ(s.rendered + s.copied, 12);
    EXPECT_EQ(s.failed, 0) << mLog.str();
    // max_intensity = 0 in dvr mode and in ibatm mode is the same image twice over...
    // but the configs differ (mode), so only equal configs are copied.
    for (const char* f : {"metrics.csv", "montage.png", "index.html", "provenance.json"})
        EXPECT_TRUE(fs::exists(mDir / "results" / "tiny" / f)) << f;
    for (const char* f : {"config.resolved.yaml", "out.exr", "out.png", "metrics.json"})
        EXPECT_TRUE(fs::exists(variantDir("atm+max_intensity=0.5,step=2") / f)) << f;

    const auto lines = csvLines();
    ASSERT_EQ(lines.size(), 13u);  // header + 12 variants
    EXPECT_EQ(lines[0].rfind("name,role,group,block,compositing.mode,", 0), 0u) << lines[0];
    // Each render names the batch (one walk of the rays) it was rendered in.
    EXPECT_NE(lines[0].find(",render_ms,batch,batch_size,batch_ms,samples,"), std::string::npos) << lines[0];
    EXPECT_NE(lines[0].find(",psnr,ssim,mean_brightness,coverage,note"), std::string::npos);
    // The reference row compares with nothing; the others carry every metric.
    const std::string refRow = "\"dvr+max_intensity=0,step=1\"";
    for (size_t i = 1; i < lines.size(); ++i) {
        if (lines[i].rfind(refRow, 0) == 0) continue;
        EXPECT_EQ(lines[i].find(",,,"), std::string::npos) << "a metric is missing: " << lines[i];
    }
    // The config resolved for a variant holds the swept values and every default.
    std::ifstream cfg(variantDir("atm+max_intensity=1,step=2") / "config.resolved.yaml");
    const YAML::Node resolved = YAML::Load(std::string(std::istreambuf_iterator<char>(cfg), {}));
    EXPECT_EQ(resolved["sampling"]["step"].as<double>(), 2.0);
    EXPECT_EQ(resolved["compositing"]["weights"]["max_intensity"].as<double>(), 1.0);
    EXPECT_EQ(resolved["volume"]["generator"].as<std::string>(), "sphere");
    EXPECT_TRUE(resolved["tonemap"]["gamma"].IsDefined());
    // Provenance names the renderer by its bytes, which the config hashes include, so a
    // rebuilt renderer does not pass off old images as its own.
    const YAML::Node prov = YAML::LoadFile((mDir / "results" / "tiny" / "provenance.json").string());
    EXPECT_EQ(prov["build"]["executable"].as<std::string>(), checksumFiles({"/proc/self/exe"}));
}

TEST_F(ExperimentRun, ResumesWithoutRecomputingOrDuplicating)
{
    const std::string file = write(kExperiment);
    run(file);
    const auto before = csvLines();
    const fs::path kept = variantDir("atm+max_intensity=1,step=1") / "metrics.json";
    const auto keptTime = fs::last_write_time(kept);

    // An interrupted run: one variant lost its commit marker mid-write (a temporary is
    // all that is left), another lost its folder entirely.
    const fs::path cut = variantDir("atm+max_intensity=0.5,step=1");
    fs::remove(cut / "metrics.json");
    std::ofstream(cut / ".metrics.json.tmp.99999") << "{\"partial";
    fs::remove_all(variantDir("dvr+max_intensity=1,step=2"));

    const RunSummary s = run(file);
    EXPECT_EQ(s.rendered, 2) << mLog.str();
    EXPECT_EQ(s.skipped, 10);
    EXPECT_EQ(s.failed, 0);
    EXPECT_FALSE(fs::exists(cut / ".metrics.json.tmp.99999"));
    EXPECT_EQ(fs::last_write_time(kept), keptTime);  // not rendered, not rewritten

    const auto after = csvLines();
    ASSERT_EQ(after.size(), before.size());
    std::set<std::string> names;
    for (size_t i = 1; i < after.size(); ++i) {
        const std::string& l = after[i];  // names with a comma are quoted
        const std::string name = l[0] == '"' ? l.substr(1, l.find('"', 1) - 1) : l.substr(0, l.find(','));
        EXPECT_TRUE(names.insert(name).second) << "duplicate row " << name;
    }
    EXPECT_EQ(names.size(), 12u);
    // Renders are deterministic, so the table is the same but for the render times
    // (render_ms and the batch's columns after the hash: batch, batch_size, batch_ms).
    const auto withoutTimes = [](std::string l) {
        const size_t h = l.find("fnv1a64:");
        size_t t = l.find(',', h);
        for (int column = 0; column < 4; ++column) t = l.find(',', t + 1);
        return l.substr(0, h) + l.substr(t);
    };
    for (size_t i = 0; i < after.size(); ++i) EXPECT_EQ(withoutTimes(after[i]), withoutTimes(before[i]));

    // A third run has nothing to do.
    const RunSummary again = run(file);
    EXPECT_EQ(again.rendered, 0);
    EXPECT_EQ(again.skipped, 12);
}

TEST_F(ExperimentRun, AChangedKeyRerendersOnlyWhatItTouches)
{
    const std::string file = write(kExperiment);
    run(file);
    const RunSummary only = run(file, {"camera.width=24"}, "atm+*");
    EXPECT_EQ(only.rendered, 6 + 1);  // the ATM half, plus the reference it needs
    const RunSummary rest = run(file, {"camera.width=24"});
    EXPECT_EQ(rest.rendered, 5);
    EXPECT_EQ(rest.skipped, 7);
}

TEST_F(ExperimentRun, IdenticalConfigsAreRenderedOnce)
{
    const RunSummary s = run(write(R"(experiment: tiny
base: {volume: {generator: sphere, size: 16}, camera: {type: orbit, width: 16, height: 16}}
sweep:
  - {name: a, grid: {compositing.weights.max_intensity: [0, 1]}}
  - {name: b, grid: {compositing.weights.max_gradient: [0, 1]}}
metrics: [mean_brightness]
)"));
    // max_intensity = 0 alone leaves no measure; max_gradient = 0 neither... but the
    // weights maps differ ({max_intensity: 0} vs {max_gradient: 0}), so all four render.
    EXPECT_EQ(s.rendered + s.copied, 4);
    const RunSummary dup = run(write(R"(experiment: dup
base: {volume: {generator: sphere, size: 16}, camera: {type: orbit, width: 16, height: 16}}
variants:
  one: {set: {sampling.step: 1}}
  two: {set: {sampling.step: 1.0}}
metrics: [mean_brightness]
)", "dup.yaml"));
    EXPECT_EQ(dup.rendered, 1);
    EXPECT_EQ(dup.copied, 1);
    EXPECT_EQ(csvLines("dup").size(), 3u);
}

TEST_F(ExperimentRun, AFailingVariantIsReportedAndTheOthersRun)
{
    const RunSummary s = run(write(R"(experiment: tiny
base: {volume: {generator: sphere, size: 16}, camera: {type: orbit, width: 16, height: 16}}
variants:
  good: {set: {compositing.mode: dvr}}
  missing: {set: {volume: {path: nowhere.raw, dims: [4, 4, 4], type: uint8}}}
  also_good: {set: {compositing.mode: mip}}
metrics: [mean_brightness]
)"));
    EXPECT_EQ(s.rendered, 2);
    ASSERT_EQ(s.failed, 1);
    EXPECT_EQ(s.failures[0].rfind("missing: ", 0), 0u) << s.failures[0];
    EXPECT_EQ(csvLines().size(), 3u);
}

TEST_F(ExperimentRun, ConfigErrorsNameTheExperimentFileLineAndKey)
{
    // A bad value set by a variant is located where the variant sets it, even though
    // the base config is another file.
    write("volume: {generator: sphere, size: 16}\ncamera: {type: orbit, width: 16, height: 16}\n", "base.yaml");
    const std::string file = write("experiment: tiny\nbase: base.yaml\nvariants:\n"
                                   "  a: {set: {compositing.mode: dvr}}\n"
                                   "  b: {set: {compositing.mode: ibtam}}\n");
    try {
        run(file);
        FAIL() << "expected a ConfigError";
    } catch (const ConfigError& e) {
        EXPECT_EQ(e.where().file, file);
        EXPECT_EQ(e.where().line, 5);
        EXPECT_EQ(e.key(), "compositing.mode");
        EXPECT_NE(std::string(e.what()).find("did you mean \"ibatm\""), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(mDir / "results" / "tiny" / "a")) << "nothing may render before the check";

    const auto errorOf = [&](const std::string& yaml) -> ConfigError {
        try {
            loadExperiment(write(yaml));
        } catch (const ConfigError& e) {
            return e;
        }
        ADD_FAILURE() << "no error for\n" << yaml;
        return ConfigError({}, "", "");
    };
    const ConfigError top = errorOf("experiment: tiny\nbase: base.yaml\nmetrix: [psnr]\n");
    EXPECT_EQ(top.where().line, 3);
    EXPECT_NE(std::string(top.what()).find("did you mean \"metrics\""), std::string::npos) << top.what();
    const ConfigError metric = errorOf("experiment: tiny\nbase: base.yaml\nmetrics: [psnr, sim]\n");
    EXPECT_EQ(metric.key(), "metrics");
    EXPECT_NE(std::string(metric.what()).find("did you mean \"ssim\""), std::string::npos);
    const ConfigError ref = errorOf("base: base.yaml\nvariants: {a: {}}\nreference: b\n");
    EXPECT_EQ(ref.key(), "reference");
    EXPECT_EQ(ref.where().line, 3);
    const ConfigError caption = errorOf("base: base.yaml\nvariants:\n  a: {captoin: x}\n");
    EXPECT_EQ(caption.key(), "variants.a.captoin");
}

TEST_F(ExperimentRun, MissingDataFallsBackWithAVisibleNote)
{
    const RunSummary s = run(write(R"(experiment: tiny
base:
  volume: {path: "data:engine_256x256x128_uint8.nhdr"}
  camera: {type: orbit, width: 16, height: 16}
fallback: {generator: marschner_lobb, size: 16}
metrics: [mean_brightness]
)"));
    EXPECT_EQ(s.rendered, 1);
    ASSERT_FALSE(s.notes.empty());
    EXPECT_NE(s.notes[0].find("engine_256x256x128_uint8.nhdr not found"), std::string::npos) << s.notes[0];
    EXPECT_NE(mLog.str().find("note: data:engine"), std::string::npos);
    std::ifstream html(mDir / "results" / "tiny" / "index.html");
    const std::string page(std::istreambuf_iterator<char>(html), {});
    EXPECT_NE(page.find("class=\"note\">Note: data:engine"), std::string::npos);
    EXPECT_NE(csvLines()[1].find("marschner_lobb"), std::string::npos);
}

TEST_F(ExperimentRun, TheMontageIsDrawnAgainOnlyWhenItsInputsChange)
{
    const std::string file = write(kExperiment);
    ASSERT_EQ(run(file).failed, 0) << mLog.str();
    const fs::path montage = mDir / "results" / "tiny" / "montage.png";
    const fs::path stamp = mDir / "results" / "tiny" / ".montage.inputs";
    ASSERT_TRUE(fs::exists(montage));
    ASSERT_TRUE(fs::exists(stamp));
    const auto bytes = [](const fs::path& p) {
        std::ifstream in(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    const std::string first = bytes(montage);
    const auto drawn = fs::last_write_time(montage);

    // Every render again, the same images: the montage is left as it is.
    ASSERT_EQ(run(file, {}, "", true).failed, 0) << mLog.str();
    EXPECT_EQ(fs::last_write_time(montage), drawn);

    // Without its inputs file it is drawn again, to the same bytes.
    fs::remove(stamp);
    ASSERT_EQ(run(file, {}, "", true).failed, 0) << mLog.str();
    EXPECT_NE(fs::last_write_time(montage), drawn);
    EXPECT_EQ(bytes(montage), first);
    EXPECT_TRUE(fs::exists(stamp));

    // Other images: drawn again.
    ASSERT_EQ(run(file, {"tonemap.brightness=2"}).failed, 0) << mLog.str();
    EXPECT_NE(bytes(montage), first);
}

TEST(ExperimentPatterns, GlobsMatchVariantNames)
{
    EXPECT_TRUE(matchesPattern("atm+max_intensity=1,step=2", "atm+*"));
    EXPECT_TRUE(matchesPattern("B", "[AB]"));
    EXPECT_FALSE(matchesPattern("dvr+x", "atm*"));
}

}  // namespace
}  // namespace ibatm
