/// @file run_record.h
/// @brief `metrics.json`, the commit marker of one finished render of `ibatm run`.
///
/// A record is written last, after the render's images and config, and carries the
/// config hash: a variant whose record has the current hash (and whose images exist)
/// is up to date, so an interrupted run resumes where it stopped.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <string>

namespace ibatm {

struct Record {
    bool valid = false;
    std::string hash, role, note, copiedFrom, datasetSource, datasetChecksum;
    double renderMs = NAN;  ///< the render's share of its batch's time
    int64_t samples = 0, samplesNominal = 0, rays = 0;
    int threads = 0, width = 0, height = 0;
    /// The shared walk it was rendered in: its id in the run that rendered it, how many
    /// renders shared it, and the batch's whole time.
    int batch = 0, batchSize = 0;
    double batchMs = NAN;
    std::string reference, referenceHash, metricsKey;  ///< what the metrics were computed against
    std::map<std::string, double> metrics;
};

/// Reads `dir/metrics.json`; a missing or unreadable one is simply not valid (the render reruns).
Record readRecord(const std::string& dir);

/// Writes `dir/metrics.json` atomically (temporary + rename).
void writeRecord(const std::string& dir, const std::string& name, const Record& record);

}  // namespace ibatm
