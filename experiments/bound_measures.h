/// @file bound_measures.h
/// @brief Measures bound to one volume (Measure::bind), shared by an experiment's renders.
///
/// A sweep renders the same measure, with the same parameters, on the same volume many
/// times. Binding a measure can cost more than the render: `local_variance`'s variance
/// field takes 666 ms on the peers' 256³ volume, and the render 93 ms. The runner keeps
/// one BoundMeasures per loaded volume, so each measure is bound once per volume. A
/// measure's behaviour depends only on its parameters (it is made from them alone) and
/// the volume it is bound to, so the key is its name and resolved parameters.
#pragma once

#include "core/render_settings.h"
#include "core/volume.h"

#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace ibatm {

class BoundMeasures {
public:
    /// Replaces each of the settings' measures with its copy bound to `volume`, binding
    /// it on first use, and marks it bound (render() then leaves it as it is).
    /// @param paramsOf  a measure's resolved parameters as text, given its name.
    template <class ParamsOf>
    void bind(const Volume& volume, RenderSettings& settings, const ParamsOf& paramsOf)
    {
        for (ActiveMeasure& m : settings.compositing.measures) {
            if (m.bound) continue;
            const std::string name = m.measure->info().name;
            m.measure = boundCopy(volume, name + "\n" + paramsOf(name), m.measure);
            m.bound = true;
        }
    }

    /// How many bound copies are kept (measures without bind() keep none).
    size_t size() const;

private:
    std::shared_ptr<const Measure> boundCopy(const Volume& volume, const std::string& key,
                                             const std::shared_ptr<const Measure>& measure);

    mutable std::mutex mMutex;
    std::map<std::string, std::shared_ptr<const Measure>> mBound;  // key → bound copy
};

}  // namespace ibatm
