/// @file nrrd_reader.cpp
/// @brief NRRD header parsing and data decoding (see nrrd_reader.h for the subset).
#include "core/nrrd_reader.h"

#include "core/errors.h"
#include "core/raw_reader.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace ibatm {

namespace {

namespace fs = std::filesystem;

struct Field {
    std::string value;
    int line = 0;
};

enum class Encoding { Raw, Gzip, Ascii };

/// Fields that NRRD0005 defines and that carry nothing a scalar volume needs.
const std::set<std::string> kIgnoredFields = {
    "content", "min", "max", "old min", "oldmin", "old max", "oldmax", "number",
    "sample units", "sampleunits", "thicknesses", "axis mins", "axismins", "axis maxs",
    "axismaxs", "centers", "centerings", "labels", "units", "kinds", "space",
    "space dimension", "space units", "measurement frame", "block size", "blocksize"};

/// Fields that ibatm interprets (NRRD allows the unspaced spellings as well).
const std::set<std::string> kUsedFields = {
    "type", "dimension", "sizes", "spacings", "space directions", "space origin", "endian",
    "encoding", "byte skip", "byteskip", "line skip", "lineskip", "data file", "datafile"};

std::string trim(const std::string& s)
{
    size_t a = 0, b = s.size();
    while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
    while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
    return s.substr(a, b - a);
}

std::vector<std::string> splitWords(const std::string& s)
{
    std::istringstream in(s);
    std::vector<std::string> words;
    for (std::string w; in >> w;) words.push_back(w);
    return words;
}

/// Header parsing state: the file, so that every message can name file:line.
class Header {
public:
    explicit Header(std::string path) : mPath(std::move(path)) {}

    [[noreturn]] void fail(const Field& f, const std::string& name, const std::string& what) const
    {
        throw IoError(mPath + (f.line > 0 ? ":" + std::to_string(f.line) : std::string()),
                      name + ": " + what);
    }

    void parse(std::istream& in, bool& sawBlankLine)
    {
        std::string line;
        int lineNo = 0;
        bool inList = false;
        sawBlankLine = false;
        while (std::getline(in, line)) {
            ++lineNo;
            if (!line.empty() && line.back() == '\r') line.pop_back();
            if (lineNo == 1) {
                if (line.size() != 8 || line.rfind("NRRD000", 0) != 0 || line[7] < '1' || line[7] > '5')
                    throw IoError(mPath + ":1", "not a NRRD file: expected a first line NRRD0001 to "
                                                "NRRD0005, found \"" + line.substr(0, 40) + "\"");
                continue;
            }
            if (inList) {
                // After `data file: LIST` every remaining line names one data file.
                if (trim(line).empty()) break;
                mListFiles.push_back(trim(line));
                continue;
            }
            if (line.empty()) {
                sawBlankLine = true;
                break;
            }
            if (line[0] == '#') continue;
            const size_t colon = line.find(": ");
            const size_t pair = line.find(":=");
            if (pair != std::string::npos && (colon == std::string::npos || pair < colon))
                continue;  // a key/value comment: no meaning for the data
            if (colon == std::string::npos)
                throw IoError(mPath + ":" + std::to_string(lineNo),
                              "malformed header line \"" + line.substr(0, 60) +
                                  "\": expected \"field: value\"");
            const std::string name = line.substr(0, colon);
            const std::string value = trim(line.substr(colon + 2));
            if (!kUsedFields.count(name) && !kIgnoredFields.count(name))
                throw IoError(mPath + ":" + std::to_string(lineNo),
                              "\"" + name + "\" is not a NRRD field");
            if (mFields.count(name))
                throw IoError(mPath + ":" + std::to_string(lineNo), name + ": given twice");
            mFields[name] = {value, lineNo};
            if ((name == "data file" || name == "datafile") && splitWords(value).size() > 0 &&
                splitWords(value)[0] == "LIST")
                inList = true;
        }
    }

