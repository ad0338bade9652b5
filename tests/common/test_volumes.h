/// @file test_volumes.h
/// @brief Volumes and settings built in code for the test suites (nothing is downloaded).
#pragma once

#include "core/param_dict.h"
#include "core/render_settings.h"
#include "core/volume.h"
#include "measures/register_builtin.h"

#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <vector>

namespace ibatm::test {

/// A random orbit camera (any azimuth, elevation within ±70°, perspective for 30 %,
/// 17–40 pixels a side) and step (1 voxel for 40 %, else 0.4–1.3).
inline void randomOrbitView(std::mt19937& rng, RenderSettings& s)
{
    auto uni = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
    s.camera.type = CameraSettings::Type::Orbit;
    s.camera.azimuth = uni(0, 360);
    s.camera.elevation = uni(-70, 70);
    s.camera.perspective = uni(0, 1) < 0.3;
    s.camera.width = int(uni(17, 40));
    s.camera.height = int(uni(17, 40));
    s.sampling.step = uni(0, 1) < 0.4 ? 1.0 : uni(0.4, 1.3);
}

/// A float32 volume whose voxel (i, j, k) is f(i, j, k).
inline Volume makeVolume(std::array<int64_t, 3> dims, const std::function<float(int64_t, int64_t, int64_t)>& f,
                         std::array<double, 3> spacing = {1, 1, 1},
                         std::optional<std::array<double, 2>> window = std::nullopt)
{
    auto raw = std::make_shared<RawGrid>();
    raw->dims = dims;
    raw->spacing = spacing;
    raw->type = VoxelType::Float32;
    raw->data.resize(raw->voxelCount() * sizeof(float));
    for (int64_t k = 0; k < dims[2]; ++k)
        for (int64_t j = 0; j < dims[1]; ++j)
            for (int64_t i = 0; i < dims[0]; ++i) {
                const float v = f(i, j, k);
                std::memcpy(raw->data.data() + raw->linearIndex(i, j, k) * sizeof(float), &v, sizeof v);
            }
    Volume vol;
    vol.dense = std::make_shared<DenseField>(raw, window);
    return vol;
}

/// Uniform random voxels in [0, 1), smoothed a little so gradients are meaningful.
inline Volume makeRandomVolume(uint32_t seed, std::array<int64_t, 3> dims, std::array<double, 3> spacing = {1, 1, 1})
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> v(size_t(dims[0] * dims[1] * dims[2]));
    for (auto& x : v) x = u(rng);
    return makeVolume(
        dims, [&](int64_t i, int64_t j, int64_t k) { return v[size_t(i + dims[0] * (j + dims[1] * k))]; },
        spacing, std::array<double, 2>{0.0, 1.0});
}

/// Settings for an axis camera along `axis` with the given mode and weights.
inline RenderSettings axisSettings(Mode mode, const std::vector<std::pair<std::string, double>>& weights = {},
                                   int axis = 2, int sign = +1)
{
    RenderSettings s;
    s.camera.type = CameraSettings::Type::Axis;
    s.camera.axis = axis;
    s.camera.axisSign = sign;
    s.compositing.mode = mode;
    const MeasureRegistry& reg = builtinMeasureRegistry();
    ParamDict none(YAML::Node(YAML::NodeType::Map), nullptr);
    for (const auto& [name, w] : weights)
        if (w > 0) s.compositing.measures.push_back({reg.create(name, none), w});
    return s;
}

}  // namespace ibatm::test
