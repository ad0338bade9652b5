// The fast path's row-wise opacity correction and shading (core/lane_shading.h) against
// correctOpacity() and Shading::apply() in float64 on random inputs: within 2e-6 of the
// value (the powers are a square root, multiplications or libmvec's powf: within 2e-6
// of the power, relative); rows without opacity are left as they are; samples with a = 0
// keep their colour.
#include "core/lane_shading.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ibatm {
namespace {

constexpr int kL = kShadingLanes;

TEST(LanePower, MeetsPowInDouble)
{
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (const float y : {0.5f, 1.0f, 2.0f, 20.0f, 32.0f, 0.0f, 0.37f, 1.5f, 3.3f, 80.0f}) {
        const LanePower power(y);
        for (int trial = 0; trial < 200; ++trial) {
            alignas(64) float x[kL], out[kL];
            for (float& v : x) v = trial == 0 ? 0.0f : trial == 1 ? 1.0f : unit(rng);
            power(x, out);
            for (int l = 0; l < kL; ++l) {
                const double want = std::pow(double(x[l]), double(y));
                EXPECT_NEAR(out[l], want, 2e-6 * want + 1e-37) << "x " << x[l] << " y " << y;
            }
        }
    }
    // Per-lane exponents.
    LanePower lanes;
    alignas(64) float y[kL], x[kL], out[kL];
    for (int l = 0; l < kL; ++l) y[l] = 0.25f + 0.5f * float(l), x[l] = 0.05f + 0.06f * float(l);
    lanes.setLanes(y);
    lanes(x, out);
    for (int l = 0; l < kL; ++l) EXPECT_NEAR(out[l], std::pow(double(x[l]), double(y[l])), 1e-6) << l;
}

/// A random row: opacities (with zeros and ones among them), grey or RGB colours, normals
/// (some zero), each lane's own view direction and step.
struct Row {
    alignas(64) float a[kL], c[3][kL], g[3][kL];
    double dir[kL][3];
    float exponent[kL];
};

Row randomRow(std::mt19937& rng, bool uniformStep, float step)
{
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), sym(-1.0f, 1.0f);
    Row r{};
    for (int l = 0; l < kL; ++l) {
        const int kind = int(rng() % 8);
        r.a[l] = kind == 0 ? 0.0f : kind == 1 ? 1.0f : unit(rng);
        for (int k = 0; k < 3; ++k) r.c[k][l] = unit(rng);
        for (int k = 0; k < 3; ++k) r.g[k][l] = kind == 2 ? 0.0f : sym(rng);
        double d[3] = {sym(rng), sym(rng), sym(rng) + 2.0};
        const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int k = 0; k < 3; ++k) r.dir[l][k] = d[k] / n;
        r.exponent[l] = uniformStep ? step : 0.25f + 2.0f * unit(rng);
    }
    return r;
}

TEST(LaneShading, RowsMeetTheFloat64Formulas)
{
    std::mt19937 rng(9);
    Shading sh;
    sh.enabled = true;
    for (const bool shade : {true, false})
        for (const double shininess : {20.0, 7.5, 1.0})
            for (const bool uniform : {true, false})
                for (const float step : {0.5f, 1.0f, 0.3f}) {
                    sh.shininess = shininess;
                    for (int trial = 0; trial < 50; ++trial) {
                        Row r = randomRow(rng, uniform, step);
                        const Row before = r;
                        LaneShading ls(sh, shade);
                        for (int l = 0; l < kL; ++l) ls.setLane(l, r.exponent[l], {r.dir[l][0], r.dir[l][1], r.dir[l][2]});
                        ls.finish(kL);
                        float* c[3] = {r.c[0], r.c[1], r.c[2]};
                        ls.row<3>(r.a, c, r.g[0], r.g[1], r.g[2]);
                        for (int l = 0; l < kL; ++l) {
                            const double a = correctOpacity(double(before.a[l]), double(before.exponent[l]));
                            EXPECT_NEAR(r.a[l], a, 2e-6) << "lane " << l;
                            double rgb[3] = {before.c[0][l], before.c[1][l], before.c[2][l]};
                            const double n[3] = {before.g[0][l], before.g[1][l], before.g[2][l]};
                            const double light[3] = {-r.dir[l][0], -r.dir[l][1], -r.dir[l][2]};
                            if (shade && float(a) != 0.0f) sh.apply(rgb, n, light);
                            for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.c[k][l], rgb[k], 2e-6) << "lane " << l << " channel " << k;
                        }
                    }
                }
}

TEST(LaneShading, ARowWithoutOpacityIsLeftAsItIs)
{
    std::mt19937 rng(2);
    Shading sh;
    Row r = randomRow(rng, true, 0.5f);
    for (float& a : r.a) a = 0.0f;
    const Row before = r;
    LaneShading ls(sh, true);
    for (int l = 0; l < kL; ++l) ls.setLane(l, 0.5f, {r.dir[l][0], r.dir[l][1], r.dir[l][2]});
    ls.finish(kL);
    float* c[3] = {r.c[0], r.c[1], r.c[2]};
    ls.row<3>(r.a, c, r.g[0], r.g[1], r.g[2]);
    for (int l = 0; l < kL; ++l) {
        EXPECT_EQ(r.a[l], 0.0f);
        for (int k = 0; k < 3; ++k) EXPECT_EQ(r.c[k][l], before.c[k][l]);
    }
}

}  // namespace
}  // namespace ibatm
