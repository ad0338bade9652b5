/// @file sequence_report.cpp
/// @brief Turntable sequences: flicker, videos and previews (sequence_report.h).
#include "experiments/claims/sequence_report.h"

#include "core/errors.h"
#include "core/image_io.h"
#include "core/param_dict.h"
#include "experiments/stats_file.h"
#include "experiments/sweep.h"

#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fcntl.h>
#include <limits>
#include <set>

extern char** environ;

namespace ibatm {

namespace fs = std::filesystem;

namespace {

/// Runs argv[0] (looked up on PATH) with its output discarded; "" or why it failed.
std::string runQuietly(std::vector<std::string> args)
{
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    const int rc = ::posix_spawnp(&pid, args[0].c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) return "cannot start " + args[0] + " (is it installed?)";
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return args[0] + " failed (exit " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
    return "";
}

/// Encodes `inputs` (ffmpeg input options), through the filter `first` if any, into `out`
/// (a GIF with its own palette, or H.264 by its extension) via a temporary name.
std::string encode(const std::vector<std::string>& inputs, const std::string& first, int fps, const fs::path& out)
{
    const fs::path tmp = out.parent_path() / (".tmp." + out.filename().string());
    std::vector<std::string> args = {"ffmpeg", "-y", "-loglevel", "error"};
    args.insert(args.end(), inputs.begin(), inputs.end());
    const std::string pre = first.empty() ? "" : first + ",";
    if (out.extension() == ".gif") {
        args.insert(args.end(), {"-filter_complex", pre + "split[a][b];[a]palettegen[p];[b][p]paletteuse", "-loop", "0"});
    } else {
        // H.264 wants even sizes; yuv420p plays everywhere.
        args.insert(args.end(), {"-filter_complex", pre + "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264",
                                 "-pix_fmt", "yuv420p", "-crf", "18", "-r", std::to_string(fps)});
    }
    args.push_back(tmp.string());
    if (std::string err = runQuietly(args); !err.empty()) {
        std::error_code ec;
        fs::remove(tmp, ec);
        return err + " writing " + out.filename().string();
    }
    fs::rename(tmp, out);
    return "";
}

std::string number(double v)
{
    if (!std::isfinite(v)) return "";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

}  // namespace

SequenceSpec readSequence(ParamDict& p)
{
    SequenceSpec s;
    s.enabled = true;
    if (!p.has("key")) throw p.error("key", "is required: the swept key that orders the frames");
    s.key = p.getString("key", "");
    s.video = p.getString("video", s.video);
    if (fs::path(s.video).extension() != ".mp4" || fs::path(s.video).has_parent_path())
        throw p.error("video", "expected a file name ending in .mp4");
    s.fps = p.getInt("fps", s.fps);
    if (s.fps < 1 || s.fps > 120) throw p.error("fps", "must be in [1, 120]");
    s.closed = p.getBool("closed", s.closed);
    s.normaliseBy = p.getString("normalise_by", "");
    p.checkUnused();
    return s;
}

double sequencePosition(const std::string& text, const std::string& render)
{
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v))
        throw ValueError(render + ": the sequence key's value \"" + text + "\" is not a number");
    return v;
}

std::vector<double> secondDifferences(const std::vector<Image>& frames, bool closed)
{
    const size_t n = frames.size();
    std::vector<double> out(n, std::numeric_limits<double>::quiet_NaN());
    if (n < 3) return out;
    std::vector<Image> rgb;
    for (const auto& f : frames) rgb.push_back(toRgb(f));
    for (size_t t = 1; t < n; ++t) requireSameSize(rgb[0], rgb[t]);
    for (size_t t = 0; t < n; ++t) {
        if (!closed && (t == 0 || t + 1 == n)) continue;
        const auto& prev = rgb[(t + n - 1) % n].pixels;
        const auto& cur = rgb[t].pixels;
        const auto& next = rgb[(t + 1) % n].pixels;
        double sum = 0;
        for (size_t i = 0; i < cur.size(); ++i) sum += std::abs(double(next[i]) - 2.0 * cur[i] + prev[i]);
        out[t] = cur.empty() ? 0.0 : sum / double(cur.size());
    }
    return out;
}

