/// @file run_metrics.h
/// @brief The metrics of one render of `ibatm run`, against its reference.
#pragma once

#include "core/image.h"
#include "experiments/experiment.h"
#include "experiments/run/run_images.h"

#include <map>
#include <string>

namespace ibatm {

/// What the metrics depend on besides the images: a record computed with another key is redone.
std::string metricsKey(const ExperimentSpec& spec);

/// The experiment's metrics of a render: against the reference (display or HDR images,
/// as the experiment compares) when given, and the display image's own statistics.
/// Only the metrics the experiment names are computed.
std::map<std::string, double> computeMetrics(const ExperimentSpec& spec, const Image& display, const Image& hdr,
                                             const RenderImagePair* reference);

}  // namespace ibatm
