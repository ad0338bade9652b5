#include "experiments/experiment.h"

#include "core/render_config.h"
#include "core/yaml_keys.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace ibatm {

namespace {

namespace fs = std::filesystem;

std::string readText(const std::string& path, const char* what)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path, std::string("cannot open the ") + what);
    std::stringstream buf;
    buf << in.rdbuf();
    return buf.str();
}

YAML::Node parseText(const std::string& text, const std::string& file)
{
    try {
        return YAML::Load(text);
    } catch (const YAML::ParserException& e) {
        throw ConfigError({file, e.mark.line + 1, e.mark.column + 1}, "", "YAML syntax error: " + e.msg);
    }
}

/// parseText, and no key twice in one map (checked once per file, not per variant).
YAML::Node parseChecked(const std::string& text, const std::string& file)
{
    YAML::Node root = parseText(text, file);
    checkDuplicateKeys(root, file);
    return root;
}

/// A variant's `set`: a map of dotted keys to values, located in the experiment file.
std::vector<Assignment> readSet(ParamDict& variant)
{
    std::vector<Assignment> set;
    if (!variant.has("set")) {
        variant.markRead("set");
        return set;
    }
    ParamDict& s = variant.child("set");
    for (const auto& key : s.keys()) {
        s.markRead(key);
        set.push_back({key, s.node()[key], s.location(key)});
    }
    return set;
}

MontageSpec readMontage(ParamDict& m, const std::string& defaultTitle)
{
    MontageSpec spec;
    spec.enabled = m.getBool("enabled", true);
    spec.title = m.getString("title", defaultTitle);
    spec.columns = m.getInt("columns", 0);
    if (spec.columns < 0) throw m.error("columns", "must be ≥ 0 (0 = automatic)");
    spec.panelWidth = m.getInt("panel_width", 0);
    if (spec.panelWidth < 0 || spec.panelWidth > 4096) throw m.error("panel_width", "must be in [0, 4096]");
    spec.letters = m.getBool("letters", true);
    if (m.has("grid")) {
        ParamDict& g = m.child("grid");
        spec.gridX = g.requireString("x");
        spec.gridY = g.requireString("y");
    }
    return spec;
}

PlotSpec readPlot(ParamDict& p)
{
    PlotSpec plot;
    plot.name = p.requireString("name");
    if (sanitizeName(plot.name) != plot.name) throw p.error("name", "use letters, digits and . _ - only");
    const std::string kind = p.getChoice("kind", "curves", {"curves", "heatmap"});
    p.requireString("x");
    if (kind == "curves") {
        if (!p.has("y")) throw p.error("y", "is required: the metric columns to plot");
        p.getStrings("y", {});
        for (const char* k : {"series", "panels", "style", "label", "sort", "where", "title"}) p.getString(k, "");
        p.getBool("log_x", false);
        p.getBool("log_y", false);
    } else {
        p.requireString("y");
        if (!p.has("metrics")) throw p.error("metrics", "is required: the metrics to show as heatmaps");
        p.getStrings("metrics", {});
        p.getString("title", "");
    }
    p.checkUnused();
    plot.json = yamlToJson(p.node());
    return plot;
}

/// A sweep point's caption: its name with room to wrap ("a=1, b=2").
std::string captionOf(const SweepPoint& p)
{
    std::string c;
    for (char ch : p.name) c += ch == ',' ? std::string(", ") : std::string(1, ch);
    return c;
}

std::string jsonQuote(const std::string& s)
{
    std::string q = "\"";
    for (const char c : s) {
        if (c == '"' || c == '\\') q += '\\';
        if (c == '\n') {
            q += "\\n";
            continue;
        }
        q += c;
    }
    return q + "\"";
}

}  // namespace

const std::vector<std::string>& metricNames()
{
    static const std::vector<std::string> names = {"mse",  "rmse",    "max_abs_error", "psnr",    "ssim",
                                                   "ms_ssim", "flip", "mean_brightness", "coverage",
                                                   "boundary_contrast", "flicker", "flicker_raw"};
    return names;
}

bool metricNeedsReference(const std::string& name)
{
    return name != "mean_brightness" && name != "coverage" && name != "flicker" && name != "flicker_raw";
}