SequenceReport writeSequenceReport(const SequenceSpec& spec, const std::vector<SequenceFrame>& frames,
                                   const std::string& outDir)
{
    SequenceReport report;
    // The other keys that vary within a variant split it into sequences.
    std::map<std::string, std::map<std::string, std::set<std::string>>> values;  // group → key → values
    for (const auto& f : frames)
        for (const auto& [k, v] : f.others) values[f.group][k].insert(v);
    const auto conditionOf = [&](const SequenceFrame& f) {
        std::string c;
        for (const auto& [k, v] : f.others)
            if (values[f.group][k].size() > 1) c += (c.empty() ? "" : ",") + k + "=" + v;
        return c;
    };
    using Id = std::pair<std::string, std::string>;  // group, condition
    std::map<Id, std::vector<SequenceFrame>> sequences;
    std::vector<Id> order;
    for (const auto& f : frames) {
        const Id id{f.group, conditionOf(f)};
        if (!sequences.count(id)) order.push_back(id);
        sequences[id].push_back(f);
    }
    std::map<Id, std::vector<double>> raw;
    for (auto& [id, seq] : sequences) {
        std::stable_sort(seq.begin(), seq.end(), [](const auto& a, const auto& b) { return a.position < b.position; });
        std::vector<Image> images;
        for (const auto& f : seq) images.push_back(readImage(f.png));
        raw[id] = secondDifferences(images, spec.closed);
    }
    const auto mean = [](const std::vector<double>& v) {
        double sum = 0;
        int n = 0;
        for (double x : v)
            if (std::isfinite(x)) sum += x, ++n;
        return n ? sum / n : std::numeric_limits<double>::quiet_NaN();
    };
    const fs::path out(outDir);
    const std::string stem = fs::path(spec.video).stem().string();
    std::string csv = "sequence,variant,condition,frames,mean_flicker_raw,mean_flicker,max_flicker,video,preview\n";
    for (const Id& id : order) {
        const auto& seq = sequences[id];
        const auto& r = raw[id];
        SequenceSummary s;
        s.group = id.first;
        s.condition = id.second;
        s.name = sanitizeName(stem + (s.group.empty() ? "" : "_" + s.group) +
                              (s.condition.empty() ? "" : "_" + s.condition));
        s.frames = int(seq.size());
        double norm = 1.0;
        if (!spec.normaliseBy.empty()) {
            const auto it = raw.find({spec.normaliseBy, s.condition});
            norm = it == raw.end() ? NAN : mean(it->second);
            if (it == raw.end())
                report.failures.push_back("sequence " + s.name + ": normalise_by \"" + spec.normaliseBy +
                                          "\" has no frames at " + (s.condition.empty() ? "its values" : s.condition));
        }
        const bool normOk = std::isfinite(norm) && norm > 0;
        for (size_t t = 0; t < seq.size(); ++t) {
            const double f = normOk ? r[t] / norm : NAN;
            report.metrics[seq[t].render] = {{"flicker_raw", r[t]}, {"flicker", f}};
            if (std::isfinite(f)) s.maxFlicker = std::max(s.maxFlicker, f);
        }
        s.meanFlickerRaw = mean(r);
        s.meanFlicker = normOk ? s.meanFlickerRaw / norm : NAN;
        // The frames, numbered in order, as links in a scratch folder for ffmpeg.
        const fs::path scratch = out / (".frames." + s.name);
        std::error_code ec;
        fs::remove_all(scratch, ec);
        fs::create_directories(scratch);
        for (size_t t = 0; t < seq.size(); ++t) {
            char num[32];
            std::snprintf(num, sizeof num, "%05zu.png", t);
            fs::create_symlink(fs::absolute(seq[t].png), scratch / num);
        }
        const std::vector<std::string> pattern = {"-framerate", std::to_string(spec.fps), "-i",
                                                  (scratch / "%05d.png").string()};
        if (std::string err = encode(pattern, "", spec.fps, out / (s.name + ".mp4")); err.empty())
            s.video = s.name + ".mp4";
        else
            report.failures.push_back("sequence " + s.name + ": " + err);
        if (std::string err = encode(pattern, "", spec.fps, out / (s.name + ".gif")); err.empty())
            s.preview = s.name + ".gif";
        else
            report.failures.push_back("sequence " + s.name + ": " + err);
        fs::remove_all(scratch, ec);
        csv += s.name + "," + s.group + ",\"" + s.condition + "\"," + std::to_string(s.frames) + "," +
               number(s.meanFlickerRaw) + "," + number(s.meanFlicker) + "," + number(normOk ? s.maxFlicker : NAN) +
               "," + s.video + "," + s.preview + "\n";
        report.sequences.push_back(s);
    }
    writeTextAtomic((out / "sequences.csv").string(), csv);
    // Every variant side by side, one video and preview per condition.
    std::map<std::string, std::vector<std::string>> byCondition;
    for (const auto& s : report.sequences)
        if (!s.video.empty()) byCondition[s.condition].push_back((out / s.video).string());
    for (const auto& [condition, videos] : byCondition) {
        if (videos.size() < 2) continue;
        const std::string name = sanitizeName(stem + (condition.empty() ? "" : "_" + condition));
        std::vector<std::string> inputs;
        for (const auto& v : videos) inputs.insert(inputs.end(), {"-i", v});
        const std::string stack = "hstack=inputs=" + std::to_string(videos.size());
        if (std::string err = encode(inputs, stack, spec.fps, out / (name + ".mp4")); !err.empty())
            report.failures.push_back("sequence " + name + ": " + err);
        else if (std::string e2 = encode({"-i", (out / (name + ".mp4")).string()}, "", spec.fps, out / (name + ".gif"));
                 !e2.empty())
            report.failures.push_back("sequence " + name + ": " + e2);
        else
            report.sideBySide.push_back({condition, name + ".mp4", name + ".gif"});
    }
    return report;
}

}  // namespace ibatm
