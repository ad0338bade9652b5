/// @file explorer_session.h
/// @brief What `ibatm explore` keeps between requests: the base config, its volume
///        (loaded once, with gradients and bound measures) and the rules a request obeys.
///
/// A request's parameters are dotted keys with values, applied to the base config as
/// `ibatm render CONFIG --set KEY=VALUE` would apply them and read by the same parser
/// (core/render_config.h), so a bad value is the ConfigError `ibatm render` prints.
/// Keys that name files (volume, output, plugins) are refused: a request sets
/// parameters only. Image and work sizes are limited, so no request can ask for more
/// memory or time than a few seconds of rendering.
#pragma once

#include "core/measure_registry.h"
#include "core/renderer.h"
#include "core/weight_cache.h"
#include "experiments/bound_measures.h"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace ibatm {

/// The most pixels one request may render, and the most samples (pixels × the
/// nominal samples of the longest ray: 4e9 is a minute at the slowest host rates seen).
inline constexpr long long kExploreMaxPixels = 4096LL * 4096LL;
inline constexpr double kExploreMaxSamples = 4e9;
/// The most memory the recorded runs of a frame may take (WeightCache); a frame with
/// more is rendered as such. The engine CT at 512² takes about 0.1 GB.
inline constexpr uint64_t kExploreMaxRecordedBytes = uint64_t(1) << 30;

/// One request's parameters, parsed and checked.
struct ExploreFrame {
    RenderSettings settings;
    YAML::Node resolved;  ///< every key but volume, defaults filled in
};

class ExplorerSession {
public:
    /// Loads `configPath` (data: paths resolved as `ibatm render` does) and its volume.
    /// @throw Error as `ibatm render` would for a bad config or volume.
    ExplorerSession(const std::string& configPath, const std::string& dataRootOption);

    /// Applies `set` (an object of dotted key → number, string (YAML) or boolean) to the
    /// base config. @throw Error with the message `ibatm render --set` would print.
    ExploreFrame parse(const nlohmann::json& set) const;

    /// Renders a frame with its measures bound once per session. Not thread-safe: the
    /// server renders one frame at a time.
    ///
    /// With `recomposite` (the page's full frames), an ibatm frame is composited from the
    /// runs of the last frame recorded (WeightCache: within 1e-6 of the render, in
    /// milliseconds) when it differs from it only in weights of the recorded measures and
    /// in tone map. Else, when it differs from the previous such frame only in weights
    /// (the user moves weights), it is recorded (1.3–1.8 renders' time) for the next,
    /// and composited, unless its runs took more than kExploreMaxRecordedBytes the last
    /// time; any other frame is rendered as such. `recorded` (unless
    /// null) names the recorded measures of a composited frame, else it is left empty.
    RenderResult render(const ExploreFrame& frame, bool recomposite = false, std::vector<std::string>* recorded = nullptr);

    /// Records an ibatm frame (the one on screen, while the view rests) so that the next
    /// move of its weights is composited. @return the measures recorded, none when the
    /// frame is not ibatm, its runs do not fit, or its settings.cancel was raised.
    std::vector<std::string> record(const ExploreFrame& frame);
    /// The same for many frames, through renderBatch (one walk where they share it).
    std::vector<RenderResult> renderMany(const std::vector<ExploreFrame>& frames);

    /// The frame as a render config that `ibatm render` reproduces bit for bit.
    std::string configYaml(const ExploreFrame& frame) const;

    /// The page's starting point: the measures (name, description, scale, whether it
    /// can be made without parameters), the modes, and the base values of its controls.
    nlohmann::json info() const;

    const std::string& configPath() const { return mConfigPath; }

    /// `set` as the YAML map of an experiment variant's `set` (dotted key → value).
    static YAML::Node setYaml(const nlohmann::json& set);

private:
    ExploreFrame parseLocked(const nlohmann::json& set) const;

    RenderSettings bound(const ExploreFrame& frame);
    /// Records `s` into mRecorded (false when its runs do not fit or it was cancelled).
    bool recordFrame(const RenderSettings& s);
    /// The names of mRecorded's measures.
    std::vector<std::string> recordedNames() const;

    std::string mConfigPath;
    std::string mBaseDir;
    MeasureRegistry mRegistry;
    YAML::Node mBase;            ///< the config as loaded, volume path made absolute
    YAML::Node mVolumeResolved;  ///< the volume section with its defaults
    YAML::Node mBaseResolved;    ///< the base config's resolved parameters
    Volume mVolume;
    BoundMeasures mBound;
    std::optional<WeightCache> mRecorded;  ///< the last frame recorded for recompositing
    std::optional<RenderSettings> mLastFull;  ///< the last frame asked for with `recomposite`
    std::optional<RenderSettings> mTooLarge;  ///< the last frame whose runs did not fit
    mutable std::mutex mParseLock;  ///< yaml-cpp nodes are not safe to read from many threads
};

}  // namespace ibatm
