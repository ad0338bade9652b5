#include "experiments/data_root.h"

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

}  // namespace ibatm
