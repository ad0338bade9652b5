/// @file sequence_report.h
/// @brief An experiment's renders as sequences over one key (a turntable): a video and
///        an animated preview per sequence, and the `flicker` of every frame.
///
/// @code
/// sequence:
///   key: camera.azimuth     # the swept key that orders the frames (required)
///   video: turntable.mp4    # <stem>_<variant>.mp4 and .gif per named variant (default)
///   fps: 24                 # frames a second of the video and the preview
///   closed: true            # the last frame is followed by the first (a full turn)
///   normalise_by: A         # the variant whose flicker is 1 (e.g. dvr); "" = none
/// metrics: [flicker, flicker_raw]
/// @endcode
///
/// The frames of a sequence are the renders of one named variant at one value of every
/// other swept key (e.g. each noise level), ordered by the key's value; its files are
/// named <stem>_<variant>[_<other key>=<value>...]. For frame t of display images I_t
/// (RGB in [0, 1]):
///
///     flicker_raw(t) = mean over pixels and channels of |I_{t+1} − 2 I_t + I_{t−1}|
///     flicker(t)     = flicker_raw(t) / mean over t' of flicker_raw of `normalise_by`
///                      (the sequence of that variant at the same other keys' values)
///
/// (indices modulo the frame count when closed; an open sequence's end frames have
/// none). A rotation at constant speed moves every feature at constant speed, so its
/// first difference is large but its second is small, while a feature that appears for
/// one frame and vanishes in the next gives its full contrast twice: the second
/// difference is the part of the change that smooth rotation does not explain. The
/// normalisation by DVR's turn of the same data removes what the data and the view
/// contribute to every mode alike (edges, noise moving with the volume). Videos need
/// `ffmpeg` on the PATH (H.264 in yuv420p; the preview a GIF with its own palette).
#pragma once

#include "core/image.h"

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace ibatm {

class ParamDict;

struct SequenceSpec {
    bool enabled = false;
    std::string key;
    std::string video = "turntable.mp4";
    int fps = 24;
    bool closed = true;
    std::string normaliseBy;
};

/// Reads the `sequence` map. @throw ConfigError (file:line:key).
SequenceSpec readSequence(ParamDict& p);

/// flicker_raw of every frame (NaN at an open sequence's two ends; all NaN for < 3 frames).
/// @throw ValueError when the frames differ in size.
std::vector<double> secondDifferences(const std::vector<Image>& frames, bool closed);

/// A frame's value of the key (the text a sweep set). @throw ValueError naming `render`
/// when it is not a finite number.
double sequencePosition(const std::string& text, const std::string& render);

/// One render of the experiment as a frame of a sequence.
struct SequenceFrame {
    size_t render;       ///< the caller's index of the render
    std::string group;   ///< its named variant
    double position;     ///< its value of the key
    std::map<std::string, std::string> others;  ///< the other swept keys' values
    std::string png;     ///< its display image
};

struct SequenceSummary {
    std::string group;      ///< the named variant
    std::string condition;  ///< the other keys' values that vary ("volume.noise=0.1"; "" when none)
    std::string name;       ///< <stem>_<group>[_<condition>], the files' stem
    int frames = 0;
    double meanFlickerRaw = 0, meanFlicker = 0, maxFlicker = 0;
    std::string video, preview;  ///< file names in the output folder ("" when not written)
};

/// Every variant's sequence side by side (left to right in the experiment's order).
struct SideBySide {
    std::string condition, video, preview;  ///< <stem>[_<condition>].mp4 and .gif
};

struct SequenceReport {
    std::map<size_t, std::map<std::string, double>> metrics;  ///< render → flicker, flicker_raw
    std::vector<SequenceSummary> sequences;
    std::vector<SideBySide> sideBySide;
    std::vector<std::string> failures;  ///< e.g. ffmpeg missing or failing
};

/// Computes the metrics, writes the videos and previews into `outDir` (and, where a
/// condition has several variants, all of them side by side in <stem>[_<condition>].mp4/.gif) and
/// `sequences.csv` (one row per sequence: its variant, condition, frames, mean flicker_raw,
/// mean and max flicker, the files).
SequenceReport writeSequenceReport(const SequenceSpec& spec, const std::vector<SequenceFrame>& frames,
                                   const std::string& outDir);

}  // namespace ibatm
