#include "experiments/explorer/save_folder.h"

#include "core/errors.h"
#include "experiments/stats_file.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace ibatm {

namespace fs = std::filesystem;

SaveFolder::SaveFolder(std::string dir) : mDir(std::move(dir))
{
    std::error_code ec;
    fs::create_directories(mDir, ec);
    if (ec || !fs::is_directory(mDir)) throw IoError(mDir, "cannot create the save folder");
}

std::string SaveFolder::sanitise(const std::string& name)
{
    std::string out;
    for (const char c : name) {
        if (out.size() >= 64) break;
        const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                           c == '-' || c == '_';
        if (plain || (c == '.' && !out.empty() && out.back() != '.')) out += c;
        else if (!out.empty() && out.back() != '_') out += '_';
    }
    while (!out.empty() && (out.back() == '.' || out.back() == '_')) out.pop_back();
    if (out.empty()) throw UsageError("a name needs at least one letter or digit, got \"" + name.substr(0, 64) + "\"");
    return out;
}

std::string SaveFolder::path(const std::string& name, const std::string& extension) const
{
    return (fs::path(mDir) / (sanitise(name) + extension)).string();
}

std::string SaveFolder::saveConfig(const std::string& name, const std::string& yaml) const
{
    const std::string p = path(name, ".yaml");
    writeTextAtomic(p, yaml);
    return fs::path(p).filename().string();
}

std::string SaveFolder::addVariant(const std::string& experiment, const std::string& variant,
                                   const std::string& baseYaml, const std::string& setYaml) const
{
    const std::string p = path(experiment, ".yaml");
    const std::string v = sanitise(variant);
    YAML::Node doc;
    std::error_code ec;
    if (fs::exists(p, ec)) {
        try {
            doc = YAML::LoadFile(p);
        } catch (const YAML::Exception& e) {
            throw IoError(p, "the experiment file is not valid YAML: " + e.msg);
        }
        if (!doc.IsMap() || !doc["variants"].IsMap())
            throw IoError(p, "not an experiment file the explorer wrote (no variants map)");
    } else {
        doc = YAML::Node(YAML::NodeType::Map);
        doc["experiment"] = sanitise(experiment);
        doc["base"] = YAML::Load(baseYaml);
        doc["base"].remove("output");
        doc["variants"] = YAML::Node(YAML::NodeType::Map);
    }
    if (doc["variants"][v]) throw UsageError("variant \"" + v + "\" is already in " + fs::path(p).filename().string());
    YAML::Node entry(YAML::NodeType::Map);
    entry["caption"] = variant.substr(0, 64);
    entry["set"] = YAML::Load(setYaml);
    doc["variants"][v] = entry;
    YAML::Emitter e;
    e << doc;
    writeTextAtomic(p, "# Written by ibatm explore; `ibatm run` renders its variants.\n" + std::string(e.c_str()) + "\n");
    return fs::path(p).filename().string();
}

}  // namespace ibatm
