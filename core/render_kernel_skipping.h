/// @file render_kernel_skipping.h
/// @brief RayKernel's empty-space skipping (MODEL.md §8): the walk through the macro
/// cells, each crossed in closed form where the mode and every active measure can; the
/// empty ends of a ray crossed at once; and the bounds on the rest of a ray that make
/// early termination exact once every measure saturates.
///
/// Part of render_kernel.h, which includes it after the class.
#pragma once

#include "core/render_kernel.h"

namespace ibatm {

/// Skips what ray r can from its next sample on: its empty end, else the walk's cells.
template <class Sampler>
inline void RayKernel<Sampler>::skipAhead(int r)
{
    const RayState& st = mRayState[r];
    if (mSkipEmptyEnds && st.next >= st.emptyFrom && st.next < st.end) skipTrailingEmpty(r);
    if (mWalk) skipEmpty(r);
}

/// Skips, from the ray's next sample on, every macro cell whose samples the mode and
/// each active measure can cross in closed form.
template <class Sampler>
inline void RayKernel<Sampler>::skipEmpty(int r)
{
    RayState& st = mRayState[r];
    for (bool first = true; st.next < st.end; first = false) {
        float p[3];
        st.walk.at.position(st.next, p);
        // dvr and ibatm skip only transparent cells: a ray in another does not walk.
        if (first && mWalkTransparentOnly && !mCells->at(p)) return;
        // The widest cell first (wide empty space), each coarse cell tried once as the
        // ray enters it; then the fine cell, tried again after every segment.
        bool crossed = false;
        for (int level = MacroGrid::kLevels - 1; level >= 0 && !crossed; --level) {
            if (level > 0 && st.next <= st.failedTo[level]) continue;
            int64_t cell[3];
            const int64_t last = lastInCell(st.walk, st.next, p, level, cell);
            const SkipCells::Cell& c = mCells->cell(level, cell[0], cell[1], cell[2]);
            crossed = tryCross(r, c, last);
            if (!crossed) st.failedTo[level] = last;
        }
        if (!crossed) return;
    }
}

// ibatm with measures: outside the box of the cells that are not empty every sample
// has s = 0, g = 0 and opacity 0, so a ray's samples before the box, and after it,
// are crossed at once where every measure can cross them, instead of cell by cell
// (on the chest CT the walk takes a fifth of the render).
template <class Sampler>
inline void RayKernel<Sampler>::skipLeadingEmpty(int r)
{
    RayState& st = mRayState[r];
    int64_t first = 0;
    mCells->clip(*mRays[r], SkipCells::Keep::NotEmpty, first, st.emptyFrom);
    if (first > 0 && cross(r, emptySpan(0, first, true), true)) st.next = first;
}

template <class Sampler>
inline void RayKernel<Sampler>::skipTrailingEmpty(int r)
{
    RayState& st = mRayState[r];
    if (cross(r, emptySpan(st.next, st.end - st.next, st.alpha == 0.0f), true)) st.next = st.end;
}

template <class Sampler>
inline SkipSpan RayKernel<Sampler>::emptySpan(int64_t first, int64_t count, bool alphaZero)
{
    SkipSpan span;
    span.first = first;
    span.count = count;
    span.sMin = span.sMax = span.gMax = 0.0f;
    span.alphaZero = alphaZero;
    return span;
}

/// Crosses samples next … last of ray r (all in the cell) in closed form when its
/// mode and measures can.
template <class Sampler>
inline bool RayKernel<Sampler>::tryCross(int r, const SkipCells::Cell& cell, int64_t last)
{
    RayState& st = mRayState[r];
    SkipSpan span;
    span.first = st.next;
    span.count = last - st.next + 1;
    span.sMin = cell.range.sMin, span.sMax = cell.range.sMax, span.gMax = cell.range.gMax;
    span.alphaZero = st.alpha == 0.0f;
    if (!cross(r, span, cell.transparent)) return false;
    st.next = last + 1;
    return true;
}

/// The macro cell (at a level) of sample k, at position p, and the last sample of the
/// ray in it. In float: a sample that a rounding puts in the next cell, or a last
/// sample a rounding past the cell's face, is harmless, as the cells' ranges include
/// a one-voxel apron (the rounding is ~1e-7 of the distance, ~3e-5 voxel at 256).
template <class Sampler>
inline int64_t RayKernel<Sampler>::lastInCell(const Walk& w, int64_t k, const float p[3], int level,
                                               int64_t cell[3]) const
{
    const float size = float(MacroGrid::cellSize(level)), perCell = 1.0f / size;  // powers of 2: exact
    const auto& n = mCells->counts(level);
    float exit = std::numeric_limits<float>::infinity();
    for (int a = 0; a < 3; ++a) {
        cell[a] = std::clamp<int64_t>(int64_t(std::floor(p[a] * perCell)), 0, n[a] - 1);
        if (w.at.step[a] == 0.0f) continue;
        const float face = float(w.at.step[a] > 0.0f ? cell[a] + 1 : cell[a]) * size;
        exit = std::min(exit, (face - w.at.base[a]) * w.perStep[a]);
    }
    if (exit >= float(w.lastSample)) return w.lastSample;
    if (!(exit > float(k))) return k;  // behind the sample (a rounding), or NaN from a tiny step
    return std::max(int64_t(std::floor(exit)), k);
}

/// Advances ray r's state over the span if that is exact in its mode.
/// @param transparent  every sample of the span has opacity 0.
template <class Sampler>
inline bool RayKernel<Sampler>::cross(int r, const SkipSpan& span, bool transparent)
{
    RayState& st = mRayState[r];
    const bool constant = span.sMin == span.sMax;
    switch (mSettings.compositing.mode) {
    case Mode::Dvr: return transparent;
    case Mode::Ibatm: {
        if (!transparent) return false;
        for (size_t m = 0; m < mMeasures.size(); ++m) {
            mTrial[m] = state(m, r);
            if (!mMeasures[m]->skip(span, mTrial[m])) return false;
        }
        for (size_t m = 0; m < mMeasures.size(); ++m) state(m, r) = mTrial[m];
        return true;
    }
    case Mode::Mip:
        if (span.sMax <= st.best) return true;
        if (!constant) return false;
        st.best = span.sMax;
        return true;
    case Mode::Minip:
        if (span.sMin >= st.best) return true;
        if (!constant) return false;
        st.best = span.sMin;
        return true;
    case Mode::Mgmp: return span.gMax <= st.gMax;
    case Mode::Average: {
        if (!constant) return false;
        // n equal floats summed one by one in double are exactly n times the float.
        float rgb[3];
        tfColour(span.sMin, rgb);
        for (int k = 0; k < 3; ++k) st.sum[k] += double(span.count) * double(rgb[k]);
        return true;
    }
    default: return false;  // mida, attenuated_mip: every sample counts
    }
}

/// Early termination is exact for ray r once no measure can produce a δ again: the
/// voxel maxima over the cells the rest of the ray crosses bound its samples (up to
/// one float rounding of the interpolation, MODEL.md §8).
template <class Sampler>
inline bool RayKernel<Sampler>::saturated(int r)
{
    RayState& st = mRayState[r];
    if (st.sUpper < 0.0f) {
        // Walked once per ray: later samples are a subset, so these bounds stay valid.
        st.sUpper = st.gUpper = 0.0f;
        for (int64_t k = st.next; k <= st.walk.lastSample;) {
            int64_t cell[3];
            float p[3];
            st.walk.at.position(k, p);
            // 32-voxel cells: looser bounds than fine ones, but a sixty-fourth of the
            // cells to look up, which measured faster on CT (results/bench).
            const int64_t last = lastInCell(st.walk, k, p, 2, cell);
            const MacroGrid::Range& range = mMacro->range(2, cell[0], cell[1], cell[2]);
            st.sUpper = std::max(st.sUpper, range.sMax);
            st.gUpper = std::max(st.gUpper, std::min(range.gMax, 1.0f));  // g is clamped to 1
            k = last + 1;
        }
    }
    for (size_t m = 0; m < mMeasures.size(); ++m)
        if (!mMeasures[m]->saturated(state(m, r), st.sUpper, st.gUpper)) return false;
    return true;
}

}  // namespace ibatm
