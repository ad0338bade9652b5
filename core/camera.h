/// @file camera.h
/// @brief Cameras: pixels to rays, and rays to the samples they take (SPEC §6).
///
/// A camera hands out, per pixel, the samples of its ray in box-local index space:
/// sample k sits at p0 + (k + offset)·stepIndex. The set-up is done in double by
/// every render path, so the fast and reference paths take exactly the same samples
/// and differ only in how they evaluate them.
#pragma once

#include "core/volume.h"

#include <array>
#include <cstdint>
#include <memory>
#include <string>

namespace ibatm {

struct RaySamples {
    std::array<double, 3> p0{0, 0, 0};         ///< box-local index position at the entry
    std::array<double, 3> stepIndex{0, 0, 0};  ///< index-space displacement of one step
    std::array<double, 3> dirWorld{0, 0, 1};   ///< unit view direction in world space
    double offset = 0;                         ///< sample k at entry + (k + offset)·Δ
    double stepWorld = 0;                      ///< Δ in world units
    int64_t count = 0;                         ///< samples inside the box (0: the ray misses)

    std::array<double, 3> position(double k) const
    {
        const double u = k + offset;
        return {p0[0] + u * stepIndex[0], p0[1] + u * stepIndex[1], p0[2] + u * stepIndex[2]};
    }

    /// The fast path's positions, in float: sample k at base + float(k)·step, with base the
    /// position of sample 0 rounded once. Every fast sampler uses this expression (built
    /// without FMA contraction), so a sample's position depends only on k; its error is a
    /// few ulps of the box size, covered by the macro cells' one-voxel apron.
    struct FloatSteps {
        float base[3], step[3];
        void position(int64_t k, float p[3]) const
        {
            const float u = float(int32_t(k));
            for (int a = 0; a < 3; ++a) p[a] = base[a] + u * step[a];
        }
    };
    FloatSteps floatSteps() const
    {
        const auto b = position(0.0);
        return {{float(b[0]), float(b[1]), float(b[2])},
                {float(stepIndex[0]), float(stepIndex[1]), float(stepIndex[2])}};
    }
    std::array<float, 3> floatPosition(int64_t k) const
    {
        std::array<float, 3> p;
        floatSteps().position(k, p.data());
        return p;
    }
};

struct CameraSettings {
    enum class Type { Axis, Orbit };
    Type type = Type::Axis;
    int axis = 2;          ///< axis camera: 0 = x, 1 = y, 2 = z
    int axisSign = +1;     ///< axis camera: +1 looks along +axis
    double azimuth = 30, elevation = 20;  ///< orbit, degrees
    bool perspective = false;
    double fov = 30;       ///< perspective, vertical, degrees
    double zoom = 1;
    double roll = 0;  ///< orbit: degrees the image turns about the view axis (180 = upside down)
    int width = 512, height = 512;  ///< orbit only
};

struct SamplingSettings {
    double step = 1.0;     ///< in units of the smallest spacing
    double offset = 0.5;   ///< orbit: where in its step a sample sits, [0, 1)
    bool jitter = false;   ///< orbit: per-pixel hashed offset
    uint64_t seed = 0;
};

class Camera {
public:
    virtual ~Camera() = default;
    int width() const { return mWidth; }
    int height() const { return mHeight; }
    /// The samples of pixel (x, y); row 0 is the top row.
    virtual RaySamples ray(int x, int y) const = 0;
    virtual std::string toString() const = 0;

protected:
    int mWidth = 0, mHeight = 0;
};

/// The most samples an orbit ray may take along the volume's diagonal (10^8: about a
/// second per ray in the reference path); beyond it a render would never end.
inline constexpr double kMaxSamplesPerRay = 1e8;

/// Makes the camera of the settings for a volume of that geometry.
/// @throw ValueError when an orbit camera's step would exceed kMaxSamplesPerRay.
std::unique_ptr<Camera> makeCamera(const CameraSettings& camera, const SamplingSettings& sampling,
                                   const VolumeGeometry& geometry);

/// The jitter offset of a pixel in [0, 1): a hash of (seed, x, y), thread-independent.
double jitterOffset(uint64_t seed, int x, int y);

}  // namespace ibatm
