#include "core/yaml_keys.h"

#include <map>

namespace ibatm {

namespace {

/// Deeper than any config; an alias cycle would otherwise recurse forever.
constexpr int kMaxDepth = 256;

void check(const YAML::Node& node, const std::string& file, const std::string& prefix, int depth)
{
    if (depth > kMaxDepth) {
        const YAML::Mark m = node.Mark();
        throw ConfigError({file, m.line + 1, m.column + 1}, prefix, "nested more than 256 levels deep");
    }
    if (node.IsSequence()) {
        for (size_t i = 0; i < node.size(); ++i)
            check(node[i], file, prefix + "[" + std::to_string(i) + "]", depth + 1);
        return;
    }
    if (!node.IsMap()) return;
    std::map<std::string, YAML::Mark> seen;
    for (const auto& kv : node) {
        if (!kv.first.IsScalar()) continue;
        const std::string& key = kv.first.Scalar();
        const std::string dotted = prefix.empty() ? key : prefix + "." + key;
        const YAML::Mark mark = kv.first.Mark();
        const auto [it, fresh] = seen.emplace(key, mark);
        if (!fresh)
            throw ConfigError({file, mark.line + 1, mark.column + 1}, dotted,
                              "given twice in one map, on lines " + std::to_string(it->second.line + 1) + " and " +
                                  std::to_string(mark.line + 1) + "; keep one");
        check(kv.second, file, dotted, depth + 1);
    }
}

}  // namespace

void checkDuplicateKeys(const YAML::Node& root, const std::string& file) { check(root, file, "", 0); }

}  // namespace ibatm
