#include "experiments/stats_file.h"

#include "core/errors.h"
#include "experiments/json_writer.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace ibatm {

namespace fs = std::filesystem;

std::vector<StatsField> statsFields(const RenderStats& s, double loadMs)
{
    return {{"render_ms", s.renderMs},
            {"load_ms", loadMs},
            {"gradient_ms", s.gradientMs},
            {"skip_grid_ms", s.skipGridMs},
            {"bind_ms", s.bindMs},
            {"threads", int64_t(s.threads)},
            {"width", int64_t(s.width)},
            {"height", int64_t(s.height)},
            {"rays", s.rays},
            {"samples_nominal", s.samplesNominal},
            {"samples_evaluated", s.samplesEvaluated},
            {"gradient_layout", s.gradientLayout},
            {"volume_bytes", int64_t(s.volumeBytes)}};
}

std::string statsJson(const RenderStats& s, double loadMs)
{
    JsonWriter j;
    j.beginObject();
    for (const auto& f : statsFields(s, loadMs)) std::visit([&](const auto& v) { j.field(f.key, v); }, f.value);
    j.endObject();
    return j.str() + "\n";
}

void checkStatsWritable(const std::string& path)
{
    const fs::path p(path);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw IoError(path, "the folder " + dir.string() + " does not exist");
    if (fs::is_directory(p, ec)) throw IoError(path, "is a folder");
    if (::access(dir.c_str(), W_OK) != 0) throw IoError(path, "the folder " + dir.string() + " is not writable");
}

void writeTextAtomic(const std::string& path, const std::string& text)
{
    const fs::path p(path);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    const fs::path tmp = dir / ("." + p.filename().string() + ".tmp." + std::to_string(::getpid()));
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << text;
        out.flush();
        if (!out) {
            std::error_code ec;
            fs::remove(tmp, ec);
            throw IoError(path, "cannot write (disk full or not writable)");
        }
    }
    std::error_code ec;
    fs::rename(tmp, p, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw IoError(path, "cannot rename the temporary file into place");
    }
}

}  // namespace ibatm
