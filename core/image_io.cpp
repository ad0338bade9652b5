#include "core/image_io.h"

#include "core/errors.h"
#include "core/exr_io.h"
#include "core/oiio_on_demand.h"
#include "core/png_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace ibatm {

namespace {

enum class FileFormat { Exr, Png };

std::string lowerExtension(const std::string& path)
{
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
    return ext;
}

FileFormat formatOf(const std::string& path)
{
    const std::string ext = lowerExtension(path);
    if (ext == ".exr") return FileFormat::Exr;
    if (ext == ".png") return FileFormat::Png;
    throw IoError(path,
                  "unsupported output extension \"" + ext + "\"; expected .exr or .png");
}

std::string folderOf(const std::string& path)
{
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    return parent.empty() ? std::string(".") : parent.string();
}

/// A hidden sibling of @a path: same folder (so rename() is atomic), a leading dot,
/// a tag and the process id so that concurrent runs do not collide.
std::string siblingName(const std::string& path, const char* tag)
{
    const std::filesystem::path p(path);
    // Appended piecewise: "." + std::string trips GCC 12's false -Wrestrict warning.
    std::string name = ".";
    name += p.filename().string();
    name += tag;
    name += std::to_string(::getpid());
    return (p.parent_path() / name).string();
}

/// Throws unless the folder of @a path exists and is a folder.
void requireFolder(const std::string& path)
{
    const std::string folder = folderOf(path);
    struct stat st {};
    if (::stat(folder.c_str(), &st) != 0) {
        throw IoError(path, "cannot write: folder \"" + folder + "\" " +
                                (errno == ENOENT ? std::string("does not exist")
                                                 : std::string(std::strerror(errno))));
    }
    if (!S_ISDIR(st.st_mode)) {
        throw IoError(path, "cannot write: \"" + folder + "\" is not a folder");
    }
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
        throw IoError(path, "cannot write: it is a folder");
    }
}

/// Removes the temporary file unless the write was committed.
class TemporaryFile {
public:
    explicit TemporaryFile(std::string path) : mPath(std::move(path)) {}
    ~TemporaryFile()
    {
        if (!mCommitted) ::unlink(mPath.c_str());
    }
    TemporaryFile(const TemporaryFile&) = delete;
    TemporaryFile& operator=(const TemporaryFile&) = delete;
    const std::string& path() const { return mPath; }
    void commit() { mCommitted = true; }

private:
    std::string mPath;
    bool mCommitted = false;
};

}  // namespace

Image readImage(const std::string& path)
{
    // By content: EXR and PNG through their own libraries, the rest through
    // OpenImageIO, loaded only now. A .exr or .png file must be what it says.
    unsigned char head[8] = {};
    std::size_t n = 0;
    if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
        n = std::fread(head, 1, sizeof(head), f);
        std::fclose(f);
    } else {
        throw IoError(path, std::string("cannot read image: ") + std::strerror(errno));
    }
    if (hasExrSignature(head, n)) return decodeExr(path);
    if (hasPngSignature(head, n)) return decodePng(path);
    const std::string ext = lowerExtension(path);
    if (ext == ".exr" || ext == ".png")
        throw IoError(path, "cannot read image: not " + std::string(ext == ".exr" ? "an EXR" : "a PNG") +
                                " file (its first bytes are not the format's signature)");
    return readImageWithOiio(path);
}

namespace {

/// Writes @a n bytes to the new file @a tmpPath and fsync()s it, so that a full disk or
/// an I/O error shows now rather than after the rename.
void writeBytesFile(const void* data, std::size_t n, const std::string& path, const std::string& tmpPath)
{
    requireFolder(path);
    const int fd = ::open(tmpPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) throw IoError(path, std::string("cannot open for writing: ") + std::strerror(errno));
    const char* bytes = static_cast<const char*>(data);
    std::size_t done = 0;
    while (done < n) {
        const ssize_t k = ::write(fd, bytes + done, n - done);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) {
            const int err = k < 0 ? errno : ENOSPC;
            ::close(fd);
            throw IoError(path, std::string("write failed: ") + std::strerror(err));
        }
        done += std::size_t(k);
    }
    const int rc = ::fsync(fd);
    const int err = errno;
    if (::close(fd) != 0 || rc != 0)
        throw IoError(path, std::string("write failed on close: ") + std::strerror(rc != 0 ? err : errno));
}

