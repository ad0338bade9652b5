#include "experiments/run/run_record.h"

#include "experiments/json_writer.h"
#include "experiments/stats_file.h"

#include <yaml-cpp/yaml.h>

#include <filesystem>

namespace ibatm {

namespace {

namespace fs = std::filesystem;

double numberOr(const YAML::Node& n, const std::string& key, double def)
{
    const YAML::Node v = n[key];
    if (!v.IsDefined() || v.IsNull()) return def;
    try {
        return v.as<double>();
    } catch (const YAML::Exception&) {
        return def;
    }
}

std::string stringOr(const YAML::Node& n, const std::string& key)
{
    const YAML::Node v = n[key];
    return v.IsDefined() && v.IsScalar() ? v.Scalar() : std::string();
}

}  // namespace

Record readRecord(const std::string& dir)
{
    Record r;
    const fs::path file = fs::path(dir) / "metrics.json";
    std::error_code ec;
    if (!fs::exists(file, ec)) return r;
    try {
        const YAML::Node n = YAML::LoadFile(file.string());  // JSON is YAML
        r.hash = stringOr(n, "config_hash");
        r.role = stringOr(n, "role");
        r.note = stringOr(n, "note");
        r.copiedFrom = stringOr(n, "copied_from");
        r.datasetSource = stringOr(n, "dataset");
        r.datasetChecksum = stringOr(n, "dataset_checksum");
        r.renderMs = numberOr(n, "render_ms", NAN);
        r.samples = int64_t(numberOr(n, "samples", 0));
        r.samplesNominal = int64_t(numberOr(n, "samples_nominal", 0));
        r.rays = int64_t(numberOr(n, "rays", 0));
        r.threads = int(numberOr(n, "threads", 0));
        r.width = int(numberOr(n, "width", 0));
        r.height = int(numberOr(n, "height", 0));
        r.batch = int(numberOr(n, "batch", 0));
        r.batchSize = int(numberOr(n, "batch_size", 0));
        r.batchMs = numberOr(n, "batch_ms", NAN);
        r.reference = stringOr(n, "reference");
        r.referenceHash = stringOr(n, "reference_hash");
        r.metricsKey = stringOr(n, "metrics_key");
        if (const YAML::Node m = n["metrics"]; m.IsMap())
            for (const auto& kv : m) {
                const std::string v = kv.second.IsScalar() ? kv.second.Scalar() : "";
                r.metrics[kv.first.Scalar()] = kv.second.IsNull() ? NAN
                                               : v == "inf"       ? INFINITY
                                               : v == "-inf"      ? -INFINITY
                                                                  : kv.second.as<double>();
            }
        r.valid = !r.hash.empty();
    } catch (const YAML::Exception&) {
        r.valid = false;
    }
    return r;
}

void writeRecord(const std::string& dir, const std::string& name, const Record& r)
{
    JsonWriter j;
    j.beginObject();
    j.field("name", name).field("role", r.role).field("config_hash", r.hash);
    j.field("render_ms", r.renderMs).field("samples", r.samples).field("samples_nominal", r.samplesNominal);
    j.field("rays", r.rays).field("threads", r.threads).field("width", r.width).field("height", r.height);
    j.field("batch", r.batch).field("batch_size", r.batchSize).field("batch_ms", r.batchMs);
    j.field("dataset", r.datasetSource).field("dataset_checksum", r.datasetChecksum);
    j.field("note", r.note).field("copied_from", r.copiedFrom);
    j.field("reference", r.reference).field("reference_hash", r.referenceHash).field("metrics_key", r.metricsKey);
    j.key("metrics").beginObject();
    for (const auto& [k, v] : r.metrics) {
        // +inf (PSNR of identical images) is kept as a string; JSON has no infinity.
        if (std::isinf(v)) j.field(k, std::string(v > 0 ? "inf" : "-inf"));
        else j.field(k, v);
    }
    j.endObject();
    j.endObject();
    writeTextAtomic((fs::path(dir) / "metrics.json").string(), j.str() + "\n");
}

}  // namespace ibatm