std::string yamlToJson(const YAML::Node& node)
{
    if (node.IsMap()) {
        std::string s = "{";
        for (const auto& kv : node) {
            if (s.size() > 1) s += ", ";
            s += jsonQuote(kv.first.as<std::string>()) + ": " + yamlToJson(kv.second);
        }
        return s + "}";
    }
    if (node.IsSequence()) {
        std::string s = "[";
        for (const auto& e : node) s += (s.size() > 1 ? ", " : "") + yamlToJson(e);
        return s + "]";
    }
    if (!node.IsDefined() || node.IsNull()) return "null";
    const std::string& v = node.Scalar();
    if (v == "true" || v == "false") return v;
    return jsonQuote(v);
}

void setDotted(YAML::Node& root, const std::string& key, const YAML::Node& value, const SourceLocation& where)
{
    std::vector<std::string> parts;
    std::stringstream ss(key);
    for (std::string p; std::getline(ss, p, '.');) {
        if (p.empty()) throw ConfigError(where, key, "malformed dotted key");
        parts.push_back(p);
    }
    if (parts.empty()) throw ConfigError(where, key, "empty key");
    // Fresh handles at each level: yaml-cpp's operator[] on a copy shares the node.
    std::vector<YAML::Node> chain{root};
    for (size_t i = 0; i + 1 < parts.size(); ++i) {
        YAML::Node next = chain.back()[parts[i]];
        if (next.IsDefined() && !next.IsNull() && !next.IsMap())
            throw ConfigError(where, key, "\"" + parts[i] + "\" is not a map in the base config");
        if (!next.IsDefined() || next.IsNull()) chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
        chain.push_back(chain.back()[parts[i]]);
    }
    // A deep copy: yaml-cpp's assignment shares the node, and a later key written into a
    // shared map would leak into every other variant that set the same value.
    chain.back()[parts.back()] = YAML::Clone(value);
}

std::string dottedValueText(const YAML::Node& root, const std::string& key)
{
    YAML::Node n = root;
    std::stringstream ss(key);
    for (std::string p; std::getline(ss, p, '.');) {
        if (!n.IsMap()) return "";
        const YAML::Node next = n[p];
        if (!next.IsDefined()) return "";
        n.reset(next);
    }
    if (n.IsScalar()) return n.Scalar();
    YAML::Emitter e;
    e.SetMapFormat(YAML::Flow);
    e.SetSeqFormat(YAML::Flow);
    e << n;
    return e.c_str();
}

