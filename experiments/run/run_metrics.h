/// @file run_metrics.h
/// @brief The metrics of one render of `ibatm run`, against its reference.
#pragma once

#include "core/image.h"
#include "experiments/experiment.h"

#include <map>
#include <string>

namespace ibatm {

/// What the metrics depend on besides the images: a record computed with another key is redone.
std::string metricsKey(const ExperimentSpec& spec);

/// The experiment's metrics of a render: against the reference (display or HDR images,
/// as the experiment compares) when given, and the display image's own statistics.
std::map<std::string, double> computeMetrics(const ExperimentSpec& spec, const Image& display, const Image& hdr,
                                             const Image* refDisplay, const Image* refHdr);

}  // namespace ibatm
