// Sequences (turntables): the renders of each variant as frames over one key, their
// videos and previews, and the flicker metrics added to the records for metrics.csv
// (experiments/claims/sequence_report.h).
#include "experiments/run/report.h"

#include <cmath>
#include <filesystem>

namespace ibatm {

void writeSequencesReport(ReportContext& ctx)
{
    const ExperimentSpec& spec = ctx.plan.spec;
    if (!spec.sequence.enabled) return;
    auto& records = ctx.run.records;
    SequenceReport sequences;
    try {
        std::vector<SequenceFrame> frames;
        for (size_t i = 0; i < ctx.plan.renders.size(); ++i) {
            const PlannedRender& p = ctx.plan.renders[i];
            if (!records[i].valid || p.variant->isReference) continue;
            auto others = p.params;
            if (others.erase(spec.sequence.key) == 0) continue;
            frames.push_back({i, p.variant->group, sequencePosition(p.params.at(spec.sequence.key), p.name()),
                              std::move(others), (std::filesystem::path(p.dir) / "out.png").string()});
        }
        sequences = writeSequenceReport(spec.sequence, frames, ctx.summary.outDir);
        for (const auto& [i, m] : sequences.metrics) records[i].metrics.insert(m.begin(), m.end());
        ctx.summary.failures.insert(ctx.summary.failures.end(), sequences.failures.begin(), sequences.failures.end());
    } catch (const std::exception& e) {
        ctx.summary.failures.push_back(std::string("sequence: ") + e.what());
    }
    if (sequences.sequences.empty()) return;
    const auto html = htmlEscape;
    std::string body;
    for (const auto& s : sequences.sideBySide)
        body += "<figure><img class=\"wide\" src=\"" + html(s.preview) + "\"><figcaption>every variant" +
                html(s.condition.empty() ? "" : ", " + s.condition) + ": <a href=\"" + html(s.video) +
                "\">video</a></figcaption></figure>\n";
    for (const auto& s : sequences.sequences)
        body += "<figure style=\"display:inline-block\"><img src=\"" + html(s.preview) + "\"><figcaption>" +
                html(s.name) + ": <a href=\"" + html(s.video) + "\">video</a>, mean flicker " +
                (std::isfinite(s.meanFlicker) ? formatNumber("%.3f", s.meanFlicker) : "n/a") + "</figcaption></figure>\n";
    ctx.html.push_back({"Sequences", body, 1});
}

}  // namespace ibatm
