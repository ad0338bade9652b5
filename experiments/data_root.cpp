#include "experiments/data_root.h"

#include "core/errors.h"

#include <cstdlib>
#include <filesystem>

namespace ibatm {

namespace fs = std::filesystem;

std::string findRepositoryRoot(const std::string& start)
{
    std::error_code ec;
    // Normalised, so that "." does not become a last component ("/repo/." would make
    // the default data root /repo/shared/data instead of /shared/data beside /repo).
    fs::path p = fs::absolute(start.empty() ? fs::path(".") : fs::path(start), ec).lexically_normal();
    if (ec) return "";
    if (p.has_parent_path() && p.filename().empty()) p = p.parent_path();  // a trailing "/"
    if (!fs::is_directory(p, ec)) p = p.parent_path();
    for (; !p.empty(); p = p.parent_path()) {
        if (fs::exists(p / ".git", ec)) return p.string();
        if (p == p.root_path()) break;
    }
    return "";
}

DataRoot findDataRoot(const std::string& cliValue, const std::string& experimentFile)
{
    DataRoot root;
    std::error_code ec;
    if (!cliValue.empty()) {
        root.dir = fs::absolute(cliValue, ec).lexically_normal().string();
        root.source = "--data-root";
    } else if (const char* env = std::getenv("IBATM_DATA"); env && *env) {
        root.dir = fs::absolute(env, ec).lexically_normal().string();
        root.source = "IBATM_DATA";
    } else {
        std::string repo = findRepositoryRoot(fs::path(experimentFile).parent_path().string());
        if (repo.empty()) repo = findRepositoryRoot(".");
        root.source = "default (../shared/data)";
        if (!repo.empty()) root.dir = (fs::path(repo).parent_path() / "shared" / "data").lexically_normal().string();
    }
    root.exists = !root.dir.empty() && fs::is_directory(root.dir, ec);
    return root;
}

bool isDataPath(const std::string& path) { return path.rfind(kDataPrefix, 0) == 0; }

std::string resolveDataPath(const DataRoot& root, const std::string& path)
{
    return (fs::path(root.dir) / path.substr(std::string(kDataPrefix).size())).lexically_normal().string();
}

void resolveDataVolumePath(YAML::Node& root, const ConfigOrigin& origin, const std::string& cliValue,
                           const std::string& configFile, const std::string& rootOption)
{
    YAML::Node vol = root["volume"];
    if (!vol.IsMap() || !vol["path"].IsScalar() || !isDataPath(vol["path"].Scalar())) return;
    const DataRoot dataRoot = findDataRoot(cliValue, configFile);
    const std::string given = vol["path"].Scalar();
    const std::string file = resolveDataPath(dataRoot, given);
    std::error_code ec;
    if (!dataRoot.exists || !fs::is_regular_file(file, ec)) {
        const YAML::Mark m = vol["path"].Mark();
        SourceLocation where{origin.file, m.line >= 0 ? m.line + 1 : 0, m.column >= 0 ? m.column + 1 : 0};
        if (origin.overridden.count("volume.path")) where = {"--set", 0, 0};
        throw ConfigError(where, "volume.path",
                          "\"" + given + "\": no such file under the data root " +
                              (dataRoot.dir.empty() ? std::string("<none>") : dataRoot.dir) + " (" +
                              dataRoot.source + "); give " + rootOption + " or set IBATM_DATA");
    }
    vol["path"] = file;
}

}  // namespace ibatm