    /// The field under either of its spellings; line 0 when absent.
    const Field* find(const std::string& name, const std::string& alt = "") const
    {
        auto it = mFields.find(name);
        if (it == mFields.end() && !alt.empty()) it = mFields.find(alt);
        return it == mFields.end() ? nullptr : &it->second;
    }
    const Field& require(const std::string& name) const
    {
        const Field* f = find(name);
        if (!f) throw IoError(mPath, "missing required NRRD field \"" + name + "\"");
        return *f;
    }

    int64_t parseInt(const Field& f, const std::string& name, const std::string& word) const
    {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(word.c_str(), &end, 10);
        if (word.empty() || *end != '\0' || errno == ERANGE)
            fail(f, name, "expected an integer, found \"" + word + "\"");
        return v;
    }
    double parseDouble(const Field& f, const std::string& name, const std::string& word) const
    {
        char* end = nullptr;
        const double v = std::strtod(word.c_str(), &end);
        if (word.empty() || *end != '\0') fail(f, name, "expected a number, found \"" + word + "\"");
        return v;
    }
    /// "(a,b,c)" → 3 numbers.
    std::array<double, 3> parseVector(const Field& f, const std::string& name, const std::string& text) const
    {
        if (text.size() < 2 || text.front() != '(' || text.back() != ')')
            fail(f, name, "expected a vector (x,y,z), found \"" + text + "\"");
        std::string inner = text.substr(1, text.size() - 2);
        std::replace(inner.begin(), inner.end(), ',', ' ');
        const auto parts = splitWords(inner);
        if (parts.size() != 3)
            fail(f, name, "expected a 3-D vector (x,y,z), found \"" + text + "\"");
        std::array<double, 3> v{};
        for (int a = 0; a < 3; ++a) {
            v[a] = parseDouble(f, name, parts[a]);
            if (!std::isfinite(v[a])) fail(f, name, "vector components must be finite, found \"" + text + "\"");
        }
        return v;
    }
    /// Space directions: one "(x,y,z)" or "none" per axis; vectors may contain spaces.
    std::vector<std::string> splitVectors(const std::string& text) const
    {
        std::vector<std::string> out;
        size_t i = 0;
        while (i < text.size()) {
            if (std::isspace(static_cast<unsigned char>(text[i]))) {
                ++i;
            } else if (text[i] == '(') {
                const size_t close = text.find(')', i);
                const size_t stop = close == std::string::npos ? text.size() : close + 1;
                std::string v = text.substr(i, stop - i);
                v.erase(std::remove_if(v.begin(), v.end(),
                                       [](unsigned char c) { return std::isspace(c); }),
                        v.end());
                out.push_back(v);
                i = stop;
            } else {
                size_t j = i;
                while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
                out.push_back(text.substr(i, j - i));
                i = j;
            }
        }
        return out;
    }

