/// @file render_queue.h
/// @brief Finished renders on their way from the render workers to the writers: a
///        FIFO bounded by the bytes of the images it holds.
#pragma once

#include "core/renderer.h"

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>
#include <string>

namespace ibatm {

/// One render, finished or failed, with what its files need from the batch and volume.
struct RenderedItem {
    size_t render = 0;   ///< index into RunPlan::renders
    RenderResult result;
    std::string error;   ///< non-empty: the render failed
    int batch = 0, batchSize = 0;
    double batchMs = 0;
    std::string volumeYaml, datasetSource, datasetChecksum;
};

class RenderQueue {
public:
    explicit RenderQueue(size_t maxBytes) : mMaxBytes(maxBytes) {}

    /// Waits while the queue holds images and this one would pass the bound.
    void push(RenderedItem item)
    {
        const size_t bytes = bytesOf(item);
        std::unique_lock lock(mMutex);
        mRoom.wait(lock, [&] { return mBytes == 0 || mBytes + bytes <= mMaxBytes; });
        mBytes += bytes;
        mItems.push_back(std::move(item));
        mReady.notify_one();
    }
    /// No more pushes: pop() returns nothing once the queue is empty.
    void close()
    {
        std::lock_guard lock(mMutex);
        mClosed = true;
        mReady.notify_all();
    }
    std::optional<RenderedItem> pop()
    {
        std::unique_lock lock(mMutex);
        mReady.wait(lock, [&] { return !mItems.empty() || mClosed; });
        if (mItems.empty()) return std::nullopt;
        RenderedItem item = std::move(mItems.front());
        mItems.pop_front();
        mBytes -= bytesOf(item);
        mRoom.notify_all();
        return item;
    }

private:
    static size_t bytesOf(const RenderedItem& item) { return item.result.image.pixels.size() * sizeof(float); }

    size_t mMaxBytes, mBytes = 0;
    bool mClosed = false;
    std::deque<RenderedItem> mItems;
    std::mutex mMutex;
    std::condition_variable mReady, mRoom;
};

}  // namespace ibatm
