#include "config_source.h"

#include "core/measure_plugin.h"
#include "experiments/data_root.h"
#include "measures/register_builtin.h"
#include "yaml_convert.h"

#include <filesystem>

namespace py = pybind11;
namespace fs = std::filesystem;

namespace ibatm::python {

MeasureRegistry& moduleRegistry()
{
    // Never destroyed: its Python measures' factories must outlive the interpreter's exit.
    // A bad IBATM_PLUGIN_PATH throws here, and again on the next use, as every command
    // of the command line does.
    static MeasureRegistry* registry = new MeasureRegistry(measureRegistryWithPlugins());
    return *registry;
}

std::vector<std::string> loadPlugin(const std::string& path) { return loadMeasurePlugin(path, moduleRegistry()); }

ConfigSource readConfig(ConfigKind kind, py::handle source,
                        const std::vector<std::pair<std::string, py::object>>& overrides,
                        const std::string& dataRoot)
{
    ConfigSource c;
    c.origin = std::make_shared<ConfigOrigin>();
    c.dataRoot = dataRoot;
    if (kind == ConfigKind::Path) {
        const std::string path = source.cast<std::string>();
        c.root = loadYamlFile(path);
        c.origin->file = path;
        const std::string base = fs::path(path).parent_path().string();
        c.baseDir = base.empty() ? "." : base;
    } else if (kind == ConfigKind::Text) {
        c.origin->file = "<string>";
        try {
            c.root = YAML::Load(source.cast<std::string>());
        } catch (const YAML::ParserException& e) {
            throw ConfigError({"<string>", e.mark.line + 1, e.mark.column + 1}, "", "YAML syntax error: " + e.msg);
        }
        if (c.root.IsNull()) c.root = YAML::Node(YAML::NodeType::Map);
        if (!c.root.IsMap()) throw ConfigError({"<string>", 1, 1}, "", "a config must be a map of sections");
    } else {
        c.origin->file = "<dict>";
        c.root = toYaml(source, "");
    }
    for (const auto& [key, value] : overrides) setOverride(c, key, value);
    return c;
}

void setOverride(ConfigSource& config, const std::string& key, py::handle value)
{
    applyOverride(config.root, key + "=" + toYamlText(value, key), *config.origin);
}

RenderSettings parseSettings(const ConfigSource& config, YAML::Node* resolved)
{
    ParamDict dict(config.root, config.origin);  // reads only: the marks (lines) stay
    // `plugins:` as `ibatm render` loads them: relative to the config file's folder.
    for (const auto& p : dict.getStrings("plugins", {}))
        loadPlugin(fs::path(p).is_absolute() ? p : (fs::path(config.baseDir) / p).string());
    RenderSettings settings = parseRenderSettings(dict, moduleRegistry());
    parseOutputSettings(dict);  // checked as the command line checks it; nothing is written
    dict.markRead("volume");
    dict.checkUnused({"volume"});
    if (resolved) *resolved = dict.resolved();
    return settings;
}

Volume loadConfigVolume(ConfigSource& c)
{
    resolveDataVolumePath(c.root, *c.origin, c.dataRoot, c.origin->file.front() == '<' ? "." : c.origin->file,
                          "data_root=DIR");
    ParamDict dict(c.root, c.origin);
    if (!dict.has("volume")) throw dict.error("volume", "is required (a path or a generator)");
    ParamDict& vol = dict.child("volume");
    Volume v = loadVolume(vol, c.baseDir);
    vol.checkUnused();
    return v;
}

}  // namespace ibatm::python
