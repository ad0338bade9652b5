/// @file save_folder.h
/// @brief The one folder the explorer writes into, and the names it accepts there.
///
/// A request names a file by a bare name only; the name is sanitised to letters,
/// digits, '-', '_' and inner dots (at most 64 characters), so it can never leave the
/// folder or become a hidden file. Every write is atomic (a temporary, then rename).
#pragma once

#include <string>

namespace ibatm {

class SaveFolder {
public:
    /// Creates the folder when missing. @throw IoError when it cannot be created.
    explicit SaveFolder(std::string dir);

    /// The sanitised form of a user's name. @throw UsageError when nothing is left.
    static std::string sanitise(const std::string& name);

    /// The path of `name` + `extension` in the folder (name sanitised).
    std::string path(const std::string& name, const std::string& extension) const;

    /// Writes a render config `name`.yaml. @return its file name in the folder.
    std::string saveConfig(const std::string& name, const std::string& yaml) const;

    /// Adds variant `variant` (a caption and its `set` of dotted keys, as YAML flow
    /// text) to the experiment file `experiment`.yaml, creating it with `baseYaml` (a
    /// render config) as its inline base. @throw UsageError when the variant exists.
    std::string addVariant(const std::string& experiment, const std::string& variant,
                           const std::string& baseYaml, const std::string& setYaml) const;

    const std::string& dir() const { return mDir; }

private:
    std::string mDir;
};

}  // namespace ibatm
