/// @file volume_loader.cpp
/// @brief Volume accessors and loadVolume(): the `volume` map of a config to a field.
#include "core/checksum.h"
#include "core/errors.h"
#include "core/generators.h"
#include "core/macro_grid.h"
#include "core/memory_limit.h"
#include "core/nrrd_reader.h"
#include "core/param_dict.h"
#include "core/raw_reader.h"
#include "core/vdb_reader.h"
#include "core/volume.h"

#include <algorithm>
#include <cmath>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace ibatm {

const VolumeGeometry& Volume::geometry() const
{
    if (dense) return dense->geometry();
    if (!vdb) throw ValueError("Volume: no field loaded");
    return vdb->geometry();
}

const VolumeStats& Volume::stats() const
{
    if (dense) return dense->stats();
    if (!vdb) throw ValueError("Volume: no field loaded");
    return vdb->stats();
}

void Volume::computeGradients(NativeVoxels after)
{
    if (dense) dense->computeGradients(after);
    if (vdb) vdb->computeGradients();
}

bool Volume::hasGradients() const
{
    return dense ? dense->hasGradients() : vdb->hasGradients();
}

void Volume::buildMacroGrid()
{
    if (macro && (mMacroHasGradients || !hasGradients())) return;
    macro = dense ? std::make_shared<const MacroGrid>(*dense) : vdb->macroGrid();
    mMacroHasGradients = hasGradients();
}

std::optional<uint64_t> parseMemorySize(const std::string& text, uint64_t physical)
{
    size_t used = 0;
    double x = 0;
    try {
        x = std::stod(text, &used);
    } catch (const std::exception&) {
        return std::nullopt;
    }
    std::string unit = text.substr(used);
    unit.erase(0, unit.find_first_not_of(' '));
    double scale = 0;
    if (unit.empty() || unit == "B") scale = 1;
    else if (unit == "%") scale = double(physical) / 100.0;
    else {
        static const std::pair<const char*, int> kUnits[] = {{"KiB", 10}, {"MiB", 20}, {"GiB", 30}, {"TiB", 40},
                                                             {"K", 10},   {"M", 20},   {"G", 30},   {"T", 40}};
        for (const auto& [name, shift] : kUnits)
            if (unit == name) scale = std::ldexp(1.0, shift);
    }
    const double bytes = x * scale;
    if (!(scale > 0) || !(bytes >= 1) || !(bytes < 1.8e19)) return std::nullopt;
    return uint64_t(bytes);
}

