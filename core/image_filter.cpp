#include "core/image_filter.h"

#include "core/errors.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>


namespace ibatm {

namespace {

/// Maps an index outside [0, n) into it according to @a border.
int borderIndex(int i, int n, Border border)
{
    if (i >= 0 && i < n) return i;
    if (border == Border::Replicate) return std::clamp(i, 0, n - 1);
    // Symmetric reflection has period 2n: 0..n-1 then n-1..0.
    const int period = 2 * n;
    int m = i % period;
    if (m < 0) m += period;
    return m < n ? m : period - 1 - m;
}

/// One 1D pass along x (alongX) or y, parallel over rows. Each output is
/// sum_j k[j] * in(x + j - r), summed in j order from 0.0 (this file is compiled without
/// FMA contraction); the loops run j outer and x inner, over a border-padded row or
/// over whole rows, so the compiler vectorises along x without changing that order.
Plane correlate1d(const Plane& in, const std::vector<double>& kernel, bool alongX,
                  Border border)
{
    if (kernel.size() % 2 != 1) throw ValueError("filter kernel must have odd length");
    const int r = static_cast<int>(kernel.size() / 2);
    const int taps = 2 * r + 1;
    const int w = in.width;
    const int h = in.height;
    Plane out(w, h);  // zero: each sum starts at 0.0
    tbb::parallel_for(
        tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& rows) {
            std::vector<double> padded(alongX ? static_cast<std::size_t>(w) + 2 * r : 0);
            std::vector<const double*> src(alongX ? 0 : taps);
            for (int y = rows.begin(); y != rows.end(); ++y) {
                double* o = out.values.data() + static_cast<std::size_t>(y) * w;
                if (alongX) {
                    const double* row = in.values.data() + static_cast<std::size_t>(y) * w;
                    for (int i = 0; i < w + 2 * r; ++i)
                        padded[i] = row[borderIndex(i - r, w, border)];
                    for (int j = 0; j < taps; ++j) {
                        const double k = kernel[j];
                        const double* p = padded.data() + j;
                        for (int x = 0; x < w; ++x) o[x] += k * p[x];
                    }
                } else {
                    for (int j = 0; j < taps; ++j)
                        src[j] = in.values.data() +
                                 static_cast<std::size_t>(borderIndex(y + j - r, h, border)) * w;
                    for (int j = 0; j < taps; ++j) {
                        const double k = kernel[j];
                        const double* p = src[j];
                        for (int x = 0; x < w; ++x) o[x] += k * p[x];
                    }
                }
            }
        });
    return out;
}

}  // namespace

Plane planeOf(const Image& img, int c)
{
    Plane p(img.width, img.height);
    for (int y = 0; y < img.height; ++y) {
        for (int x = 0; x < img.width; ++x) p.at(x, y) = img.at(x, y, c);
    }
    return p;
}

Plane correlateSeparable(const Plane& in, const std::vector<double>& kernelX,
                         const std::vector<double>& kernelY, Border border)
{
    return correlate1d(correlate1d(in, kernelY, false, border), kernelX, true, border);
}

std::vector<double> gaussianKernel(double sigma, int radius)
{
    std::vector<double> k(2 * radius + 1);
    const double a = -0.5 / (sigma * sigma);  // scipy's operation order, for equal bits
    double sum = 0.0;
    for (int i = -radius; i <= radius; ++i) {
        k[i + radius] = std::exp(a * (i * i));
        sum += k[i + radius];
    }
    for (double& v : k) v /= sum;
    return k;
}

double croppedMean(const Plane& p, int crop)
{
    const int x0 = crop, x1 = p.width - crop, y0 = crop, y1 = p.height - crop;
    if (x1 <= x0 || y1 <= y0) throw ValueError("image too small for the metric's window");
    std::vector<double> rowSums(y1 - y0);
    tbb::parallel_for(y0, y1, [&](int y) {
        double s = 0.0;
        for (int x = x0; x < x1; ++x) s += p.at(x, y);
        rowSums[y - y0] = s;
    });
    double total = 0.0;
    for (double s : rowSums) total += s;
    return total / (static_cast<double>(x1 - x0) * (y1 - y0));
}

}  // namespace ibatm