    const std::string& path() const { return mPath; }
    const std::vector<std::string>& listFiles() const { return mListFiles; }

private:
    std::string mPath;
    std::map<std::string, Field> mFields;
    std::vector<std::string> mListFiles;
};

bool parseNrrdType(const std::string& word, VoxelType& out)
{
    static const std::map<std::string, VoxelType> kSpellings = {
        {"uchar", VoxelType::UInt8}, {"unsigned char", VoxelType::UInt8},
        {"uint8", VoxelType::UInt8}, {"uint8_t", VoxelType::UInt8},
        {"short", VoxelType::Int16}, {"short int", VoxelType::Int16},
        {"signed short", VoxelType::Int16}, {"signed short int", VoxelType::Int16},
        {"int16", VoxelType::Int16}, {"int16_t", VoxelType::Int16},
        {"ushort", VoxelType::UInt16}, {"unsigned short", VoxelType::UInt16},
        {"unsigned short int", VoxelType::UInt16}, {"uint16", VoxelType::UInt16},
        {"uint16_t", VoxelType::UInt16}, {"float", VoxelType::Float32},
        {"double", VoxelType::Float64}};
    const auto it = kSpellings.find(word);
    if (it == kSpellings.end()) return false;
    out = it->second;
    return true;
}

/// Skips `lines` newline-terminated lines from the stream's position.
void skipLines(std::istream& in, int64_t lines, const std::string& path)
{
    for (int64_t i = 0; i < lines; ++i) {
        in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
        if (!in) throw IoError(path, "line skip: the file has fewer than " + std::to_string(lines) + " lines");
    }
}

std::vector<unsigned char> readRest(std::istream& in, const std::string& path)
{
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw IoError(path, "read failed");
    return bytes;
}

/// Inflates a gzip (or zlib) stream, possibly of several members, that must decode to
/// exactly `want` bytes.
std::vector<std::byte> inflateExact(const std::vector<unsigned char>& in, uint64_t want,
                                    const std::string& path)
{
    // One spare byte makes an oversized stream visible without decoding all of it.
    std::vector<std::byte> out(size_t(want) + 1);
    z_stream zs{};
    // 32 + MAX_WBITS: detect a gzip or zlib header automatically.
    if (inflateInit2(&zs, 32 + MAX_WBITS) != Z_OK) throw IoError(path, "zlib initialisation failed");
    struct Guard {
        z_stream* z;
        ~Guard() { inflateEnd(z); }
    } guard{&zs};
    // avail_in/avail_out are 32-bit, so large volumes are fed in chunks.
    constexpr uint64_t kChunk = uint64_t(1) << 30;
    uint64_t inPos = 0, outPos = 0;
    for (;;) {
        if (zs.avail_in == 0 && inPos < in.size()) {
            const uint64_t n = std::min<uint64_t>(in.size() - inPos, kChunk);
            zs.next_in = const_cast<Bytef*>(in.data() + inPos);
            zs.avail_in = uInt(n);
            inPos += n;
        }
        if (zs.avail_out == 0) {
            if (outPos == out.size()) break;  // more than `want` bytes: reported below
            const uint64_t n = std::min<uint64_t>(out.size() - outPos, kChunk);
            zs.next_out = reinterpret_cast<Bytef*>(out.data() + outPos);
            zs.avail_out = uInt(n);
            outPos += n;
        }
        const int rc = inflate(&zs, Z_NO_FLUSH);
        if (rc == Z_STREAM_END) {
            if (zs.avail_in == 0 && inPos == in.size()) break;
            if (inflateReset(&zs) != Z_OK) throw IoError(path, "gzip: cannot continue after a member");
            continue;  // a further gzip member follows (as `cat a.gz b.gz` makes)
        }
        if (rc == Z_BUF_ERROR && zs.avail_in == 0 && inPos == in.size())
            throw IoError(path, "gzip: the compressed stream is truncated");
        if (rc != Z_OK && rc != Z_BUF_ERROR)
            throw IoError(path, std::string("gzip: invalid compressed data (") +
                                    (zs.msg ? zs.msg : "zlib error " + std::to_string(rc)) + ")");
    }
    const uint64_t produced = outPos - zs.avail_out;
    if (produced != want)
        throw IoError(path, "gzip data decompresses to " +
                                (produced > want ? "more than " + std::to_string(want)
                                                 : std::to_string(produced)) +
                                " bytes, expected " + std::to_string(want));
    out.resize(size_t(want));
    return out;
}

template <class T>
void storeAscii(double v, std::byte* dst)
{
    const T t = static_cast<T>(v);
    std::memcpy(dst, &t, sizeof(T));
}

/// Parses whitespace-separated numbers into `count` voxels of `type`.
std::vector<std::byte> parseAscii(const std::vector<unsigned char>& text, uint64_t count,
                                  VoxelType type, const std::string& path)
{
    const size_t size = voxelTypeSize(type);
    std::vector<std::byte> out(size_t(count) * size);
    std::string s(text.begin(), text.end());
    const char* p = s.c_str();
    const char* end = p + s.size();
    uint64_t n = 0;
    for (;;) {
        while (p < end && (std::isspace(static_cast<unsigned char>(*p)) || *p == ',')) ++p;
        if (p >= end) break;
        char* next = nullptr;
        const double v = std::strtod(p, &next);
        if (next == p) throw IoError(path, "ascii data: not a number at value " + std::to_string(n + 1));
        if (n == count) throw IoError(path, "ascii data: more than the expected " + std::to_string(count) + " values");
        const bool isInt = type == VoxelType::UInt8 || type == VoxelType::UInt16 || type == VoxelType::Int16;
        if (isInt) {
            const double lo = type == VoxelType::Int16 ? -32768.0 : 0.0;
            const double hi = type == VoxelType::UInt8 ? 255.0 : (type == VoxelType::Int16 ? 32767.0 : 65535.0);
            if (!(v >= lo && v <= hi) || v != std::floor(v))
                throw IoError(path, "ascii data: value " + std::to_string(n + 1) + " (" + std::string(p, size_t(next - p)) +
                                        ") is not a " + voxelTypeName(type));
        }
        std::byte* dst = out.data() + n * size;
        switch (type) {
        case VoxelType::UInt8: storeAscii<uint8_t>(v, dst); break;
        case VoxelType::UInt16: storeAscii<uint16_t>(v, dst); break;
        case VoxelType::Int16: storeAscii<int16_t>(v, dst); break;
        case VoxelType::Float32: storeAscii<float>(v, dst); break;
        case VoxelType::Float64: storeAscii<double>(v, dst); break;
        }
        ++n;
        p = next;
    }
    if (n != count)
        throw IoError(path, "ascii data: found " + std::to_string(n) + " values, expected " + std::to_string(count));
    return out;
}

}  // namespace