namespace {

namespace fs = std::filesystem;

/// An optional list of 3 numbers; `positive` also requires each > 0.
std::optional<std::array<double, 3>> readTriple(ParamDict& v, const std::string& key, bool positive)
{
    if (!v.has(key)) return std::nullopt;
    const auto d = v.getDoubles(key, {}, 3);
    if (positive && !(d[0] > 0 && d[1] > 0 && d[2] > 0))
        throw v.error(key, "expected 3 positive numbers");
    return std::array<double, 3>{d[0], d[1], d[2]};
}

void recordTriple(ParamDict& v, const std::string& key, const std::array<double, 3>& value)
{
    YAML::Node r(YAML::NodeType::Sequence);
    for (double x : value) r.push_back(x);
    r.SetStyle(YAML::EmitterStyle::Flow);
    v.resolved()[key] = r;
}

enum class Format { Raw, Nrrd, Vdb, Generator };

const char* formatName(Format f)
{
    switch (f) {
    case Format::Raw: return "a raw file";
    case Format::Nrrd: return "a NRRD file";
    case Format::Vdb: return "a .vdb file";
    case Format::Generator: return "a built-in generator";
    }
    return "";
}

/// Keys that only some formats take: present elsewhere they are an error, not ignored.
void rejectForeignKeys(ParamDict& v, Format format, const std::string& generator)
{
    struct Rule {
        const char* key;
        bool raw, nrrd, vdb, gen;
        const char* only;
    };
    static const Rule kRules[] = {
        {"dims", true, false, false, true, "raw files and generators only"},
        {"type", true, false, false, false, "raw files only"},
        {"endian", true, false, false, false, "raw files only"},
        {"header_bytes", true, false, false, false, "raw files only"},
        {"grid", false, false, true, false, ".vdb files only"},
        {"size", false, false, false, true, "generators only"},
        {"gradients", true, true, false, true, "dense volumes only (raw, NRRD, generators)"},
        {"memory_budget", true, true, false, true, "dense volumes only (raw, NRRD, generators)"},
    };
    for (const auto& r : kRules) {
        const bool ok = format == Format::Raw ? r.raw
                        : format == Format::Nrrd ? r.nrrd
                        : format == Format::Vdb ? r.vdb
                                                : r.gen;
        if (!ok && v.has(r.key))
            throw v.error(r.key, std::string("applies to ") + r.only + "; this volume is " + formatName(format));
    }
    // Each generator parameter belongs to one generator.
    static const std::pair<const char*, const char*> kGeneratorKeys[] = {
        {"radius", "sphere"}, {"half_size", "box"}, {"axis", "ramp"}, {"value", "constant"}, {"seed", "noise"},
        {"antialias", "shepp_logan"}};
    for (const auto& [key, owner] : kGeneratorKeys) {
        if (v.has(key) && generator != owner)
            throw v.error(key, std::string("applies to the ") + owner + " generator only; this volume is " +
                                   (format == Format::Generator ? "the " + generator + " generator"
                                                                : std::string(formatName(format))));
    }
}

std::string lowercase(std::string s)
{
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

/// `volume.gradients` and `volume.memory_budget`: how a dense volume's gradients are laid out.
GradientPolicy readGradientPolicy(ParamDict& v)
{
    GradientPolicy p;
    const std::string layout = v.getChoice("gradients", "auto", {"auto", "packed", "stencil"});
    p.choice = layout == "packed"    ? GradientPolicy::Choice::Packed
               : layout == "stencil" ? GradientPolicy::Choice::Stencil
                                     : GradientPolicy::Choice::Auto;
    if (v.has("memory_budget")) {
        const std::string text = v.getString("memory_budget", "");
        const auto bytes = parseMemorySize(text, memoryLimitBytes());
        if (!bytes)
            throw v.error("memory_budget", "\"" + text +
                                               "\" is not a memory size: expected bytes, or a positive number with "
                                               "KiB, MiB, GiB or TiB, or a percentage of the memory this process may use (\"40%\")");
        p.budgetBytes = *bytes;
    }
    return p;
}

/// "6.4e+10" for messages.
std::string voxelCountText(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

/// Refuses a generator's size whose voxels cannot fit in memory, before generating
/// them: the float voxels and the sampler's copy, at least 8 bytes each. Only what the
/// key says is read here (the generator reads and records it).
void requireGeneratedFits(ParamDict& v)
{
    const std::string key = v.has("dims") ? "dims" : v.has("size") ? "size" : "";
    if (key.empty()) return;
    const YAML::Node n = v.node()[key];
    double voxels = 1;
    try {
        if (n.IsSequence())
            for (const auto& d : n) voxels *= d.as<double>();
        else
            voxels = std::pow(n.as<double>(), 3);
    } catch (const YAML::Exception&) {
        return;  // not numbers: the generator names the key
    }
    constexpr double kBytesPerVoxel = 8;
    const double limit = double(memoryLimitBytes());
    if (voxels * kBytesPerVoxel > limit)
        throw v.error(key, voxelCountText(voxels) + " voxels need at least " + formatBytes(voxels * kBytesPerVoxel) +
                               ", more than the " + formatBytes(limit) + " this process may use");
}

}  // namespace

Volume loadVolume(ParamDict& v, const std::string& baseDir, SourceChecksum digest)
{
    // --- which source --------------------------------------------------------------
    const bool hasPath = v.has("path"), hasGenerator = v.has("generator");
    if (hasPath && hasGenerator) throw v.error("generator", "give either volume.path or volume.generator, not both");
    if (!hasPath && !hasGenerator)
        throw v.error("path", "is required (a .raw, .nrrd/.nhdr or .vdb file), or volume.generator for a built-in volume");

    Format format = Format::Generator;
    std::string generator, path;
    if (hasGenerator) {
        generator = v.requireString("generator");
    } else {
        const std::string given = v.requireString("path");
        const fs::path p(given);
        path = (p.is_absolute() || baseDir.empty() ? p : fs::path(baseDir) / p).lexically_normal().string();
        const std::string ext = lowercase(p.extension().string());
        if (ext == ".raw" || ext == ".bin" || ext == ".dat") format = Format::Raw;
        else if (ext == ".nrrd" || ext == ".nhdr") format = Format::Nrrd;
        else if (ext == ".vdb") format = Format::Vdb;
        else
            throw v.error("path", "\"" + given + "\": unknown file extension \"" + ext +
                                      "\"; expected .raw, .bin, .dat (raw), .nrrd, .nhdr (NRRD) or .vdb (OpenVDB)");
    }
    rejectForeignKeys(v, format, generator);

    // --- keys common to every format -------------------------------------------------
    const auto spacing = readTriple(v, "spacing", true);
    const auto origin = readTriple(v, "origin", false);
    std::optional<std::array<double, 2>> window;
    if (v.has("window")) {
        const auto w = v.getDoubles("window", {}, 2);
        if (!(w[0] < w[1])) throw v.error("window", "expected [lo, hi] with lo < hi");
        window = std::array<double, 2>{w[0], w[1]};
    }

    Volume vol;
    if (format == Format::Vdb) {
        const std::string gridName = v.has("grid") ? v.getString("grid", "") : std::string();
        vol.vdb = readVdb(path, gridName, window);
        if (!v.has("grid")) v.resolved()["grid"] = vol.vdb->gridName();
        const VolumeGeometry& g = vol.vdb->geometry();
        vol.vdb->setWorld(spacing.value_or(g.spacing), origin.value_or(g.origin));
        vol.vdb->setSource(path + " grid " + vol.vdb->gridName(),
                           digest == SourceChecksum::Compute ? checksumFiles({path}) : std::string());
    } else {
        RawGrid grid;
        std::string source = path, checksum;
        std::vector<std::string> files{path};
        if (format == Format::Generator) {
            requireGeneratedFits(v);
            grid = generateVolume(generator, v, source);
            files.clear();
        } else if (format == Format::Raw) {
            RawLayout layout;
            if (!v.has("dims")) throw v.error("dims", "is required for a raw file: [x, y, z] voxels");
            if (!v.has("type")) throw v.error("type", "is required for a raw file: one of " + joinNames(voxelTypeNames()));
            const auto dims = v.getInts("dims", {}, 3);
            for (int a = 0; a < 3; ++a) {
                if (dims[a] < 1) throw v.error("dims", "each dim must be at least 1");
                layout.dims[a] = dims[a];
            }
            parseVoxelType(v.getChoice("type", "", voxelTypeNames()), layout.type);
            layout.bigEndian = v.getChoice("endian", "little", {"little", "big"}) == "big";
            const int header = v.getInt("header_bytes", 0);
            if (header < 0) throw v.error("header_bytes", "must be >= 0");
            layout.headerBytes = uint64_t(header);
            // Read, not mapped: a file's page-cache pages are 4 KiB, and sampling them
            // rendered 2.5× slower than owned huge pages (results/bench/memory.md).
            grid = readRawFile(path, layout, FileAccess::Read);
            // Bytes in the file's order are the file's tail: digest them where they lie.
            if (digest == SourceChecksum::Compute && isHostOrder(voxelTypeSize(layout.type), layout.bigEndian))
                checksum = checksumFileWithTail(path, grid.data.data(), grid.data.size());
        } else {
            NrrdVolume nrrd = readNrrd(path, FileAccess::Read);
            grid = std::move(nrrd.grid);
            files = nrrd.files;
            if (!nrrd.note.empty()) source += " (" + nrrd.note + ")";
        }
        if (spacing) grid.spacing = *spacing;
        if (origin) grid.origin = *origin;
        vol.dense = std::make_shared<DenseField>(std::make_shared<const RawGrid>(std::move(grid)), window);
        vol.dense->setGradientPolicy(readGradientPolicy(v));
        if (digest == SourceChecksum::Compute && checksum.empty() && !files.empty()) checksum = checksumFiles(files);
        vol.dense->setSource(source, checksum);
    }

    // Record what the file decided, so config.resolved.yaml states the geometry in use.
    if (!spacing) recordTriple(v, "spacing", vol.geometry().spacing);
    if (!origin) recordTriple(v, "origin", vol.geometry().origin);
    return vol;
}

}  // namespace ibatm