/// Writes @a img to @a tmpPath in the format @a path's extension selects.
void writeImageFile(const Image& img, const std::string& path, const std::string& tmpPath)
{
    const FileFormat format = formatOf(path);
    if (img.width <= 0 || img.height <= 0 || img.channels <= 0 ||
        img.pixels.size() !=
            static_cast<std::size_t>(img.width) * img.height * img.channels) {
        throw IoError(path, "cannot write an empty or inconsistent image");
    }
    if (format == FileFormat::Png && img.channels > 4) {
        throw IoError(path, "PNG holds at most 4 channels, image has " +
                                std::to_string(img.channels));
    }
    requireFolder(path);
    if (format == FileFormat::Exr) {
        const std::vector<char> bytes = encodeExr(img, path);
        writeBytesFile(bytes.data(), bytes.size(), path, tmpPath);
    } else {
        const std::vector<unsigned char> bytes = encodePng(img, path);
        writeBytesFile(bytes.data(), bytes.size(), path, tmpPath);
    }
}

void writeTextFile(const std::string& text, const std::string& path, const std::string& tmpPath)
{
    writeBytesFile(text.data(), text.size(), path, tmpPath);
}

}  // namespace

std::string temporaryPathFor(const std::string& path) { return siblingName(path, ".tmp."); }

void writeImageAtomic(const Image& img, const std::string& path)
{
    TemporaryFile tmp(temporaryPathFor(path));
    writeImageFile(img, path, tmp.path());
    if (::rename(tmp.path().c_str(), path.c_str()) != 0) {
        throw IoError(path, std::string("cannot rename the temporary into place: ") +
                                std::strerror(errno));
    }
    tmp.commit();
}

OutputBatch::~OutputBatch()
{
    for (const Entry& e : mEntries) ::unlink(e.temporary.c_str());
}

void OutputBatch::addImage(const Image& img, const std::string& path)
{
    TemporaryFile tmp(temporaryPathFor(path));
    writeImageFile(img, path, tmp.path());
    tmp.commit();  // the batch owns it from here
    mEntries.push_back({path, tmp.path(), ""});
}

void OutputBatch::addText(const std::string& text, const std::string& path)
{
    TemporaryFile tmp(temporaryPathFor(path));
    writeTextFile(text, path, tmp.path());
    tmp.commit();
    mEntries.push_back({path, tmp.path(), ""});
}

void OutputBatch::commit()
{
    // Phase 2a: a hard link to every old target but the last, which alone cannot be
    // followed by a failing rename. Nothing has been replaced yet if this fails.
    for (size_t i = 0; i + 1 < mEntries.size(); ++i) {
        Entry& e = mEntries[i];
        struct stat st {};
        if (::lstat(e.path.c_str(), &st) != 0) continue;  // no old file to keep
        const std::string backup = siblingName(e.path, ".old.");
        ::unlink(backup.c_str());
        if (::link(e.path.c_str(), backup.c_str()) != 0) {
            const int err = errno;
            for (size_t j = 0; j < i; ++j)
                if (!mEntries[j].backup.empty()) ::unlink(mEntries[j].backup.c_str());
            throw IoError(e.path, std::string("cannot keep the old file while replacing it: ") + std::strerror(err));
        }
        e.backup = backup;
    }
    // Phase 2b: rename all; on a failure put back what was there before.
    for (size_t i = 0; i < mEntries.size(); ++i) {
        if (::rename(mEntries[i].temporary.c_str(), mEntries[i].path.c_str()) == 0) continue;
        const int err = errno;
        for (size_t j = 0; j < i; ++j) {
            const Entry& done = mEntries[j];
            if (done.backup.empty()) ::unlink(done.path.c_str());
            else ::rename(done.backup.c_str(), done.path.c_str());
        }
        for (size_t j = i; j < mEntries.size(); ++j)
            if (!mEntries[j].backup.empty()) ::unlink(mEntries[j].backup.c_str());
        mEntries.erase(mEntries.begin(), mEntries.begin() + std::ptrdiff_t(i));  // destructor removes the rest
        throw IoError(mEntries.front().path,
                      std::string("cannot rename the temporary into place: ") + std::strerror(err));
    }
    for (const Entry& e : mEntries)
        if (!e.backup.empty()) ::unlink(e.backup.c_str());
    mEntries.clear();
}

std::string checkWritable(const std::string& path)
{
    formatOf(path);
    requireFolder(path);
    const std::string probe = temporaryPathFor(path);
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0 && errno != EEXIST) {
        throw IoError(path, "cannot write in folder \"" + folderOf(path) +
                                "\": " + std::strerror(errno));
    }
    // EEXIST: this process already holds that temporary name, so the folder is writable.
    if (fd >= 0) {
        ::close(fd);
        ::unlink(probe.c_str());
    }
    return folderOf(path);
}

}  // namespace ibatm
