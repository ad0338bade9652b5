/// @file generators.h
/// @brief Built-in volumes (`volume.generator`): test signals made in code, not files.
///
/// Every generator samples a function node-centred over [-1, 1]^3: voxel i of an axis
/// with n voxels sits at x_i = -1 + 2 i / (n - 1) (x = 0 when n = 1), the convention of
/// Marschner & Lobb and of ../shared/peers/gen_ml.py. The result is a float32
/// RawGrid with spacing 1 and origin 0, so it goes through exactly the same
/// normalisation as a file. Generation is a pure function of (i, j, k) and the
/// parameters, so it is parallel and yet identical on every machine and thread count.
#pragma once

#include "core/raw_grid.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ibatm {

class ParamDict;

/// The registered generator names, in the order error messages list them.
std::vector<std::string> generatorNames();

/// Builds the generator `name` from the `volume` map: `size: N` (cube) or
/// `dims: [x, y, z]` (default size 64; head_phantom 256) and the generator's own keys:
/// `head_phantom` blur (σ in voxels; default max(1 voxel, 1 voxel of 128³)), noise (0, a standard deviation), noise_seed (1),
/// output (intensity | labels | mask), structures (mask: label names, default [sinus]);
/// `sphere` radius (0.8), `box` half_size (0.5), `ramp` axis (x|y|z, x),
/// `constant` value (1), `noise` seed (1).
/// @param description receives e.g. "generator marschner_lobb 64x64x64"
/// @throw ConfigError for an unknown name (listing all, suggesting the nearest) or a bad key.
RawGrid generateVolume(const std::string& name, ParamDict& volumeConfig, std::string& description);

/// Marschner & Lobb (1994) test signal with f_M = 6, α = 0.25 at a point of [-1, 1]^3.
double marschnerLobbValue(double x, double y, double z);
/// 3-D Shepp–Logan head phantom (see generators.cpp for the table) at a point of [-1, 1]^3.
double sheppLoganValue(double x, double y, double z);
/// The noise generator's value of voxel `index` (linear, x fastest): uniform in [0, 1),
/// a multiple of 2^-24 so that float32 holds it exactly.
float noiseValue(uint64_t seed, uint64_t index);

struct HeadPhantomOptions;
/// The head phantom of core/head_phantom.h, node-centred (a voxel is 2 / (max dims − 1)).
RawGrid makeHeadPhantom(const std::array<int64_t, 3>& dims, const HeadPhantomOptions& options);
RawGrid makeMarschnerLobb(const std::array<int64_t, 3>& dims);
RawGrid makeSheppLogan(const std::array<int64_t, 3>& dims, int antialias = 4);
/// max(0, 1 - r / radius): a cone-shaped radial falloff, 1 at the centre.
RawGrid makeSphere(const std::array<int64_t, 3>& dims, double radius);
/// 1 where |x|, |y| and |z| are all ≤ halfSize, else 0.
RawGrid makeBox(const std::array<int64_t, 3>& dims, double halfSize);
/// (c + 1) / 2 along `axis` (0 = x, 1 = y, 2 = z): 0 at the first voxel, 1 at the last.
RawGrid makeRamp(const std::array<int64_t, 3>& dims, int axis);
RawGrid makeConstant(const std::array<int64_t, 3>& dims, double value);
RawGrid makeNoise(const std::array<int64_t, 3>& dims, uint64_t seed);

}  // namespace ibatm
