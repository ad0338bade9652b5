/// @file batch_render.cpp
/// @brief renderBatch(): settings grouped by sharesWalk(), each group one walk of the
/// rays (shared_walk.h), in chunks of at most kMembersPerWalk renders.
#include "core/batch_render.h"

#include "core/shared_walk.h"

#include <algorithm>
#include <string>

namespace ibatm {

namespace {

// A field added to one of these changes what sharesWalk must compare: decide whether it
// changes the walk, compare it below, then update the size.
static_assert(sizeof(CameraSettings) == 72, "CameraSettings changed: does sharesWalk compare the new field?");
static_assert(sizeof(SamplingSettings) == 32, "SamplingSettings changed: does sharesWalk compare the new field?");
static_assert(sizeof(Shading) == 40, "Shading changed: does sharesWalk compare the new field?");
static_assert(sizeof(TransferFunction) == 64, "TransferFunction changed: does sharesWalk compare the new field?");

bool sameCamera(const CameraSettings& a, const CameraSettings& b)
{
    return a.type == b.type && a.axis == b.axis && a.axisSign == b.axisSign && a.azimuth == b.azimuth &&
           a.elevation == b.elevation && a.perspective == b.perspective && a.fov == b.fov && a.zoom == b.zoom &&
           a.roll == b.roll && a.width == b.width && a.height == b.height;
}

bool sameSampling(const SamplingSettings& a, const SamplingSettings& b)
{
    return a.step == b.step && a.offset == b.offset && a.jitter == b.jitter && a.seed == b.seed;
}

bool sameShading(const Shading& a, const Shading& b)
{
    if (!a.enabled && !b.enabled) return true;  // the parameters are not used
    return a.enabled == b.enabled && a.ambient == b.ambient && a.diffuse == b.diffuse && a.specular == b.specular &&
           a.shininess == b.shininess;
}

/// The modes BatchKernel composites: dvr and ibatm (eq. 4 and 10), and mida except
/// Voreen's blend inside the loop.
bool batchable(const RenderSettings& s)
{
    const auto& c = s.compositing;
    if (c.mode == Mode::Mida) return c.gamma <= 0.0 || c.midaBlend == MidaBlend::Post;
    return c.mode == Mode::Dvr || c.mode == Mode::Ibatm;
}

}  // namespace

bool sharesWalk(const RenderSettings& a, const RenderSettings& b)
{
    // float64 renders stay the reference path, one sample at a time.
    if (a.precision != Precision::Float || b.precision != Precision::Float) return false;
    if (!batchable(a) || !batchable(b)) return false;
    if (a.skipping != b.skipping) return false;
    if (!sameCamera(a.camera, b.camera) || !sameSampling(a.sampling, b.sampling)) return false;
    if (!sameShading(a.shading, b.shading)) return false;
    // A render that needs gradients samples s from the packed layout, one that does not
    // from the native voxels; the two agree to ulps only, so they do not share samples.
    if ((requiredInputs(a) & kNeedGradient) != (requiredInputs(b) & kNeedGradient)) return false;
    // mida never skips: with skipping on, a walk shared with dvr or ibatm would cost them theirs.
    const bool midaA = a.compositing.mode == Mode::Mida, midaB = b.compositing.mode == Mode::Mida;
    return midaA == midaB || !a.skipping;
}

std::vector<RenderResult> renderBatch(Volume& volume, const std::vector<RenderSettings>& settings)
{
    return renderBatch(volume, settings, nullptr);
}

std::vector<RenderResult> renderBatch(Volume& volume, const std::vector<RenderSettings>& settings,
                                      std::vector<BatchWalk>* walks, size_t membersPerWalk)
{
    membersPerWalk = std::max<size_t>(1, membersPerWalk);
    std::vector<RenderResult> out(settings.size());
    struct Group {
        std::vector<size_t> index;
        std::vector<std::string> measures;  // the union's keys
    };
    std::vector<Group> groups;
    for (size_t i = 0; i < settings.size(); ++i) {
        std::vector<std::string> keys;
        if (settings[i].compositing.mode == Mode::Ibatm)
            for (const auto& m : settings[i].compositing.measures) keys.push_back(measureKey(*m.measure));
        auto fits = [&](const Group& g) {
            if (g.index.size() >= membersPerWalk || !sharesWalk(settings[g.index.front()], settings[i])) return false;
            size_t added = 0;  // BatchKernel holds up to kMaxWalkMeasures δ streams
            for (const auto& k : keys) added += std::find(g.measures.begin(), g.measures.end(), k) == g.measures.end();
            return g.measures.size() + added <= kMaxWalkMeasures && keys.size() <= kMaxWalkMeasures;
        };
        auto g = std::find_if(groups.begin(), groups.end(), fits);
        if (g == groups.end()) g = groups.insert(groups.end(), Group{});
        g->index.push_back(i);
        for (auto& k : keys)
            if (std::find(g->measures.begin(), g->measures.end(), k) == g->measures.end()) g->measures.push_back(k);
    }
    for (const Group& group : groups) {
        const auto& g = group.index;
        if (g.size() == 1) {  // the separate render's own path
            RenderResult& r = out[g.front()];
            r = render(volume, settings[g.front()]);
            if (walks) walks->push_back({{g.front()}, r.stats.renderMs, r.stats.samplesEvaluated});
            continue;
        }
        BatchWalk w = renderSharedWalk(volume, settings, g, out);
        if (walks) walks->push_back(std::move(w));
    }
    return out;
}

}  // namespace ibatm
