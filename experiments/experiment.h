/// @file experiment.h
/// @brief An experiment file (configs/paper, configs/ablations): a base render config,
///        named variants and/or a sweep, a reference, metrics, a montage and plots.
///
/// @code
/// experiment: fig2                 # results/fig2/ (default: the file's stem)
/// title: "Figure 2: Engine block"  # montage and index.html heading
/// base: ../base/engine.yaml        # a render config file (relative to this file) or a map
/// fallback: {generator: shepp_logan, size: 128}   # when a data: volume is missing
/// variants:                        # named overrides; dotted keys
///   A: {caption: Direct volume rendering, set: {compositing.mode: dvr}}
///   B: {caption: Max gradient, set: {compositing.weights: {max_gradient: 1}}}
/// sweep: {grid: {sampling.step: [1, 0.5]}}    # see sweep.h; crossed with the variants
/// reference: A                     # a variant's name, or {set: {...}}: base + each
///                                  # variant's own set + these keys (one per variant)
/// metrics: [psnr, ssim, flip, mean_brightness, coverage]
/// compare: display                 # display (tone-mapped PNG) | hdr (the EXR)
/// montage: {columns: 3, panel_width: 320, letters: true}
///   # or a grid: {grid: {x: dotted.key, y: dotted.key}}
/// plots: [{name: bright, kind: curves, x: "compositing.weights.*", y: [mean_brightness]}]
/// sequence: {key: camera.azimuth, video: turntable.mp4, normalise_by: A}
///   # the renders of each variant as frames over `key`: a video, a GIF preview and the
///   # metrics flicker and flicker_raw (experiments/claims/sequence_report.h)
/// @endcode
///
/// Metric `boundary_contrast` (experiments/claims/boundary_contrast.h) reads its
/// reference as the footprint of a labelled structure, e.g. a MIP of the structure's mask.
///
/// Every key is read through ParamDict, so a typo anywhere names file:line:key. Values a
/// variant or sweep sets are located at the place in this file that set them
/// (ConfigOrigin::overriddenAt), even when the base config is another file.
#pragma once

#include "experiments/claims/sequence_report.h"
#include "experiments/data_root.h"
#include "experiments/sweep.h"

#include <yaml-cpp/yaml.h>

#include <memory>
#include <string>
#include <vector>

namespace ibatm {

/// The metrics a row of metrics.csv can hold, in column order.
const std::vector<std::string>& metricNames();
/// Metrics that need a reference image (all but mean_brightness and coverage).
bool metricNeedsReference(const std::string& name);

/// One render of the experiment: a named variant × a sweep point, or a reference.
struct VariantSpec {
    std::string name;     ///< unique; the folder results/<experiment>/<name>/
    std::string caption;  ///< under its montage panel
    std::string group;    ///< the named variant it came from ("" without variants)
    std::string block;    ///< the sweep block's name ("" when none)
    std::vector<Assignment> assignments;  ///< the variant's `set`, then the sweep point's
    bool isReference = false;
    std::string reference;  ///< name of the render its metrics compare against ("" = none)
};

struct MontageSpec {
    std::string title;
    int columns = 0;         ///< 0: one row up to 6 panels, else ceil(sqrt(n)) columns
    int panelWidth = 0;      ///< panels are scaled to this width; 0 = their own size
    bool letters = true;     ///< panel letters A, B, C, ... (list layout only)
    std::string gridX, gridY;  ///< dotted keys: a grid with one column/row per value
    bool enabled = true;
};

struct PlotSpec {
    std::string name;  ///< plots/<name>.png
    std::string json;  ///< the plot's map as JSON, passed to experiments/plot_experiment.py
};

struct ExperimentSpec {
    std::string file;         ///< the experiment file as given
    std::string name;         ///< results/<name>
    std::string title;
    std::string description;
    std::string baseFile;     ///< the file the base comes from (= file when inline)
    std::string baseDir;      ///< anchors the base config's relative paths
    bool baseInline = false;
    std::string text;         ///< the experiment file's text (hashed into provenance)
    std::string baseText;     ///< text of baseFile, reparsed per variant (fresh marks)
    YAML::Node fallbackVolume;
    SourceLocation fallbackWhere;
    std::vector<VariantSpec> variants;  ///< references first, then the variants in order
    std::vector<std::string> metrics;
    bool compareHdr = false;
    MontageSpec montage;
    std::vector<PlotSpec> plots;
    SequenceSpec sequence;
    std::vector<std::string> paramKeys;  ///< every dotted key a variant sets, first-seen order
};

/// Reads and expands an experiment file. @throw ConfigError (file:line:key), IoError.
ExperimentSpec loadExperiment(const std::string& path);

/// The render config of one variant: the base, the variant's assignments, then the
/// command line's --set overrides; `data:` paths resolved against `dataRoot`, or the
/// fallback volume when the file is missing (then `note` says so). `output` is
/// removed: a variant's files have fixed names in its folder.
struct VariantConfig {
    YAML::Node root;
    std::shared_ptr<ConfigOrigin> origin;
    std::string note;  ///< "" or why the fallback volume was used
};
VariantConfig buildVariantConfig(const ExperimentSpec& spec, const VariantSpec& variant,
                                 const std::vector<std::string>& overrides, const DataRoot& dataRoot);

/// Sets dotted `key` of `root` to `value`, creating maps on the way.
/// @throw ConfigError at `where` when a part of the key is not a map.
void setDotted(YAML::Node& root, const std::string& key, const YAML::Node& value,
               const SourceLocation& where);

/// The value a dotted key has in `root`, as flow YAML text ("" when absent).
std::string dottedValueText(const YAML::Node& root, const std::string& key);

/// A YAML node as JSON (scalars become strings, except true/false/null and numbers).
std::string yamlToJson(const YAML::Node& node);

}  // namespace ibatm
