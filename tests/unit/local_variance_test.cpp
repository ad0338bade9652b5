// local_variance: the precomputed variance field against a brute-force one, and δ on rays.
#include "common/test_volumes.h"
#include "core/errors.h"
#include "measures/local_variance.h"
#include "new_measures_common.h"

#include <gtest/gtest.h>

#include <array>

namespace ibatm {
namespace {

constexpr double kFieldTolerance = 1e-5;  // float field from double running sums

TEST(LocalVariance, StepEdgeHasItsVarianceOnlyNextToTheEdge)
{
    const Volume vol = test::makeVolume({8, 3, 3}, [](int64_t i, int64_t, int64_t) { return i < 4 ? 0.0f : 1.0f; });
    const VoxelField f = LocalVariance::varianceField(voxelValues(vol), 1);
    const std::vector<float> want = {0, 0, 0, 1, 1, 0, 0, 0};  // 2/9 at x = 3, 4, divided by the max
    for (int64_t j = 0; j < 3; ++j)
        for (int64_t i = 0; i < 8; ++i) EXPECT_NEAR(f.values[f.index(i, j, 1)], want[size_t(i)], kFieldTolerance) << i;
}

TEST(LocalVariance, MatchesABruteForceClippedWindow)
{
    // 70 × 3 × 4: the y and z passes take their lines in blocks of 64, the last one partial.
    for (const std::array<int64_t, 3> dims : {std::array<int64_t, 3>{9, 7, 5}, std::array<int64_t, 3>{70, 3, 4}}) {
        const Volume vol = test::makeRandomVolume(5, dims);
        const int r = 2;
        const VoxelField f = LocalVariance::varianceField(voxelValues(vol), r);
        std::vector<double> brute(f.values.size());
        double largest = 0;
        for (int64_t k = 0; k < dims[2]; ++k)
            for (int64_t j = 0; j < dims[1]; ++j)
                for (int64_t i = 0; i < dims[0]; ++i) {
                    double sum = 0, sum2 = 0, n = 0;
                    for (int64_t c = std::max<int64_t>(0, k - r); c <= std::min(dims[2] - 1, k + r); ++c)
                        for (int64_t b = std::max<int64_t>(0, j - r); b <= std::min(dims[1] - 1, j + r); ++b)
                            for (int64_t a = std::max<int64_t>(0, i - r); a <= std::min(dims[0] - 1, i + r); ++a) {
                                const double s = vol.dense->normalisedValue(f.index(a, b, c));
                                sum += s, sum2 += s * s, n += 1;
                            }
                    const double var = sum2 / n - (sum / n) * (sum / n);
                    brute[f.index(i, j, k)] = var;
                    largest = std::max(largest, var);
                }
        for (size_t v = 0; v < brute.size(); ++v)
            EXPECT_NEAR(f.values[v], brute[v] / largest, kFieldTolerance) << dims[0] << " " << v;
    }
}

TEST(LocalVariance, ConstantVolumeHasNoImportance)
{
    const Volume vol = test::makeVolume({6, 6, 6}, [](int64_t, int64_t, int64_t) { return 0.3f; });
    const auto m = test::boundMeasure("local_variance", "{radius: 2}", vol);
    EXPECT_EQ(test::total(test::deltasAt(*m, test::line({0, 0, 0}, {5, 5, 5}, 40))), 0.0);
}

TEST(LocalVariance, DeltaTelescopesToTheLargestVarianceOnTheRay)
{
    const Volume vol = test::makeVolume({8, 3, 3}, [](int64_t i, int64_t, int64_t) { return i < 4 ? 0.0f : 1.0f; });
    const auto m = test::boundMeasure("local_variance", "{radius: 1}", vol);
    // From variance 0 at x = 0 to the maximum 1 at x = 3 … 4: the δ add up to 1 at any step.
    for (const int n : {7, 70})
        EXPECT_NEAR(test::total(test::deltasAt(*m, test::line({0, 1, 1}, {7, 1, 1}, n))), 1.0, kFieldTolerance);
}

TEST(LocalVariance, RejectsABadRadius)
{
    const Volume vol = test::makeRandomVolume(1, {4, 4, 4});
    EXPECT_THROW(test::boundMeasure("local_variance", "{radius: 0}", vol), ConfigError);
    EXPECT_THROW(test::boundMeasure("local_variance", "{radius: 17}", vol), ConfigError);
}

}  // namespace
}  // namespace ibatm
