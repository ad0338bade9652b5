// The plan of `ibatm run` (experiments/run/run_plan.h): which renders share a walk, in
// which order, up to date or copied; and the PNG pixels the runner keeps in memory.
#include "core/batch_render.h"
#include "core/image_io.h"
#include "experiments/run/run_images.h"
#include "experiments/run/run_plan.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

namespace ibatm {
namespace {

namespace fs = std::filesystem;

/// Two volumes × a weight grid × two steps: renders that differ only in weights share a
/// walk (sharesWalk), the others cannot.
const char* kExperiment = R"(experiment: plan
base:
  volume: {generator: sphere, size: 16}
  camera: {type: orbit, width: 16, height: 16}
variants:
  a: {set: {compositing.mode: ibatm, compositing.weights: {}}}
  b: {set: {compositing.mode: ibatm, compositing.weights: {}, volume: {generator: sphere, size: 12}}}
sweep:
  grid:
    compositing.weights.max_intensity: [0, 0.5, 1]
    compositing.weights.max_gradient: [0, 2]
    sampling.step: [1, 0.5]
reference: a+max_intensity=1,max_gradient=2,step=0.5
metrics: [mean_brightness]
)";

class RunPlanTest : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("ibatm_plan_test_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
        std::ofstream(mDir / "plan.yaml") << kExperiment;
    }
    void TearDown() override { fs::remove_all(mDir); }
    RunPlan plan(bool force = true)
    {
        RunOptions o;
        o.experimentFile = (mDir / "plan.yaml").string();
        o.outRoot = (mDir / "results").string();
        o.dataRoot = (mDir / "no_data").string();
        RunPlan p = planRun(o);
        checkUpToDate(p, force);
        return p;
    }
    fs::path mDir;
};

TEST_F(RunPlanTest, EveryRenderIsInOneBatchOfOneVolumeThatSharesAWalk)
{
    RunPlan p = plan();
    groupBatches(p);
    ASSERT_EQ(p.renders.size(), 24u);
    std::vector<int> seen(p.renders.size(), 0);
    for (size_t b = 0; b < p.batches.size(); ++b) {
        const PlannedBatch& batch = p.batches[b];
        ASSERT_FALSE(batch.renders.empty());
        for (size_t i : batch.renders) {
            ++seen[i];
            EXPECT_EQ(p.renders[i].batch, int(b));
            EXPECT_EQ(p.renders[i].volumeKey, batch.volumeKey);
            EXPECT_TRUE(i == batch.renders.front() ||
                        sharesWalk(p.renders[batch.renders.front()].settings, p.renders[i].settings));
        }
    }
    for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i], 1) << p.renders[i].name();
    // Grouping is as coarse as sharesWalk allows: two renders of one volume that can
    // share a walk are in the same batch.
    for (size_t i = 0; i < p.renders.size(); ++i) {
        for (size_t j = 0; j < p.renders.size(); ++j) {
            if (p.renders[i].volumeKey == p.renders[j].volumeKey &&
                sharesWalk(p.renders[i].settings, p.renders[j].settings)) {
                EXPECT_EQ(p.renders[i].batch, p.renders[j].batch) << p.renders[i].name() << " " << p.renders[j].name();
            }
        }
    }
    // Different volumes or steps never share.
    const size_t a0 = p.byName.at("a+max_intensity=0,max_gradient=0,step=1");
    const size_t b0 = p.byName.at("b+max_intensity=0,max_gradient=0,step=1");
    const size_t a1 = p.byName.at("a+max_intensity=0,max_gradient=0,step=0.5");
    EXPECT_NE(p.renders[a0].batch, p.renders[b0].batch);
    EXPECT_NE(p.renders[a0].batch, p.renders[a1].batch);
}

TEST_F(RunPlanTest, TheReferenceComesFirstAndBatchesStayWithinTheirBytes)
{
    RunPlan p = plan();
    groupBatches(p, 3 * 16 * 16 * 4 * sizeof(float));  // three 16² RGBA images
    const size_t ref = p.byName.at("a+max_intensity=1,max_gradient=2,step=0.5");
    EXPECT_TRUE(p.renders[ref].referenced);
    ASSERT_FALSE(p.batches.empty());
    EXPECT_EQ(p.batches.front().renders.front(), ref);
    EXPECT_TRUE(p.batches.front().hasReference);
    for (size_t b = 1; b < p.batches.size(); ++b) EXPECT_FALSE(p.batches[b].hasReference);
    for (const auto& b : p.batches) EXPECT_LE(b.renders.size(), 3u);
    double cost = 0;
    for (const auto& b : p.batches) cost += b.cost;
    // Cost: pixels per unit step, summed: 12 renders at step 1 and 12 at 0.5.
    EXPECT_DOUBLE_EQ(cost, 12 * 256.0 + 12 * 512.0);
}

TEST_F(RunPlanTest, IdenticalConfigsAreCopiesAndFinishedOnesUpToDate)
{
    RunPlan p = plan(false);
    EXPECT_EQ(p.count(PlannedRender::Action::UpToDate), 0u);  // nothing on disk yet
    // max_intensity = 0 and max_gradient = 0 leave no measure, but the weight maps
    // differ, so no two configs are equal here: no copies.
    EXPECT_EQ(p.count(PlannedRender::Action::Copy), 0u);
    // A finished render: record with the hash and both images.
    PlannedRender& r = p.renders[3];
    fs::create_directories(r.dir);
    std::ofstream(fs::path(r.dir) / "out.exr") << "x";
    std::ofstream(fs::path(r.dir) / "out.png") << "x";
    Record rec;
    rec.hash = r.hash;
    writeRecord(r.dir, r.name(), rec);
    RunPlan again = plan(false);
    EXPECT_EQ(again.renders[3].action, PlannedRender::Action::UpToDate);
    EXPECT_EQ(again.count(PlannedRender::Action::UpToDate), 1u);
    groupBatches(again);
    EXPECT_EQ(again.renders[3].batch, -1);
    EXPECT_EQ(plan(true).renders[3].action, PlannedRender::Action::Render);  // --force
}

TEST(RunImages, PngQuantizedIsWhatThePngFileHolds)
{
    // Every byte value, values outside [0, 1], NaN and random values in between.
    Image img(256 + 4 + 500, 1, 3);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.1f, 1.1f);
    for (size_t i = 0; i < img.pixels.size(); ++i) {
        const size_t x = i / 3;
        img.pixels[i] = x < 256 ? float(x) / 255.0f : x == 256 ? -1.0f : x == 257 ? 2.0f : x == 258 ? NAN : u(rng);
    }
    const fs::path file = fs::temp_directory_path() / ("ibatm_quantized_" + std::to_string(::getpid()) + ".png");
    writeImageAtomic(img, file.string());
    const Image read = readImage(file.string());
    fs::remove(file);
    const Image q = pngQuantized(img);
    ASSERT_EQ(read.pixels.size(), q.pixels.size());
    for (size_t i = 0; i < q.pixels.size(); ++i) ASSERT_EQ(read.pixels[i], q.pixels[i]) << "sample " << i;
}

}  // namespace
}  // namespace ibatm