NrrdVolume readNrrd(const std::string& path, FileAccess access)
{
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw IoError(path, "no such file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path, "cannot open for reading");

    // --- header ----------------------------------------------------------------------
    Header h(path);
    bool sawBlankLine = false;
    h.parse(in, sawBlankLine);
    if (in.bad()) throw IoError(path, "read failed");
    const std::streamoff attachedOffset = sawBlankLine ? std::streamoff(in.tellg()) : std::streamoff(-1);

    NrrdVolume vol;
    vol.files.push_back(path);
    RawGrid& grid = vol.grid;

    const Field& typeField = h.require("type");
    if (!parseNrrdType(typeField.value, grid.type))
        h.fail(typeField, "type",
               "\"" + typeField.value + "\" is not supported; ibatm reads uchar/uint8, ushort/uint16, "
               "short/int16, float and double (any NRRD spelling of these)");

    const Field& dimField = h.require("dimension");
    const int64_t dimension = h.parseInt(dimField, "dimension", dimField.value);
    if (dimension != 3 && dimension != 4)
        h.fail(dimField, "dimension", "must be 3 (or 4 with a leading axis of size 1), found " + dimField.value);
    // A 4-D file whose first axis has size 1 is a scalar volume with a vestigial axis.
    const size_t skipAxis = dimension == 4 ? 1 : 0;

    const Field& sizesField = h.require("sizes");
    const auto sizeWords = splitWords(sizesField.value);
    if (int64_t(sizeWords.size()) != dimension)
        h.fail(sizesField, "sizes", "expected " + std::to_string(dimension) + " sizes, found \"" + sizesField.value + "\"");
    if (skipAxis && h.parseInt(sizesField, "sizes", sizeWords[0]) != 1)
        h.fail(sizesField, "sizes", "a 4-D volume must have size 1 along its first axis, found \"" + sizesField.value + "\"");
    for (int a = 0; a < 3; ++a) {
        grid.dims[a] = h.parseInt(sizesField, "sizes", sizeWords[skipAxis + a]);
        if (grid.dims[a] <= 0) h.fail(sizesField, "sizes", "sizes must be positive, found \"" + sizesField.value + "\"");
    }
    const uint64_t dataBytes = rawDataBytes(path, grid.dims, grid.type);

    if (const Field* f = h.find("spacings")) {
        const auto words = splitWords(f->value);
        if (int64_t(words.size()) != dimension)
            h.fail(*f, "spacings", "expected " + std::to_string(dimension) + " values, found \"" + f->value + "\"");
        for (int a = 0; a < 3; ++a) {
            const double s = h.parseDouble(*f, "spacings", words[skipAxis + a]);
            if (!(std::isfinite(s) && s != 0))
                h.fail(*f, "spacings", "spatial spacings must be finite and non-zero, found \"" + f->value + "\"");
            grid.spacing[a] = std::abs(s);
        }
        vol.hasSpacing = true;
    }
    if (const Field* f = h.find("space directions")) {
        const auto vecs = h.splitVectors(f->value);
        if (int64_t(vecs.size()) != dimension)
            h.fail(*f, "space directions", "expected " + std::to_string(dimension) + " entries, found \"" + f->value + "\"");
        bool diagonal = true;
        for (int a = 0; a < 3; ++a) {
            const auto v = h.parseVector(*f, "space directions", vecs[skipAxis + a]);
            const double norm = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            if (!(norm > 0)) h.fail(*f, "space directions", "axis " + std::to_string(a) + " has a zero vector");
            for (int b = 0; b < 3; ++b)
                if (b != a && std::abs(v[b]) > 1e-9 * norm) diagonal = false;
            grid.spacing[a] = norm;
        }
        if (!diagonal)
            vol.note = "space directions are not axis-aligned: spacing = their lengths, rotation ignored";
        vol.hasSpacing = true;
    }
    if (const Field* f = h.find("space origin")) {
        grid.origin = h.parseVector(*f, "space origin", f->value);
        vol.hasOrigin = true;
    }

    Encoding encoding = Encoding::Raw;
    {
        const Field& f = h.require("encoding");
        if (f.value == "raw") encoding = Encoding::Raw;
        else if (f.value == "gzip" || f.value == "gz") encoding = Encoding::Gzip;
        else if (f.value == "ascii" || f.value == "text" || f.value == "txt") encoding = Encoding::Ascii;
        else
            h.fail(f, "encoding", "\"" + f.value + "\" is not supported; expected raw, gzip (gz) or ascii (text, txt)");
    }

    bool bigEndian = false;
    if (const Field* f = h.find("endian")) {
        if (f->value == "big") bigEndian = true;
        else if (f->value != "little") h.fail(*f, "endian", "expected little or big, found \"" + f->value + "\"");
    } else if (encoding != Encoding::Ascii && voxelTypeSize(grid.type) > 1) {
        throw IoError(path, "missing field \"endian\", which NRRD requires for multi-byte binary data");
    }

    int64_t lineSkip = 0, byteSkip = 0;
    if (const Field* f = h.find("line skip", "lineskip")) {
        lineSkip = h.parseInt(*f, "line skip", f->value);
        if (lineSkip < 0) h.fail(*f, "line skip", "must be >= 0, found " + f->value);
    }
    if (const Field* f = h.find("byte skip", "byteskip")) {
        byteSkip = h.parseInt(*f, "byte skip", f->value);
        if (byteSkip < -1) h.fail(*f, "byte skip", "must be >= -1, found " + f->value);
        if (byteSkip == -1 && encoding != Encoding::Raw)
            h.fail(*f, "byte skip", "-1 (data at the end of the file) needs raw encoding");
    }

    // --- data sources: the attached data, one detached file, or a LIST ----------------
    struct Source {
        std::string file;
        std::streamoff offset;
    };
    std::vector<Source> sources;
    const fs::path headerDir = fs::path(path).parent_path();
    auto resolve = [&](const std::string& name) {
        const fs::path p(name);
        return (p.is_absolute() ? p : headerDir / p).string();
    };
    if (const Field* f = h.find("data file", "datafile")) {
        const auto words = splitWords(f->value);
        if (!words.empty() && words[0] == "LIST") {
            if (words.size() > 1 && words[1] != "2")
                h.fail(*f, "data file", "LIST with sub-dimension " + words[1] + " is not supported (only 2: one file per z slice)");
            if (h.listFiles().empty()) h.fail(*f, "data file", "LIST names no files");
            for (const auto& name : h.listFiles()) sources.push_back({resolve(name), 0});
        } else if (words.size() >= 4 && f->value.find('%') != std::string::npos) {
            h.fail(*f, "data file", "the printf-style file list form is not supported; use LIST");
        } else {
            sources.push_back({resolve(f->value), 0});
        }
    } else {
        if (attachedOffset < 0)
            throw IoError(path, "no data: the header has no \"data file\" field and no blank line before attached data");
        sources.push_back({path, attachedOffset});
    }
    if (dataBytes % sources.size() != 0 ||
        (sources.size() > 1 && uint64_t(grid.dims[2]) != sources.size()))
        throw IoError(path, "data file LIST names " + std::to_string(sources.size()) +
                                " files, but there are " + std::to_string(grid.dims[2]) + " z slices");
    const uint64_t share = dataBytes / sources.size();
    const uint64_t shareVoxels = share / voxelTypeSize(grid.type);

    // --- read and decode each source into its share of the grid -----------------------
    // One raw file in host order is used in place; everything else is decoded into memory.
    const bool mapped = access == FileAccess::Map && encoding == Encoding::Raw && sources.size() == 1 &&
                        isHostOrder(voxelTypeSize(grid.type), bigEndian);
    if (!mapped) grid.data.resizeUninitialised(size_t(dataBytes));  // every source writes its share
    for (size_t si = 0; si < sources.size(); ++si) {
        const Source& src = sources[si];
        if (src.file != path) {
            if (!fs::is_regular_file(src.file, ec))
                throw IoError(src.file, "data file named by " + path + " does not exist");
            vol.files.push_back(src.file);
        }
        std::ifstream data(src.file, std::ios::binary);
        if (!data) throw IoError(src.file, "cannot open for reading");
        data.seekg(src.offset);
        skipLines(data, lineSkip, src.file);
        std::byte* dst = mapped ? nullptr : grid.data.data() + si * share;
        if (encoding == Encoding::Raw) {
            const uint64_t fileSize = fs::file_size(src.file, ec);
            const uint64_t start = uint64_t(std::streamoff(data.tellg()));
            const uint64_t available = fileSize - start;
            uint64_t skip = uint64_t(byteSkip);
            if (byteSkip == -1) {
                if (available < share)
                    throw IoError(src.file, "data is truncated: expected " + std::to_string(share) +
                                                " bytes, found " + std::to_string(available));
                skip = available - share;  // -1: the data is the last bytes of the file
            }
            if (available != skip + share)
                throw IoError(src.file, std::string(available < skip + share ? "data is truncated" : "data is larger than described") +
                                            ": expected " + std::to_string(skip + share) + " bytes after the header, found " +
                                            std::to_string(available));
            if (mapped && (start + skip) % voxelTypeSize(grid.type) == 0) {
                grid.data = mapFileBytes(src.file, start + skip, share);
                continue;
            }
            if (mapped) {  // data not aligned to its voxels: read into owned memory after all
                grid.data.resizeUninitialised(size_t(dataBytes));
                dst = grid.data.data();
            }
            readFileRange(src.file, start + skip, share, dst);
        } else {
            const auto bytes = readRest(data, src.file);
            if (encoding == Encoding::Gzip) {
                // NRRD applies byte skip to the decompressed data.
                const auto raw = inflateExact(bytes, uint64_t(byteSkip) + share, src.file);
                std::memcpy(dst, raw.data() + byteSkip, size_t(share));
            } else {
                if (uint64_t(byteSkip) > bytes.size())
                    throw IoError(src.file, "byte skip " + std::to_string(byteSkip) + " is past the end of the data");
                const std::vector<unsigned char> text(bytes.begin() + byteSkip, bytes.end());
                const auto values = parseAscii(text, shareVoxels, grid.type, src.file);
                std::memcpy(dst, values.data(), size_t(share));
            }
        }
    }
    if (encoding != Encoding::Ascii) toHostOrder(grid.data, voxelTypeSize(grid.type), bigEndian);
    return vol;
}

}  // namespace ibatm
