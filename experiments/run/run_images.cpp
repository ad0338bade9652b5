#include "experiments/run/run_images.h"

#include "core/image_io.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>

namespace ibatm {

namespace {

/// Each byte as the PNG reader returns it: times 1/255 (not divided by 255).
const std::array<float, 256>& byteValues()
{
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int b = 0; b < 256; ++b) t[size_t(b)] = float(b) * (1.0f / 255.0f);
        return t;
    }();
    return table;
}

size_t bytesOf(const Image& img) { return img.pixels.size() * sizeof(float); }

}  // namespace

Image pngQuantized(const Image& display)
{
    Image q = display;
    const auto& values = byteValues();
    for (float& v : q.pixels) {
        // As the PNG writer: round(clamp(v, 0, 1) * 255), NaN as 0.
        const long b = std::isnan(v) ? 0 : std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f);
        v = values[size_t(b)];
    }
    return q;
}

RenderImages::RenderImages(const RunPlan& plan, bool keepHdr, size_t budgetBytes)
    : mPlan(plan), mKeepHdr(keepHdr), mBudget(budgetBytes), mState(plan.renders.size(), State::OnDisk),
      mImages(plan.renders.size()), mThumbnails(plan.renders.size())
{
}

void RenderImages::expect(size_t i)
{
    std::lock_guard lock(mMutex);
    mState[i] = State::Expected;
}

void RenderImages::put(size_t i, const Image& display, const Image& hdr, Image thumbnail)
{
    const size_t bytes = bytesOf(display) + (mKeepHdr ? bytesOf(hdr) : 0);
    {
        std::lock_guard lock(mMutex);
        mThumbnails[i] = std::move(thumbnail);
        if (mPlan.renders[i].referenced || mUsed + bytes <= mBudget) {
            auto pair = std::make_shared<RenderImagePair>();
            pair->display = display;
            if (mKeepHdr) pair->hdr = hdr;
            mImages[i] = std::move(pair);
            mUsed += bytes;
            mState[i] = State::Kept;
        } else {
            mState[i] = State::OnDisk;
        }
    }
    mChanged.notify_all();
}

void RenderImages::fail(size_t i)
{
    {
        std::lock_guard lock(mMutex);
        mState[i] = State::Failed;
        mImages[i].reset();
    }
    mChanged.notify_all();
}

Image RenderImages::thumbnail(size_t i)
{
    std::lock_guard lock(mMutex);
    return mThumbnails[i];
}

std::shared_ptr<const RenderImagePair> RenderImages::get(size_t i)
{
    {
        std::unique_lock lock(mMutex);
        mChanged.wait(lock, [&] { return mState[i] != State::Expected; });
        if (mState[i] == State::Failed) return nullptr;
        if (mState[i] == State::Kept) return mImages[i];
    }
    const std::filesystem::path d(mPlan.renders[i].dir);
    auto pair = std::make_shared<RenderImagePair>();
    pair->display = readImage((d / "out.png").string());
    if (mKeepHdr) pair->hdr = readImage((d / "out.exr").string());
    std::lock_guard lock(mMutex);
    if (mPlan.renders[i].referenced && mState[i] == State::OnDisk) {  // asked again for each variant
        mImages[i] = pair;
        mState[i] = State::Kept;
    }
    return pair;
}

}  // namespace ibatm
