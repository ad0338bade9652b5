/// @file sweep.h
/// @brief Expanding an experiment's `sweep` into the list of points it names.
///
/// A sweep is one block or a list of blocks; the points of a list are the blocks'
/// points one after another (a union, so each measure can get its own range). Inside a
/// block every part is one axis of a product, in this order:
///
/// @code
/// sweep:
///   name: gradient            # optional; becomes the `block` column of metrics.csv
///   grid:                     # one axis per key, the first key varying slowest
///     compositing.weights.max_intensity: {linspace: [0, 1, 11]}
///     sampling.precision: [float, double]  # a list: any YAML values (maps too)
///     sampling.step: {geomspace: [4, 0.125, 6]}
///   zip:                      # equal-length lists advancing together: one axis
///     camera.azimuth: [0, 90]
///     camera.elevation: [10, 30]
///   random: {samples: 8, seed: 1, ranges: {compositing.weights.depth: [0, 100]}}
///   latin_hypercube: {samples: 8, seed: 1, ranges: {KEY: [lo, hi], ...}}
/// @endcode
///
/// Random and Latin-hypercube samples come from a 64-bit SplitMix generator seeded by
/// `seed`, so a sweep expands to the same numbers on every platform and library (the
/// standard distributions are implementation-defined). Numbers are written with 12
/// significant digits, so `linspace: [0, 1, 11]` gives 0.1, not 0.10000000000000001,
/// in names, configs and the table.
#pragma once

#include "core/errors.h"
#include "core/param_dict.h"

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <vector>

namespace ibatm {

/// The most renders an experiment may expand to (variants × sweep points), and so the
/// most values of one axis: a larger sweep is refused before any point is made.
constexpr size_t kMaxRenders = 1'000'000;

/// One dotted key set to one value, with the place in the experiment file that set it.
struct Assignment {
    std::string key;
    YAML::Node value;
    SourceLocation where;
};

/// One point of a sweep.
struct SweepPoint {
    std::string name;   ///< "max_intensity=0.5,max_gradient=0.2" or "lhs07"
    std::string block;  ///< the block's `name` ("" when it has none)
    std::vector<Assignment> assignments;
};

/// Expands `sweep` (a map or a list of maps), read from the experiment's root dict;
/// each point is rendered `copies` times (once per named variant).
/// @throw ConfigError naming file:line:key for a malformed sweep, or one of more than
///        kMaxRenders renders (counted before a point is made).
std::vector<SweepPoint> expandSweep(ParamDict& root, const std::string& key = "sweep", size_t copies = 1);

/// `n` evenly spaced numbers from `a` to `b` inclusive (n = 1 gives a).
std::vector<double> linspace(double a, double b, int n);
/// `n` numbers from `a` to `b` inclusive with a constant ratio (a, b > 0).
std::vector<double> geomspace(double a, double b, int n);

/// SplitMix64 (Steele, Lea & Flood 2014): small, fast, the same stream everywhere.
class SplitMix64 {
public:
    explicit SplitMix64(uint64_t seed) : mState(seed) {}
    uint64_t next();
    /// Uniform in [0, 1) with 53 random bits.
    double uniform();
    /// Uniform integer in [0, n) without modulo bias.
    uint64_t below(uint64_t n);

private:
    uint64_t mState;
};

/// `samples` points in the unit cube [0, 1)^dims, one per row: a Latin hypercube (each
/// axis cut into `samples` equal strata, each stratum holding exactly one point, at a
/// uniform position inside it; strata matched across axes by independent random
/// permutations).
std::vector<std::vector<double>> latinHypercube(int samples, int dims, uint64_t seed);

/// The text a number gets in names, configs and tables (12 significant digits).
std::string formatSweepNumber(double v);

/// Replaces every character that is not safe in a file name ([A-Za-z0-9._=,+-]) by '_'.
std::string sanitizeName(const std::string& name);

}  // namespace ibatm
