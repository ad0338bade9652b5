/// @file run_images.h
/// @brief The images of a run's renders, kept in memory for the metrics and the
///        montage instead of being read back from their files.
///
/// A display image is kept as its PNG holds it (8 bits, read back as value/255), so
/// the metrics and the montage see exactly the pixels they would read from out.png.
/// Images of renders others compare against are always kept; the rest while they fit
/// in a budget; any other is read from its files on request.
#pragma once

#include "core/flip.h"
#include "core/image.h"
#include "core/ssim.h"
#include "experiments/run/run_plan.h"

#include <condition_variable>
#include <memory>
#include <mutex>
#include <vector>

namespace ibatm {

/// The 8-bit PNG's pixels of `display` as readImage returns them: round(clamp(v, 0, 1) · 255) · (1/255), NaN as 0.
Image pngQuantized(const Image& display);

struct RenderImagePair {
    Image display;  ///< as in out.png
    Image hdr;      ///< as in out.exr (empty unless the experiment compares HDR images)

    /// FLIP's half of the compared image as a reference, computed on first use (a
    /// sweep compares every render with one reference).
    const FlipReference& flipReference(bool compareHdr) const
    {
        std::call_once(mFlipOnce, [&] { mFlip = prepareFlip(compareHdr ? hdr : display); });
        return mFlip;
    }

    /// SSIM's half of the compared image as a reference, likewise.
    const SsimReference& ssimReference(bool compareHdr) const
    {
        std::call_once(mSsimOnce, [&] { mSsim = prepareSsim(compareHdr ? hdr : display); });
        return mSsim;
    }

private:
    mutable std::once_flag mFlipOnce, mSsimOnce;
    mutable FlipReference mFlip;
    mutable SsimReference mSsim;
};

class RenderImages {
public:
    /// @param keepHdr  keep the HDR images too (the experiment compares them)
    RenderImages(const RunPlan& plan, bool keepHdr, size_t budgetBytes = size_t(1) << 30);

    /// Render `i` will be rendered in this run: get(i) waits for it.
    void expect(size_t i);
    /// Render `i` is written; its images (kept when referenced or within the budget)
    /// and its montage panel (experiments/montage.h montagePanelImage; always kept).
    void put(size_t i, const Image& display, const Image& hdr, Image thumbnail = Image());
    /// Render `i` failed: get(i) returns nullptr.
    void fail(size_t i);

    /// The images of render `i`: waits while it is expected and not done; reads its
    /// files when it was not kept. nullptr when it failed. @throw IoError on a bad file.
    std::shared_ptr<const RenderImagePair> get(size_t i);
    /// The montage panel put() was given for render `i` (empty when none).
    Image thumbnail(size_t i);

private:
    enum class State { OnDisk, Expected, Kept, Failed };
    const RunPlan& mPlan;
    bool mKeepHdr;
    size_t mBudget, mUsed = 0;
    std::mutex mMutex;
    std::condition_variable mChanged;
    std::vector<State> mState;
    std::vector<std::shared_ptr<const RenderImagePair>> mImages;
    std::vector<Image> mThumbnails;
};

}  // namespace ibatm
