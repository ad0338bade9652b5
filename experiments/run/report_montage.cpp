// montage.png: the labelled panels (experiments/montage.h) of every variant, from the
// display images kept in memory (the PNGs' pixels) or read from the files, and the
// panels the writers scaled. Not drawn again when its inputs (every panel's pixels and
// text, the options, the executable and OpenImageIO's version) hash as those of the
// montage.png already there (.montage.inputs, written after it).
#include "experiments/run/report.h"

#include "core/checksum.h"
#include "core/image_io.h"
#include "experiments/montage.h"
#include "experiments/stats_file.h"

#include <OpenImageIO/oiioversion.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ibatm {

namespace {

std::string montageInputs(const std::vector<MontagePanel>& panels, const MontageOptions& mo)
{
    std::string text = "executable " + executableChecksum() + "\nopenimageio " OIIO_VERSION_STRING "\n";
    const auto line = [&](const std::string& s) { text += std::to_string(s.size()) + ":" + s + "\n"; };
    for (const std::string& s : {mo.title, mo.note, mo.xLabel, mo.yLabel}) line(s);
    text += std::to_string(mo.columns) + " " + std::to_string(mo.panelWidth) + "\n";
    for (const auto* headers : {&mo.columnHeaders, &mo.rowHeaders}) {
        text += std::to_string(headers->size()) + " headers\n";
        for (const auto& h : *headers) line(h);
    }
    for (const MontagePanel& p : panels) {
        line(p.letter);
        line(p.caption);
        const Image& im = p.image;
        text += std::to_string(im.width) + "x" + std::to_string(im.height) + "x" + std::to_string(im.channels) + " " +
                fnv1a64(std::string(reinterpret_cast<const char*>(im.pixels.data()), im.pixels.size() * sizeof(float))) +
                "\n";
    }
    return fnv1a64(text);
}

std::string fileText(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace

std::string montageInputsFile(const std::string& outDir)
{
    return (std::filesystem::path(outDir) / ".montage.inputs").string();
}

void writeMontageReport(ReportContext& ctx)
{
    const ExperimentSpec& spec = ctx.plan.spec;
    const auto& renders = ctx.plan.renders;
    if (!spec.montage.enabled) return;
    MontageOptions mo;
    mo.title = spec.montage.title;
    for (const auto& n : ctx.notes) mo.note += (mo.note.empty() ? "Note: " : "; ") + n;
    mo.columns = spec.montage.columns;
    mo.panelWidth = spec.montage.panelWidth;
    std::vector<MontagePanel> panels;
    std::vector<size_t> shown;
    for (size_t i = 0; i < renders.size(); ++i)
        if (!renders[i].variant->isReference) shown.push_back(i);
    const auto panelImage = [&](size_t i) {
        if (!ctx.run.records[i].valid) return Image();
        const auto images = ctx.images.get(i);
        return images ? images->display : Image();
    };
    const auto panel = [&](size_t i) {
        MontagePanel m;
        m.image = panelImage(i);
        if (m.image.width > 0) m.thumbnail = ctx.images.thumbnail(i);
        return m;
    };
    const auto param = [](const PlannedRender& p, const std::string& key) {
        return p.params.count(key) ? p.params.at(key) : std::string();
    };
    if (!spec.montage.gridX.empty()) {
        // Columns and rows by value, in the order the values first appear; rows run
        // bottom to top so the grid reads like the heatmaps (origin lower left).
        std::vector<std::string> xs, ys;
        for (size_t i : shown) {
            const std::string x = param(renders[i], spec.montage.gridX), y = param(renders[i], spec.montage.gridY);
            if (std::find(xs.begin(), xs.end(), x) == xs.end()) xs.push_back(x);
            if (std::find(ys.begin(), ys.end(), y) == ys.end()) ys.push_back(y);
        }
        std::reverse(ys.begin(), ys.end());
        mo.columnHeaders = xs;
        mo.rowHeaders = ys;
        mo.xLabel = spec.montage.gridX;
        mo.yLabel = spec.montage.gridY;
        panels.resize(xs.size() * ys.size());
        for (size_t i : shown) {
            const auto c = size_t(std::find(xs.begin(), xs.end(), param(renders[i], spec.montage.gridX)) - xs.begin());
            const auto r = size_t(std::find(ys.begin(), ys.end(), param(renders[i], spec.montage.gridY)) - ys.begin());
            panels[r * xs.size() + c] = panel(i);
        }
    } else {
        for (size_t k = 0; k < shown.size(); ++k) {
            const size_t i = shown[k];
            MontagePanel m = panel(i);
            m.letter = spec.montage.letters ? panelLetter(int(k)) : "";
            m.caption = renders[i].variant->caption;
            panels.push_back(std::move(m));
        }
    }
    if (panels.empty()) return;
    namespace fs = std::filesystem;
    const fs::path png = fs::path(ctx.summary.outDir) / "montage.png", stamp = montageInputsFile(ctx.summary.outDir);
    const std::string inputs = montageInputs(panels, mo);
    std::error_code ec;
    ctx.html.push_back({"Montage", "<img class=\"wide\" src=\"montage.png\">\n", 0});
    if (fs::exists(png, ec) && fileText(stamp) == inputs + "\n") return;  // the same montage
    fs::remove(stamp, ec);  // no stamp may name a montage.png being replaced
    std::string warning;
    const Image montage = renderMontage(panels, mo, &warning);
    writeImageAtomic(montage, png.string());
    if (!warning.empty()) ctx.summary.notes.push_back(warning);
    else writeTextAtomic(stamp.string(), inputs + "\n");  // a montage without its text is drawn again
}

}  // namespace ibatm
