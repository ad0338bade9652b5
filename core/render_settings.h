/// @file render_settings.h
/// @brief Everything a render needs besides the volume, as read from a config.
#pragma once

#include "core/camera.h"
#include "core/measure.h"
#include "core/transfer_function.h"

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace ibatm {

enum class Mode { Dvr, Ibatm, Mida, Mip, Mgmp, Minip, Average, AttenuatedMip };
const std::vector<std::string>& modeNames();  ///< in Mode order
const char* modeName(Mode m);

enum class MidaBlend { Post, InLoop };
enum class Precision { Float, Double };

struct ActiveMeasure {
    std::shared_ptr<const Measure> measure;
    double weight = 0;
    /// Measure::bind already applied for the volume rendered: render() leaves it as it is.
    bool bound = false;
};

struct CompositingSettings {
    Mode mode = Mode::Ibatm;
    std::vector<ActiveMeasure> measures;  ///< ibatm: the measures with weight > 0
    double gamma = 0;                     ///< mida, [−1, 1]
    MidaBlend midaBlend = MidaBlend::Post;
    double attenuation = 0.05;            ///< attenuated_mip
};

struct ToneMapSettings {
    double brightness = 1, contrast = 1, gamma = 1;
};

/// A render a newer request may supersede (the explorer): it is cancelled once
/// `*generation` no longer equals `expected`. renderTiles() then skips the tiles not yet
/// begun, so the image is incomplete and must be discarded. Unset, it costs one branch
/// per tile and changes nothing.
struct CancelFlag {
    const std::atomic<uint64_t>* generation = nullptr;
    uint64_t expected = 0;
    bool raised() const { return generation && generation->load(std::memory_order_relaxed) != expected; }
};

struct RenderSettings {
    CameraSettings camera;
    SamplingSettings sampling;
    Precision precision = Precision::Float;
    TransferFunction transfer;
    Shading shading;
    CompositingSettings compositing;
    ToneMapSettings tonemap;
    int tileSize = 16;    ///< pixels per tile side (any value gives the same image)
    int threads = 0;      ///< 0 = every core
    bool skipping = true; ///< early ray termination where exact
    CancelFlag cancel;    ///< checked before each tile; unset by default
};

/// The active measures sorted by name: Σ w·δ is summed in this order, so the image
/// does not depend on the order the config lists the weights in.
std::vector<ActiveMeasure> canonicalOrder(std::vector<ActiveMeasure> measures);

/// What the samples must carry for these settings (MeasureNeeds bits): what the
/// active measures read, plus g for gradient thresholds, shading and `mgmp`.
uint32_t requiredInputs(const RenderSettings& settings);

}  // namespace ibatm
