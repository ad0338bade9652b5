// montage.png: the labelled panels (experiments/montage.h) of every variant, from the
// display images kept in memory (the PNGs' pixels) or read from the files.
#include "experiments/run/report.h"

#include "core/image_io.h"
#include "experiments/montage.h"

#include <algorithm>
#include <filesystem>

namespace ibatm {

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
            panels[r * xs.size() + c].image = panelImage(i);
        }
    } else {
        for (size_t k = 0; k < shown.size(); ++k) {
            const size_t i = shown[k];
            panels.push_back(
                {panelImage(i), spec.montage.letters ? panelLetter(int(k)) : "", renders[i].variant->caption});
        }
    }
    if (panels.empty()) return;
    std::string warning;
    const Image montage = renderMontage(panels, mo, &warning);
    writeImageAtomic(montage, (std::filesystem::path(ctx.summary.outDir) / "montage.png").string());
    ctx.html.push_back({"Montage", "<img class=\"wide\" src=\"montage.png\">\n", 0});
    if (!warning.empty()) ctx.summary.notes.push_back(warning);
}

}  // namespace ibatm
