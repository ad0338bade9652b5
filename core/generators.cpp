/// @file generators.cpp
/// @brief The built-in volumes and their parameters.
#include "core/generators.h"

#include "core/head_phantom.h"
#include "core/param_dict.h"
#include "core/raw_reader.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

namespace ibatm {

namespace {

/// Node-centred coordinate of voxel i of n over [-1, 1].
double nodeCoord(int64_t i, int64_t n)
{
    return n > 1 ? -1.0 + 2.0 * double(i) / double(n - 1) : 0.0;
}

/// Fills a float32 grid with f(x, y, z, linearIndex), one z slice per task.
template <class F>
RawGrid fillGrid(const std::array<int64_t, 3>& dims, F f)
{
    RawGrid g;
    g.dims = dims;
    g.type = VoxelType::Float32;
    g.data.resize(g.voxelCount() * sizeof(float));
    float* out = reinterpret_cast<float*>(g.data.data());
    tbb::parallel_for(tbb::blocked_range<int64_t>(0, dims[2]), [&](const tbb::blocked_range<int64_t>& r) {
        for (int64_t k = r.begin(); k != r.end(); ++k) {
            const double z = nodeCoord(k, dims[2]);
            for (int64_t j = 0; j < dims[1]; ++j) {
                const double y = nodeCoord(j, dims[1]);
                for (int64_t i = 0; i < dims[0]; ++i) {
                    const size_t idx = g.linearIndex(i, j, k);
                    out[idx] = float(f(nodeCoord(i, dims[0]), y, z, idx));
                }
            }
        }
    });
    return g;
}

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): a fixed, portable 64-bit mix.
uint64_t splitMix64(uint64_t x)
{
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

/// One ellipsoid of the Shepp–Logan phantom: semi-axes (a, b, c), centre (x0, y0, z0),
/// rotation θ about z (degrees, from +x toward +y), additive density ρ in tenths.
struct Ellipsoid {
    double a, b, c, x0, y0, z0, thetaDeg;
    int rhoTenths;  ///< integers, so overlapping ellipsoids sum exactly (0.2 - 0.2 is 0, not 1e-17)
};

// The 3-D Shepp–Logan head phantom. Geometry: Kak & Slaney, "Principles of
// Computerized Tomographic Imaging", IEEE Press 1988, Table 3.2 (p. 102; values as
// corrected in the book's errata, http://www.slaney.org/pct/pct-errata.html).
// Densities: Kak & Slaney's are 2, -0.98, -0.02, ... so that soft tissue differs by 1 %
// and is invisible in a render; we use the "modified" high-contrast values (after Toft,
// "The Radon Transform", 1996) as given for this 3-D geometry by Yu, Ye & Wang,
// "Katsevich-type algorithms for variable radius spiral cone-beam CT", Proc. SPIE 5535
// (2004). Cross-checked against the "kak-slaney"/"yu-ye-wang" tables of
// github.com/tsadakane/sl3d. The sum lies in [0, 1]: skull 1, brain 0.2, ventricles 0.
constexpr Ellipsoid kSheppLogan[] = {
    //  a       b      c      x0     y0      z0      θ    ρ×10
    {0.6900, 0.920, 0.900, 0.00, 0.000, 0.000, 0, 10},
    {0.6624, 0.874, 0.880, 0.00, 0.000, 0.000, 0, -8},
    {0.4100, 0.160, 0.210, -0.22, 0.000, -0.250, 108, -2},
    {0.3100, 0.110, 0.220, 0.22, 0.000, -0.250, 72, -2},
    {0.2100, 0.250, 0.500, 0.00, 0.350, -0.250, 0, 2},
    {0.0460, 0.046, 0.046, 0.00, 0.100, -0.250, 0, 2},
    {0.0460, 0.023, 0.020, -0.08, -0.650, -0.250, 0, 1},
    {0.0460, 0.023, 0.020, 0.06, -0.650, -0.250, 90, 1},
    {0.0560, 0.040, 0.100, 0.06, -0.105, 0.625, 90, 2},
    {0.0560, 0.056, 0.100, 0.00, 0.100, 0.625, 0, -2},
};

std::array<int64_t, 3> readDims(ParamDict& v, int defaultSize)
{
    if (v.has("size") && v.has("dims"))
        throw v.error("dims", "give either volume.size or volume.dims, not both");
    std::array<int64_t, 3> dims{};
    if (v.has("dims")) {
        const auto d = v.getInts("dims", {}, 3);
        for (int a = 0; a < 3; ++a) dims[a] = d[a];
    } else {
        const int n = v.getInt("size", defaultSize);
        dims = {n, n, n};
    }
    const std::string key = v.has("dims") ? "dims" : "size";
    uint64_t voxels = 1;
    for (int a = 0; a < 3; ++a) {
        if (dims[a] < 1) throw v.error(key, "sizes must be at least 1");
        if (uint64_t(dims[a]) > kMaxVoxels / voxels)
            throw v.error(key, "more than " + std::to_string(kMaxVoxels) + " voxels");
        voxels *= uint64_t(dims[a]);
    }
    return dims;
}

}  // namespace

double marschnerLobbValue(double x, double y, double z)
{
    constexpr double kFm = 6.0, kAlpha = 0.25;
    const double pi = std::numbers::pi;
    const double r = std::sqrt(x * x + y * y);
    const double rhoR = std::cos(2.0 * pi * kFm * std::cos(pi * r / 2.0));
    return (1.0 - std::sin(pi * z / 2.0) + kAlpha * (1.0 + rhoR)) / (2.0 * (1.0 + kAlpha));
}

double sheppLoganValue(double x, double y, double z)
{
    // The rotations' sines and cosines, once (the phantom is evaluated ~10^8 times).
    static const auto kRotations = [] {
        std::array<std::array<double, 2>, std::size(kSheppLogan)> r{};
        for (size_t i = 0; i < r.size(); ++i) {
            const double t = kSheppLogan[i].thetaDeg * std::numbers::pi / 180.0;
            r[i] = {std::cos(t), std::sin(t)};
        }
        return r;
    }();
    int tenths = 0;
    for (size_t i = 0; i < std::size(kSheppLogan); ++i) {
        const Ellipsoid& e = kSheppLogan[i];
        const auto [c, s] = kRotations[i];
        const double dx = x - e.x0, dy = y - e.y0, dz = z - e.z0;
        // Rotate the point into the ellipsoid's frame.
        const double u = dx * c + dy * s;
        const double w = -dx * s + dy * c;
        if ((u * u) / (e.a * e.a) + (w * w) / (e.b * e.b) + (dz * dz) / (e.c * e.c) <= 1.0) tenths += e.rhoTenths;
    }
    return double(tenths) / 10.0;
}

float noiseValue(uint64_t seed, uint64_t index)
{
    // The top 24 bits of a hash of (seed, index): no std:: distribution, whose output
    // differs between standard libraries.
    return float(double(splitMix64(index ^ splitMix64(seed)) >> 40) * 0x1p-24);
}

RawGrid makeMarschnerLobb(const std::array<int64_t, 3>& dims)
{
    return fillGrid(dims, [](double x, double y, double z, size_t) { return marschnerLobbValue(x, y, z); });
}

RawGrid makeSheppLogan(const std::array<int64_t, 3>& dims, int antialias)
{
    // A scanner blurs over about a voxel (its point-spread function): voxels within a
    // voxel of an ellipsoid's surface get the tent-weighted mean over antialias³ points
    // spanning ±1 voxel. Without it the skull, only 1–3 voxels thick at 128³, renders
    // as terraces and moiré rings from the voxel grid rather than as a smooth shell.
    double h[3];
    for (int a = 0; a < 3; ++a) h[a] = dims[a] > 1 ? 2.0 / double(dims[a] - 1) : 0.0;
    return fillGrid(dims, [&](double x, double y, double z, size_t) {
        const double centre = sheppLoganValue(x, y, z);
        if (antialias <= 1) return centre;
        bool uniform = true;
        for (int c = 0; c < 27 && uniform; ++c)
            uniform = sheppLoganValue(x + (c % 3 - 1) * h[0], y + (c / 3 % 3 - 1) * h[1],
                                      z + (c / 9 - 1) * h[2]) == centre;
        if (uniform) return centre;
        double sum = 0, weights = 0;
        for (int k = 0; k < antialias; ++k)
            for (int j = 0; j < antialias; ++j)
                for (int i = 0; i < antialias; ++i) {
                    // Offsets in (-1, 1) voxels, tent weight (1 − |u|)(1 − |v|)(1 − |w|).
                    const double u = 2.0 * (i + 0.5) / antialias - 1.0, v = 2.0 * (j + 0.5) / antialias - 1.0,
                                 w = 2.0 * (k + 0.5) / antialias - 1.0;
                    const double weight = (1 - std::abs(u)) * (1 - std::abs(v)) * (1 - std::abs(w));
                    sum += weight * sheppLoganValue(x + u * h[0], y + v * h[1], z + w * h[2]);
                    weights += weight;
                }
        return sum / weights;
    });
}

RawGrid makeHeadPhantom(const std::array<int64_t, 3>& dims, const HeadPhantomOptions& o)
{
    const int64_t n = std::max({dims[0], dims[1], dims[2]});
    const double voxel = n > 1 ? 2.0 / double(n - 1) : 1.0;
    const double sigma = o.blur > 0 ? o.blur * voxel : std::max(voxel, 2.0 / 127.0);
    return fillGrid(dims, [&](double x, double y, double z, size_t idx) -> double {
        switch (o.output) {
        case HeadPhantomOutput::Labels: return headPhantomLabel(x, y, z);
        case HeadPhantomOutput::Mask: return o.structures.count(headPhantomLabel(x, y, z)) ? 1.0 : 0.0;
        case HeadPhantomOutput::Intensity: break;
        }
        const double v = headPhantomValue(x, y, z, sigma);
        return o.noise > 0 ? v + o.noise * headPhantomNoise(o.seed, idx) : v;
    });
}

RawGrid makeSphere(const std::array<int64_t, 3>& dims, double radius)
{
    return fillGrid(dims, [radius](double x, double y, double z, size_t) {
        return std::max(0.0, 1.0 - std::sqrt(x * x + y * y + z * z) / radius);
    });
}

RawGrid makeBox(const std::array<int64_t, 3>& dims, double halfSize)
{
    return fillGrid(dims, [halfSize](double x, double y, double z, size_t) {
        return std::abs(x) <= halfSize && std::abs(y) <= halfSize && std::abs(z) <= halfSize ? 1.0 : 0.0;
    });
}

RawGrid makeRamp(const std::array<int64_t, 3>& dims, int axis)
{
    return fillGrid(dims, [axis](double x, double y, double z, size_t) {
        const double c = axis == 0 ? x : (axis == 1 ? y : z);
        return (c + 1.0) / 2.0;
    });
}

RawGrid makeConstant(const std::array<int64_t, 3>& dims, double value)
{
    return fillGrid(dims, [value](double, double, double, size_t) { return value; });
}

RawGrid makeNoise(const std::array<int64_t, 3>& dims, uint64_t seed)
{
    return fillGrid(dims, [seed](double, double, double, size_t idx) { return noiseValue(seed, idx); });
}

std::vector<std::string> generatorNames()
{
    return {"head_phantom", "marschner_lobb", "shepp_logan", "sphere", "box", "ramp", "constant", "noise"};
}

RawGrid generateVolume(const std::string& name, ParamDict& v, std::string& description)
{
    const auto names = generatorNames();
    if (std::find(names.begin(), names.end(), name) == names.end()) {
        std::string msg = "\"" + name + "\" is not a built-in volume";
        const std::string near = nearestName(name, names);
        if (!near.empty()) msg += "; did you mean \"" + near + "\"?";
        throw v.error("generator", msg + " Expected one of " + joinNames(names));
    }
    const auto dims = readDims(v, name == "head_phantom" ? 256 : 64);
    std::string params;
    RawGrid g;
    if (name == "head_phantom") {
        HeadPhantomOptions o;
        o.blur = v.getDouble("blur", 0.0);
        if (!(o.blur >= 0 && o.blur <= 16)) throw v.error("blur", "must be in [0, 16] voxels (0: the default)");
        o.noise = v.getDouble("noise", 0.0);
        if (!(o.noise >= 0 && o.noise <= 10)) throw v.error("noise", "must be in [0, 10]");
        o.seed = uint64_t(int64_t(v.getInt("noise_seed", 1)));
        const std::string output = v.getChoice("output", "intensity", {"intensity", "labels", "mask"});
        o.output = output == "labels" ? HeadPhantomOutput::Labels
                   : output == "mask" ? HeadPhantomOutput::Mask : HeadPhantomOutput::Intensity;
        if (v.has("structures")) {
            if (o.output != HeadPhantomOutput::Mask) throw v.error("structures", "needs output: mask");
            o.structures.clear();
            const auto& labelNames = headLabelNames();
            for (const std::string& s : v.getStrings("structures", {})) {
                const auto it = std::find(labelNames.begin(), labelNames.end(), s);
                if (it == labelNames.end())
                    throw v.error("structures", "\"" + s + "\" is not a label; expected some of " + joinNames(labelNames));
                o.structures.insert(int(it - labelNames.begin()));
            }
            if (o.structures.empty()) throw v.error("structures", "name at least one label");
        }
        g = makeHeadPhantom(dims, o);
        params = " " + output + (o.noise > 0 ? " noise " + std::to_string(o.noise) + " noise_seed " + std::to_string(o.seed) : "");
    } else if (name == "marschner_lobb") {
        g = makeMarschnerLobb(dims);
    } else if (name == "shepp_logan") {
        const int antialias = v.getInt("antialias", 4);
        if (antialias < 1 || antialias > 16) throw v.error("antialias", "must be in [1, 16]");
        g = makeSheppLogan(dims, antialias);
    } else if (name == "sphere") {
        const double radius = v.getDouble("radius", 0.8);
        if (!(radius > 0)) throw v.error("radius", "must be > 0");
        g = makeSphere(dims, radius);
        params = " radius " + std::to_string(radius);
    } else if (name == "box") {
        const double halfSize = v.getDouble("half_size", 0.5);
        if (!(halfSize > 0)) throw v.error("half_size", "must be > 0");
        g = makeBox(dims, halfSize);
        params = " half_size " + std::to_string(halfSize);
    } else if (name == "ramp") {
        const std::string axis = v.getChoice("axis", "x", {"x", "y", "z"});
        g = makeRamp(dims, axis[0] - 'x');
        params = " axis " + axis;
    } else if (name == "constant") {
        const double value = v.getDouble("value", 1.0);
        g = makeConstant(dims, value);
        params = " value " + std::to_string(value);
    } else {
        const int seed = v.getInt("seed", 1);
        g = makeNoise(dims, uint64_t(int64_t(seed)));
        params = " seed " + std::to_string(seed);
    }
    description = "generator " + name + " " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) +
                  "x" + std::to_string(dims[2]) + params;
    return g;
}

}  // namespace ibatm
