#include "experiments/cluster/render_cost.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace ibatm {

namespace {

constexpr int kUnknownSide = 256;

/// The voxel grid named by the volume section, as far as the section says it.
std::array<double, 3> gridOf(const YAML::Node& volume)
{
    std::array<double, 3> d{kUnknownSide, kUnknownSide, kUnknownSide};
    try {
        if (volume.IsMap() && volume["dims"] && volume["dims"].IsSequence() && volume["dims"].size() == 3) {
            for (size_t i = 0; i < 3; ++i) d[i] = std::max(1.0, volume["dims"][i].as<double>());
        } else if (volume.IsMap() && volume["generator"]) {
            d.fill(volume["size"] ? std::max(1.0, volume["size"].as<double>()) : 64.0);  // generators.cpp's default
        }
    } catch (const YAML::Exception&) {
        // A malformed size is the config's error, reported when the volume loads.
    }
    return d;
}

}  // namespace

int64_t plannedRenderCost(const RenderSettings& settings, const YAML::Node& volume)
{
    const std::array<double, 3> d = gridOf(volume);
    const double step = std::max(1e-3, settings.sampling.step);
    const CameraSettings& cam = settings.camera;
    double pixels = 0, samplesPerRay = 0;
    if (cam.type == CameraSettings::Type::Axis) {
        const int a = std::clamp(cam.axis, 0, 2);
        pixels = d[size_t((a + 1) % 3)] * d[size_t((a + 2) % 3)];
        samplesPerRay = d[size_t(a)] / step;
    } else {
        pixels = double(cam.width) * cam.height;
        samplesPerRay = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / step;
    }
    return std::max<int64_t>(1, int64_t(std::llround(std::min(pixels * samplesPerRay, 1e18))));
}

}  // namespace ibatm