ExperimentSpec loadExperiment(const std::string& path)
{
    ExperimentSpec spec;
    spec.file = path;
    const std::string text = readText(path, "experiment file");
    spec.text = text;
    YAML::Node root = parseChecked(text, path);
    if (!root.IsMap()) throw ConfigError({path, 1, 1}, "", "an experiment file must be a map");
    auto origin = std::make_shared<ConfigOrigin>();
    origin->file = path;
    ParamDict d(root, origin);

    spec.name = d.getString("experiment", fs::path(path).stem().string());
    if (spec.name.empty() || sanitizeName(spec.name) != spec.name)
        throw d.error("experiment", "a results folder name: letters, digits and . _ - only");
    spec.title = d.getString("title", spec.name);
    spec.description = d.getString("description", "");

    // --- base: a file (reparsed per variant) or an inline map -------------------------
    const std::string expDir = fs::path(path).parent_path().string();
    if (!d.has("base")) throw d.error("base", "is required: a render config file or an inline map");
    d.markRead("base");
    const YAML::Node base = root["base"];
    if (base.IsScalar()) {
        const fs::path p(base.Scalar());
        spec.baseFile = (p.is_absolute() || expDir.empty() ? p : fs::path(expDir) / p).lexically_normal().string();
        if (!fs::exists(spec.baseFile)) throw d.error("base", "\"" + base.Scalar() + "\": no such file");
        spec.baseText = readText(spec.baseFile, "base config");
        const YAML::Node b = parseChecked(spec.baseText, spec.baseFile);
        if (!b.IsMap()) throw ConfigError({spec.baseFile, 1, 1}, "", "a render config must be a map of sections");
    } else if (base.IsMap()) {
        spec.baseInline = true;
        spec.baseFile = path;
        spec.baseText = text;
    } else {
        throw d.error("base", "expected a render config file name or a map");
    }
    spec.baseDir = fs::path(spec.baseFile).parent_path().string();
    if (spec.baseDir.empty()) spec.baseDir = ".";

    if (d.has("fallback")) {
        ParamDict& f = d.child("fallback");
        for (const auto& k : f.keys()) f.markRead(k);  // checked when a variant loads it
        spec.fallbackVolume = root["fallback"];
        spec.fallbackWhere = d.location("fallback");
    } else {
        spec.fallbackVolume = YAML::Load("{generator: shepp_logan, size: 128}");
        spec.fallbackWhere = d.location("");
    }

    // --- metrics, montage, plots -------------------------------------------------------
    spec.metrics = d.getStrings("metrics", {"psnr", "ssim", "flip"});
    for (const auto& m : spec.metrics)
        if (std::find(metricNames().begin(), metricNames().end(), m) == metricNames().end()) {
            std::string msg = "\"" + m + "\" is not a metric";
            const std::string near = nearestName(m, metricNames());
            if (!near.empty()) msg += "; did you mean \"" + near + "\"?";
            throw d.error("metrics", msg + " Expected some of " + joinNames(metricNames()));
        }
    if (d.has("sequence")) spec.sequence = readSequence(d.child("sequence"));
    for (const char* m : {"flicker", "flicker_raw"})
        if (std::count(spec.metrics.begin(), spec.metrics.end(), m) && !spec.sequence.enabled)
            throw d.error("metrics", std::string(m) + " needs a sequence: {key: ...} (the frames to compare)");
    spec.compareHdr = d.getChoice("compare", "display", {"display", "hdr"}) == "hdr";
    spec.montage = readMontage(d.child("montage"), spec.title);
    d.markRead("plots");
    if (d.has("plots")) {
        const YAML::Node plots = root["plots"];
        if (!plots.IsSequence()) throw d.error("plots", "expected a list of plot maps");
        for (size_t i = 0; i < plots.size(); ++i) {
            ParamDict p(plots[i], origin, "plots[" + std::to_string(i) + "]");
            spec.plots.push_back(readPlot(p));
        }
    }

    // --- variants × sweep --------------------------------------------------------------
    struct Named {
        std::string name, caption;
        std::vector<Assignment> set;
    };
    std::vector<Named> named;
    if (d.has("variants")) {
        ParamDict& vs = d.child("variants");
        for (const auto& name : vs.keys()) {
            if (sanitizeName(name) != name || name == "reference" || name.rfind("reference+", 0) == 0)
                throw vs.error(name, "a variant name is a folder name: letters, digits and . _ = , + - "
                                     "(and not \"reference\")");
            ParamDict& v = vs.child(name);
            Named n{name, v.getString("caption", name), readSet(v)};
            v.checkUnused();
            named.push_back(std::move(n));
        }
        if (named.empty()) throw d.error("variants", "is empty");
    } else {
        d.markRead("variants");
    }
    const std::vector<SweepPoint> points = expandSweep(d, "sweep", std::max<size_t>(1, named.size()));

    std::vector<VariantSpec> variants;
    const auto add = [&](VariantSpec v) {
        for (const auto& o : variants)
            if (o.name == v.name)
                throw d.error(points.empty() ? "variants" : "sweep",
                              "two variants are both named \"" + v.name +
                                  "\"; give the sweep keys distinct last parts or the blocks distinct values");
        variants.push_back(std::move(v));
    };
    if (named.empty() && points.empty()) add({"base", spec.title, "", "", {}, false, ""});
    for (const auto& n : named) {
        if (points.empty()) add({n.name, n.caption, n.name, "", n.set, false, ""});
        for (const auto& p : points) {
            VariantSpec v{n.name + "+" + p.name, n.caption + ", " + captionOf(p), n.name, p.block, n.set, false, ""};
            v.assignments.insert(v.assignments.end(), p.assignments.begin(), p.assignments.end());
            add(std::move(v));
        }
    }
    if (named.empty())
        for (const auto& p : points) add({p.name, captionOf(p), "", p.block, p.assignments, false, ""});

    // --- reference ---------------------------------------------------------------------
    std::vector<VariantSpec> references;
    d.markRead("reference");
    if (d.has("reference")) {
        const YAML::Node r = root["reference"];
        if (r.IsScalar()) {
            const std::string ref = r.Scalar();
            const bool found =
                std::any_of(variants.begin(), variants.end(), [&](const VariantSpec& v) { return v.name == ref; });
            if (!found) {
                std::vector<std::string> names;
                for (const auto& v : variants) names.push_back(v.name);
                std::string msg = "\"" + ref + "\" is not a variant";
                const std::string near = nearestName(ref, names);
                if (!near.empty()) msg += "; did you mean \"" + near + "\"?";
                throw d.error("reference", msg);
            }
            for (auto& v : variants)
                if (v.name != ref) v.reference = ref;
        } else if (r.IsMap()) {
            ParamDict& rd = d.child("reference");
            const std::string caption = rd.getString("caption", "reference");
            const std::vector<Assignment> set = readSet(rd);
            rd.checkUnused();
            // One reference per named variant: the variant's own keys plus these.
            std::vector<Named> groups = named;
            if (groups.empty()) groups.push_back({"", "", {}});
            for (const auto& g : groups) {
                VariantSpec ref{g.name.empty() ? "reference" : "reference+" + g.name,
                                g.name.empty() ? caption : caption + " (" + g.caption + ")",
                                g.name, "", g.set, true, ""};
                ref.assignments.insert(ref.assignments.end(), set.begin(), set.end());
                for (auto& v : variants)
                    if (v.group == g.name) v.reference = ref.name;
                references.push_back(std::move(ref));
            }
        } else {
            throw d.error("reference", "expected a variant name or a map {set: {...}}");
        }
    }
    d.checkUnused();

    spec.variants = std::move(references);
    spec.variants.insert(spec.variants.end(), variants.begin(), variants.end());
    std::set<std::string> seen;
    for (const auto& v : spec.variants)
        for (const auto& a : v.assignments)
            if (seen.insert(a.key).second) spec.paramKeys.push_back(a.key);
    return spec;
}

