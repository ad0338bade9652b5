// Freeing the native voxels while they are packed (core/consumed_slabs.h,
// DenseField::computeGradients(NativeVoxels::Release), renderOnce): a chunk goes back only
// once every slab it holds has been read for the last time, and nothing a render gives
// changes.
#include "common/test_volumes.h"
#include "core/consumed_slabs.h"
#include "core/huge_page_allocator.h"
#include "core/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <numeric>
#include <random>
#include <vector>

namespace ibatm {
namespace {

using Bytes = std::vector<std::byte, HugePageAllocator<std::byte>>;

// Input slab i is read by output slabs i − 1 … i + 1; a whole chunk may go once each slab
// it overlaps has lost all of its readers.
bool chunkMayGo(size_t chunkBegin, size_t slabBytes, int64_t slabs, const std::vector<bool>& done)
{
    const int64_t s0 = int64_t(chunkBegin / slabBytes);
    const int64_t s1 = int64_t((chunkBegin + ConsumedSlabs::kChunk - 1) / slabBytes);
    for (int64_t i = s0; i <= s1; ++i)
        for (int64_t k = std::max<int64_t>(0, i - 1); k <= std::min(slabs - 1, i + 1); ++k)
            if (!done[size_t(k)]) return false;
    return true;
}

TEST(ConsumedSlabs, AChunkGoesBackOnlyAfterItsLastReader)
{
    for (const size_t slabBytes : {size_t(300000), size_t(ConsumedSlabs::kChunk), size_t(3) << 20}) {
        const int64_t slabs = 41;
        Bytes data(slabBytes * size_t(slabs));
        std::fill(data.begin(), data.end(), std::byte{0x5a});
        ConsumedSlabs consumed(data.data(), slabBytes, slabs);
        std::vector<int64_t> order(static_cast<size_t>(slabs));
        std::iota(order.begin(), order.end(), 0);
        std::shuffle(order.begin(), order.end(), std::mt19937(uint32_t(slabBytes)));
        std::vector<bool> done(size_t(slabs), false);
        const auto base = reinterpret_cast<uintptr_t>(data.data());
        const size_t offset = (ConsumedSlabs::kChunk - base % ConsumedSlabs::kChunk) % ConsumedSlabs::kChunk;
        const size_t chunks = (data.size() - offset) / ConsumedSlabs::kChunk;
        ASSERT_GT(chunks, 4u);
        for (const int64_t k : order) {
            consumed.outputDone(k);
            done[size_t(k)] = true;
            size_t released = 0;
            for (size_t c = 0; c < chunks; ++c) {
                const size_t begin = offset + c * ConsumedSlabs::kChunk;
                const bool gone = chunkMayGo(begin, slabBytes, slabs, done);
                released += gone;
                // A returned chunk reads as zeros; a kept one keeps its bytes (one a page).
                const std::byte want = gone ? std::byte{0} : std::byte{0x5a};
                for (size_t at = begin; at < begin + ConsumedSlabs::kChunk; at += 4096)
                    ASSERT_EQ(data[at], want) << "slab bytes " << slabBytes << ", chunk " << c << " after slab " << k;
            }
            EXPECT_EQ(consumed.releasedBytes(), released * ConsumedSlabs::kChunk);
        }
        EXPECT_EQ(consumed.releasedBytes(), chunks * ConsumedSlabs::kChunk);
    }
}

TEST(NativeRelease, PackedRecordsAndCellsAreTheSameAndTheVoxelsAreGone)
{
    const std::array<int64_t, 3> dims{96, 80, 130};  // 4 MB of float32: chunks go back
    Volume kept = test::makeRandomVolume(7, dims), freed = test::makeRandomVolume(7, dims);
    kept.computeGradients();
    freed.computeGradients(NativeVoxels::Release);
    ASSERT_EQ(freed.dense->gradientLayout(), GradientLayout::Packed);
    EXPECT_TRUE(kept.dense->holdsNativeVoxels());
    EXPECT_FALSE(freed.dense->holdsNativeVoxels());
    EXPECT_THROW((void)freed.dense->raw(), std::logic_error);
    const VoxelArray &a = kept.dense->valueGradients(), &b = freed.dense->valueGradients();
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
    const auto &ca = kept.dense->gradientCells(), &cb = freed.dense->gradientCells();
    ASSERT_EQ(ca.size(), cb.size());
    for (size_t i = 0; i < ca.size(); ++i)
        ASSERT_TRUE(ca[i].sMin == cb[i].sMin && ca[i].sMax == cb[i].sMax && ca[i].gMax == cb[i].gMax) << i;
    EXPECT_EQ(freed.dense->volumeBytes(), uint64_t(b.size() * sizeof(float)));
}

TEST(NativeRelease, ASharedGridIsKept)
{
    // Two fields over one grid (as Python's Volume and a copy of it may be).
    const auto grid = std::make_shared<const RawGrid>(test::makeRandomVolume(3, {64, 64, 64}).dense->raw());
    DenseField a(grid, std::nullopt), b(grid, std::nullopt);
    a.computeGradients(NativeVoxels::Release);
    EXPECT_TRUE(a.holdsNativeVoxels());
    EXPECT_EQ(b.raw().data.data(), grid->data.data());
}

TEST(NativeRelease, RenderOnceGivesRenderBits)
{
    const std::array<int64_t, 3> dims{72, 90, 110};
    const std::vector<std::pair<RenderSettings, bool>> cases{
        {test::axisSettings(Mode::Ibatm, {{"max_intensity", 1.0}, {"max_gradient", 2.0}}, 0), true},
        {test::axisSettings(Mode::Dvr, {}, 1), false},  // no g: the native voxels are sampled
    };
    for (auto [settings, releases] : cases) {
        settings.camera.width = 48, settings.camera.height = 40;
        settings.transfer.opacityScale = 0.05;
        Volume kept = test::makeRandomVolume(11, dims), once = test::makeRandomVolume(11, dims);
        const RenderResult a = render(kept, settings);
        const RenderResult b = renderOnce(std::move(once), settings);
        ASSERT_EQ(a.image.pixels.size(), b.image.pixels.size());
        EXPECT_EQ(std::memcmp(a.image.pixels.data(), b.image.pixels.data(), a.image.pixels.size() * sizeof(float)),
                  0);
        EXPECT_EQ(a.stats.samplesEvaluated, b.stats.samplesEvaluated);
        EXPECT_EQ(b.stats.volumeBytes < a.stats.volumeBytes, releases);
    }
}

TEST(NativeRelease, RenderOnceOfAVolumeWithLargeRecordsTakesTheStencil)
{
    // A 340³ uint8 volume's packed records would pass kOneRenderPackedBytes: renderOnce()
    // gives the image of the stencil layout, bit for bit, and says so.
    auto volume = [](GradientPolicy::Choice choice) {
        auto g = std::make_shared<RawGrid>();
        const int64_t n = 340;
        g->dims = {n, n, n};
        g->type = VoxelType::UInt8;
        g->data.resize(size_t(n * n * n));
        std::byte* v = g->data.data();
        for (int64_t k = 0; k < n; ++k)
            for (int64_t j = 0; j < n; ++j)
                for (int64_t i = 0; i < n; ++i) v[size_t(i + n * (j + n * k))] = std::byte((i + 2 * j + 3 * k) / 8 % 256);
        Volume vol;
        vol.dense = std::make_shared<DenseField>(g, std::nullopt);
        GradientPolicy policy;
        policy.choice = choice;
        policy.budgetBytes = uint64_t(64) << 30;
        vol.dense->setGradientPolicy(policy);
        return vol;
    };
    RenderSettings settings = test::axisSettings(Mode::Ibatm, {{"max_intensity", 1.0}, {"max_gradient", 1.0}}, 0);
    settings.camera.width = settings.camera.height = 16;
    settings.transfer.opacityScale = 0.05;
    Volume stencil = volume(GradientPolicy::Choice::Stencil);
    const RenderResult a = render(stencil, settings);
    const RenderResult b = renderOnce(volume(GradientPolicy::Choice::Auto), settings);
    EXPECT_EQ(b.stats.gradientLayout, "stencil");
    ASSERT_EQ(a.image.pixels.size(), b.image.pixels.size());
    EXPECT_EQ(std::memcmp(a.image.pixels.data(), b.image.pixels.data(), a.image.pixels.size() * sizeof(float)), 0);
}

}  // namespace
}  // namespace ibatm
