/// @file volume.h
/// @brief ibatm.Volume: a loaded volume that keeps what renders precompute from it.
///
/// A Volume holds core's Volume (the normalised field, its gradients and macro cells
/// once computed) and the measures bound to it (experiments/bound_measures.h), so the
/// renders of a notebook load and precompute once. Renders from several Python threads
/// may share one Volume: what a render needs is prepared under a lock, and the render
/// itself only reads.
#pragma once

#include "core/volume.h"
#include "experiments/bound_measures.h"

#include <pybind11/pybind11.h>
#include <yaml-cpp/yaml.h>

#include <shared_mutex>
#include <vector>

namespace ibatm::python {

/// A volume ready for renders, and what preparing it took this time (0 when the parts
/// were there already): RenderStats' bind_ms, gradient_ms and skip_grid_ms.
struct PreparedVolume {
    Volume volume;
    double bindMs = 0, gradientMs = 0, skipGridMs = 0;
};

class PyVolume {
public:
    explicit PyVolume(Volume volume) : mVolume(std::move(volume)) {}

    /// Computes what `settings` need (gradients, macro cells, bound measures; each
    /// marked bound) once, then calls `render(const PreparedVolume&)` and returns what it
    /// returns. Renders run under a shared lock, so they overlap; a render that needs a
    /// part not computed yet waits for the running ones and computes it alone, as no
    /// render may read a field while it changes. `resolved[i]` is settings[i]'s
    /// resolved config (for the measures' parameters). Call without the GIL.
    template <class Render>
    auto renderPrepared(std::vector<RenderSettings>& settings, const std::vector<YAML::Node>& resolved,
                        Render&& render)
    {
        std::vector<PreparedVolume> prepared(settings.size());
        for (;;) {
            {
                std::shared_lock lock(mMutex);
                if (!needsWork(settings)) {
                    for (size_t i = 0; i < settings.size(); ++i) bind(settings[i], resolved[i], prepared[i]);
                    return render(prepared);
                }
            }
            std::unique_lock lock(mMutex);
            for (size_t i = 0; i < settings.size(); ++i) compute(settings[i], prepared[i]);
        }
    }
    /// Gradients and macro cells now, for renders that will need them.
    void precompute();

    /// The volume; its parts may be computed while one reads it (only under the lock).
    const Volume& volume() const { return mVolume; }

private:
    bool needsWork(const std::vector<RenderSettings>& settings) const;
    void compute(const RenderSettings& settings, PreparedVolume& prepared);
    void bind(RenderSettings& settings, const YAML::Node& resolved, PreparedVolume& prepared);

    std::shared_mutex mMutex;
    Volume mVolume;
    bool mMacroWithGradients = false;  // the macro cells hold gradient bounds
    BoundMeasures mBound;
};

void bindVolume(pybind11::module_& m);

}  // namespace ibatm::python