VariantConfig buildVariantConfig(const ExperimentSpec& spec, const VariantSpec& variant,
                                 const std::vector<std::string>& overrides, const DataRoot& dataRoot)
{
    VariantConfig vc;
    vc.origin = std::make_shared<ConfigOrigin>();
    vc.origin->file = spec.baseFile;
    // A fresh parse per variant: yaml-cpp's Clone drops the line marks errors need.
    const YAML::Node text = parseText(spec.baseText, spec.baseFile);
    vc.root = spec.baseInline ? YAML::Node(text["base"]) : text;
    for (const auto& a : variant.assignments) {
        setDotted(vc.root, a.key, a.value, a.where);
        vc.origin->overriddenAt[a.key] = a.where;
    }
    for (const auto& o : overrides) applyOverride(vc.root, o, *vc.origin);
    vc.root.remove("output");

    // data: paths → the data root, or the fallback volume when the file is missing.
    const YAML::Node vol = vc.root["volume"];
    // A const node's missing key is an invalid node, which only IsDefined() may ask.
    if (vol.IsMap() && vol["path"].IsDefined() && vol["path"].IsScalar() && isDataPath(vol["path"].Scalar())) {
        const std::string given = vol["path"].Scalar();
        const std::string file = resolveDataPath(dataRoot, given);
        std::error_code ec;
        if (dataRoot.exists && fs::is_regular_file(file, ec)) {
            YAML::Node copy = YAML::Clone(vol);  // never modify a node a sweep shares
            copy["path"] = file;
            vc.root["volume"] = copy;
        } else {
            vc.root["volume"] = YAML::Clone(spec.fallbackVolume);
            vc.origin->overriddenAt["volume"] = spec.fallbackWhere;
            YAML::Emitter e;
            e.SetMapFormat(YAML::Flow);
            e << spec.fallbackVolume;
            vc.note = given + " not found (data root " + (dataRoot.dir.empty() ? "<none>" : dataRoot.dir) +
                      " from " + dataRoot.source + "); rendered the built-in " + e.c_str() + " instead";
        }
    }
    return vc;
}

}  // namespace ibatm
