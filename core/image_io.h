/// @file image_io.h
/// @brief Reading images, and writing EXR/PNG so that a failed write never leaves a
///        partial file (SPEC.md §5, §8).
///
/// EXR goes through OpenEXR (core/exr_io.h) and PNG through libpng (core/png_io.h);
/// other formats are read through OpenImageIO, loaded only when such a file is read
/// (core/oiio_on_demand.h).
///
/// Writes go to a hidden temporary file in the target's folder and are renamed over
/// the target only after the writer closed and the data reached the disk (fsync):
/// rename() within one folder is atomic, so readers see the old file or the complete
/// new one. The temporary is removed on every failure path.
///
/// A run that writes several files (EXR, PNG, stats) uses an OutputBatch, a two-phase
/// commit: every temporary is written first, and only then are they all renamed, so a
/// full disk or a failed encoder leaves every old result in place. A rename can still
/// fail after an earlier one succeeded (the target turned into a folder, the folder
/// vanished); the batch therefore keeps a hard link to each old target it replaces and
/// puts them all back.
#pragma once

#include "core/image.h"

#include <string>
#include <vector>

namespace ibatm {

/// Reads an image file, recognised by its content: EXR and PNG directly, anything else
/// OpenImageIO reads through it (its first subimage). Converted to float (8-bit files
/// give value/255, 16-bit value/65535). Values are returned as stored: no colour-space
/// conversion, and alpha is kept unassociated as in the file.
/// @throw IoError naming @a path if it cannot be opened or decoded.
Image readImage(const std::string& path);

/// Writes @a img by the extension of @a path (case-insensitive):
/// - `.exr`: 32-bit float (not half), ZIP, all channels (Y, YA, RGB, RGBA by count);
/// - `.png`: 8-bit, each sample round(clamp(v, 0, 1) * 255), NaN as 0; 1-4 channels.
/// The bytes are encoded in memory first, then written with one checked write.
/// The file appears only once completely written (see the file comment).
/// @throw IoError naming @a path for an unsupported extension, a missing or
///        unwritable folder, or any write, close, fsync or rename failure.
void writeImageAtomic(const Image& img, const std::string& path);

/// Files written together: all or none of them replace their targets.
/// @code
/// OutputBatch batch;
/// batch.addImage(hdr, "out.exr");          // temporaries: throw IoError on failure
/// batch.addImage(toneMapped, "out.png");
/// batch.addText(json, "stats.json");
/// batch.commit();                          // renames all, or restores all and throws
/// @endcode
/// A batch destroyed before commit() removes its temporaries.
class OutputBatch {
public:
    OutputBatch() = default;
    ~OutputBatch();
    OutputBatch(const OutputBatch&) = delete;
    OutputBatch& operator=(const OutputBatch&) = delete;

    /// Writes @a img to the temporary of @a path (format as writeImageAtomic).
    /// @throw IoError naming @a path; the temporary is then already removed.
    void addImage(const Image& img, const std::string& path);
    /// Writes @a text to the temporary of @a path. @throw IoError naming @a path.
    void addText(const std::string& text, const std::string& path);
    /// Renames every temporary over its target. @throw IoError naming the file that
    /// failed, after every target has been restored to what it was before.
    void commit();

private:
    struct Entry {
        std::string path, temporary, backup;
    };
    std::vector<Entry> mEntries;
};

/// The hidden temporary a write of @a path uses (same folder, leading dot, process
/// id), e.g. for a signal handler that must remove it.
std::string temporaryPathFor(const std::string& path);

/// Checks, before a long render, that @a path could be written: its extension is
/// `.exr` or `.png`, it is not a folder, and its folder exists and accepts a new
/// file (probed by creating and removing an empty temporary file, which also
/// catches read-only file systems).
/// @return the folder that was checked ("." for a bare file name).
/// @throw IoError naming @a path otherwise.
std::string checkWritable(const std::string& path);

}  // namespace ibatm
