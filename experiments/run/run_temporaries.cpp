#include "experiments/run/run_temporaries.h"

#include <filesystem>
#include <vector>

namespace ibatm {

namespace fs = std::filesystem;

void removeStaleTemporaries(const std::string& dir)
{
    std::error_code ec;
    std::vector<fs::path> stale;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
        const std::string n = it->path().filename().string();
        if (it->is_regular_file() && n.size() > 1 && n[0] == '.' && n.find(".tmp.") != std::string::npos)
            stale.push_back(it->path());
    }
    for (const auto& p : stale) fs::remove(p, ec);
}

}  // namespace ibatm
