#include "experiments/sweep.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>

namespace ibatm {

namespace {

/// One value an axis can take: the part it adds to a point's name and what it sets.
struct AxisOption {
    std::string namePart;
    std::vector<Assignment> assignments;
};
using Axis = std::vector<AxisOption>;

std::string shortKey(const std::string& dotted)
{
    const size_t dot = dotted.rfind('.');
    return dot == std::string::npos ? dotted : dotted.substr(dot + 1);
}

YAML::Node numberNode(double v) { return YAML::Node(formatSweepNumber(v)); }

/// An error about a whole map (its own line, its dotted name without a trailing dot).
ConfigError mapError(const ParamDict& d, const std::string& what)
{
    std::string key = d.dotted("");
    if (!key.empty() && key.back() == '.') key.pop_back();
    return ConfigError(d.location(""), key, what);
}

/// The values of one grid or zip key: a list, or {linspace|geomspace: [a, b, n]}.
std::vector<YAML::Node> axisValues(ParamDict& part, const std::string& key)
{
    part.markRead(key);
    const YAML::Node n = part.node()[key];
    std::vector<YAML::Node> values;
    if (n.IsSequence()) {
        for (const auto& e : n) values.push_back(e);
        if (values.empty()) throw part.error(key, "the list of values is empty");
        return values;
    }
    if (!n.IsMap())
        throw part.error(key, "expected a list of values, {linspace: [a, b, n]} or {geomspace: [a, b, n]}");
    ParamDict gen(n, std::make_shared<ConfigOrigin>(part.origin()), part.dotted(key));
    const bool lin = gen.has("linspace"), geo = gen.has("geomspace");
    if (lin == geo) throw part.error(key, "give exactly one of linspace or geomspace");
    const std::string kind = lin ? "linspace" : "geomspace";
    const auto abn = gen.getDoubles(kind, {}, 3);
    if (!(abn[2] >= 1 && abn[2] <= double(kMaxRenders)) || double(int(abn[2])) != abn[2])
        throw gen.error(kind, "the third number (the count) must be an integer in [1, " +
                                  std::to_string(kMaxRenders) + "]");
    const int count = int(abn[2]);
    if (geo && !(abn[0] > 0 && abn[1] > 0)) throw gen.error(kind, "geomspace needs a > 0 and b > 0");
    gen.checkUnused();
    for (double v : lin ? linspace(abn[0], abn[1], count) : geomspace(abn[0], abn[1], count))
        values.push_back(numberNode(v));
    return values;
}

std::string valueNamePart(const std::string& key, const YAML::Node& v, size_t index)
{
    if (v.IsScalar()) return shortKey(key) + "=" + v.Scalar();
    return shortKey(key) + "#" + std::to_string(index);
}

Axis gridAxis(ParamDict& grid, const std::string& key)
{
    Axis axis;
    const auto values = axisValues(grid, key);
    for (size_t i = 0; i < values.size(); ++i)
        axis.push_back({valueNamePart(key, values[i], i), {{key, values[i], grid.location(key)}}});
    return axis;
}

Axis zipAxis(ParamDict& zip)
{
    Axis axis;
    size_t length = 0;
    std::string firstKey;
    for (const auto& key : zip.keys()) {
        const auto values = axisValues(zip, key);
        if (axis.empty()) {
            length = values.size();
            firstKey = key;
            axis.resize(length);
        } else if (values.size() != length) {
            throw zip.error(key, "has " + std::to_string(values.size()) + " values but " + firstKey +
                                     " has " + std::to_string(length) + "; zipped lists must be equally long");
        }
        for (size_t i = 0; i < length; ++i) {
            AxisOption& o = axis[i];
            o.namePart += (o.namePart.empty() ? "" : ",") + valueNamePart(key, values[i], i);
            o.assignments.push_back({key, values[i], zip.location(key)});
        }
    }
    if (axis.empty()) throw mapError(zip, "zip needs at least one key");
    return axis;
}

/// `random` or `latin_hypercube`: {samples, seed, ranges: {KEY: [lo, hi]}}.
Axis sampledAxis(ParamDict& spec, bool latin)
{
    const int samples = spec.getInt("samples", 0);
    if (samples < 1) throw spec.error("samples", "is required: a positive number of samples");
    if (size_t(samples) > kMaxRenders)
        throw spec.error("samples", "at most " + std::to_string(kMaxRenders) + " samples, got " + std::to_string(samples));
    const int seed = spec.getInt("seed", 0);
    ParamDict& ranges = spec.child("ranges");
    const auto keys = ranges.keys();
    if (keys.empty()) throw spec.error("ranges", "is required: {dotted.key: [lo, hi], ...}");
    std::vector<std::array<double, 2>> bounds;
    for (const auto& k : keys) {
        const auto lh = ranges.getDoubles(k, {}, 2);
        if (lh[0] > lh[1]) throw ranges.error(k, "the lower bound is above the upper bound");
        bounds.push_back({lh[0], lh[1]});
    }
    spec.checkUnused();

    std::vector<std::vector<double>> unit;
    if (latin) {
        unit = latinHypercube(samples, int(keys.size()), static_cast<uint64_t>(int64_t{seed}));
    } else {
        SplitMix64 rng{static_cast<uint64_t>(int64_t{seed})};
        unit.assign(static_cast<size_t>(samples), std::vector<double>(keys.size()));
        for (auto& row : unit)
            for (auto& u : row) u = rng.uniform();
    }
    const int width = std::max(2, int(std::to_string(samples - 1).size()));
    Axis axis;
    for (int i = 0; i < samples; ++i) {
        std::string index = std::to_string(i);
        index.insert(0, size_t(std::max(0, width - int(index.size()))), '0');
        AxisOption o{std::string(latin ? "lhs" : "random") + index, {}};
        for (size_t d = 0; d < keys.size(); ++d) {
            const double v = bounds[d][0] + (bounds[d][1] - bounds[d][0]) * unit[size_t(i)][d];
            o.assignments.push_back({keys[d], numberNode(v), ranges.location(keys[d])});
        }
        axis.push_back(std::move(o));
    }
    return axis;
}

/// "11 × 11 × 10000" for a message.
std::string pointCount(const std::vector<Axis>& axes)
{
    std::string s;
    for (const Axis& a : axes) s += (s.empty() ? "" : " × ") + std::to_string(a.size());
    return s;
}

std::vector<SweepPoint> expandBlock(ParamDict& block, size_t copies)
{
    const std::string name = block.getString("name", "");
    std::vector<Axis> axes;
    if (block.has("grid")) {
        ParamDict& grid = block.child("grid");
        for (const auto& key : grid.keys()) axes.push_back(gridAxis(grid, key));
    }
    if (block.has("zip")) axes.push_back(zipAxis(block.child("zip")));
    if (block.has("random")) axes.push_back(sampledAxis(block.child("random"), false));
    if (block.has("latin_hypercube")) axes.push_back(sampledAxis(block.child("latin_hypercube"), true));
    for (const char* part : {"grid", "zip", "random", "latin_hypercube"}) block.markRead(part);
    block.checkUnused();
    if (axes.empty()) throw mapError(block, "a sweep block needs grid, zip, random or latin_hypercube");
    // Counted before any point is made: `copies` renders each (the named variants).
    size_t total = 1;
    for (const Axis& a : axes) {
        if (a.size() > kMaxRenders / copies / total)
            throw mapError(block, "expands to " + (copies > 1 ? std::to_string(copies) + " variants × " : std::string()) +
                                      pointCount(axes) + " renders, more than the limit of " +
                                      std::to_string(kMaxRenders) + "; split it or use random / latin_hypercube samples");
        total *= a.size();
    }

    // Odometer over the axes, the last axis varying fastest.
    std::vector<SweepPoint> points;
    std::vector<size_t> index(axes.size(), 0);
    for (;;) {
        SweepPoint p{"", name, {}};
        for (size_t a = 0; a < axes.size(); ++a) {
            const AxisOption& o = axes[a][index[a]];
            p.name += (p.name.empty() ? "" : ",") + o.namePart;
            p.assignments.insert(p.assignments.end(), o.assignments.begin(), o.assignments.end());
        }
        p.name = sanitizeName(p.name);
        points.push_back(std::move(p));
        size_t a = axes.size();
        while (a > 0 && ++index[a - 1] == axes[a - 1].size()) index[--a] = 0;
        if (a == 0) break;
    }
    return points;
}

}  // namespace

std::vector<double> linspace(double a, double b, int n)
{
    std::vector<double> v;
    for (int i = 0; i < n; ++i) v.push_back(n == 1 ? a : a + (b - a) * double(i) / double(n - 1));
    return v;
}

std::vector<double> geomspace(double a, double b, int n)
{
    std::vector<double> v;
    for (double e : linspace(std::log(a), std::log(b), n)) v.push_back(std::exp(e));
    if (n > 1) v.front() = a, v.back() = b;  // exact ends, whatever exp(log(x)) rounds to
    return v;
}

uint64_t SplitMix64::next()
{
    uint64_t z = (mState += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

double SplitMix64::uniform() { return double(next() >> 11) * 0x1.0p-53; }

uint64_t SplitMix64::below(uint64_t n)
{
    // Rejection of the short top range removes the modulo bias.
    const uint64_t limit = ~uint64_t(0) - (~uint64_t(0) % n);
    uint64_t x = next();
    while (x >= limit) x = next();
    return x % n;
}

std::vector<std::vector<double>> latinHypercube(int samples, int dims, uint64_t seed)
{
    SplitMix64 rng(seed);
    std::vector<std::vector<double>> points(static_cast<size_t>(samples), std::vector<double>(static_cast<size_t>(dims)));
    std::vector<size_t> perm(static_cast<size_t>(samples));
    for (int d = 0; d < dims; ++d) {
        std::iota(perm.begin(), perm.end(), size_t(0));
        for (size_t i = perm.size(); i > 1; --i) std::swap(perm[i - 1], perm[rng.below(i)]);  // Fisher-Yates
        for (int i = 0; i < samples; ++i)
            points[size_t(i)][size_t(d)] = (double(perm[size_t(i)]) + rng.uniform()) / double(samples);
    }
    return points;
}

std::string formatSweepNumber(double v)
{
    if (v == 0) return "0";  // no "-0"
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.12g", v);
    return buf;
}

std::string sanitizeName(const std::string& name)
{
    std::string s = name;
    for (char& c : s) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                        c == '.' || c == '_' || c == '=' || c == ',' || c == '+' || c == '-';
        if (!ok) c = '_';
    }
    return s;
}

std::vector<SweepPoint> expandSweep(ParamDict& root, const std::string& key, size_t copies)
{
    root.markRead(key);
    const YAML::Node n = root.node()[key];
    if (!n.IsDefined() || n.IsNull()) return {};
    std::vector<SweepPoint> points;
    if (n.IsMap()) {
        ParamDict& block = root.child(key);
        points = expandBlock(block, copies);
    } else if (n.IsSequence()) {
        const auto origin = std::make_shared<ConfigOrigin>(root.origin());
        for (size_t i = 0; i < n.size(); ++i) {
            ParamDict block(n[i], origin, root.dotted(key) + "[" + std::to_string(i) + "]");
            auto more = expandBlock(block, copies);
            if (more.size() > kMaxRenders / copies - points.size())
                throw mapError(block, "the blocks up to this one expand to more than the limit of " +
                                          std::to_string(kMaxRenders) + " renders");
            points.insert(points.end(), more.begin(), more.end());
        }
    } else {
        throw root.error(key, "expected a sweep block (a map) or a list of blocks");
    }
    return points;
}

}  // namespace ibatm
