// metrics.csv: one row per render with a current record, in experiment order,
// regenerated whole from the records so it never has a duplicate or half-written row.
#include "experiments/run/report.h"

#include "experiments/stats_file.h"

#include <filesystem>

namespace ibatm {

namespace {

std::string csvField(const std::string& s)
{
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

std::string csvNumber(double v, const char* fmt = "%.9g")
{
    if (std::isnan(v)) return "";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    return formatNumber(fmt, v);
}

std::string joinCsv(const std::vector<std::string>& fields)
{
    std::string line;
    for (size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + csvField(fields[i]);
    return line + "\n";
}

}  // namespace

std::vector<std::string> csvHeader(const ExperimentSpec& spec)
{
    std::vector<std::string> h = {"name", "role", "group", "block"};
    h.insert(h.end(), spec.paramKeys.begin(), spec.paramKeys.end());
    for (const char* k : {"config_hash", "render_ms", "batch", "batch_size", "batch_ms", "samples", "samples_nominal",
                          "width", "height", "reference"})
        h.push_back(k);
    h.insert(h.end(), spec.metrics.begin(), spec.metrics.end());
    h.push_back("note");
    return h;
}

std::vector<std::string> csvRow(const ExperimentSpec& spec, const PlannedRender& p, const Record& r)
{
    const VariantSpec& v = *p.variant;
    std::vector<std::string> row = {v.name, v.isReference ? "reference" : "variant", v.group, v.block};
    for (const auto& k : spec.paramKeys) row.push_back(p.params.count(k) ? p.params.at(k) : "");
    row.insert(row.end(), {r.hash, csvNumber(r.renderMs, "%.3f"), r.batch > 0 ? std::to_string(r.batch) : "",
                           r.batchSize > 0 ? std::to_string(r.batchSize) : "", csvNumber(r.batchMs, "%.3f"),
                           std::to_string(r.samples), std::to_string(r.samplesNominal), std::to_string(r.width),
                           std::to_string(r.height), v.reference});
    for (const auto& m : spec.metrics) row.push_back(r.metrics.count(m) ? csvNumber(r.metrics.at(m)) : "");
    row.push_back(r.note);
    return row;
}

void writeMetricsCsv(ReportContext& ctx)
{
    const ExperimentSpec& spec = ctx.plan.spec;
    const std::vector<std::string> header = csvHeader(spec);
    std::vector<size_t> timeColumns;  // what changes from run to run with the same configs
    for (size_t k = 0; k < header.size(); ++k)
        if (header[k] == "render_ms" || header[k] == "batch_ms") timeColumns.push_back(k);
    std::string csv = joinCsv(header), stable = csv;
    for (size_t i = 0; i < ctx.plan.renders.size(); ++i) {
        if (!ctx.run.records[i].valid) continue;
        std::vector<std::string> row = csvRow(spec, ctx.plan.renders[i], ctx.run.records[i]);
        csv += joinCsv(row);
        for (size_t k : timeColumns) row[k].clear();
        stable += joinCsv(row);
    }
    ctx.csvPath = (std::filesystem::path(ctx.summary.outDir) / "metrics.csv").string();
    writeTextAtomic(ctx.csvPath, csv);
    ctx.csvText = std::move(csv);
    ctx.csvStable = std::move(stable);
}

}  // namespace ibatm
