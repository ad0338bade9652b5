#include "experiments/montage.h"

#include "core/oiio_on_demand.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>

namespace ibatm {

namespace {

constexpr int kMargin = 12;
constexpr int kGap = 8;

int lineHeight(int fontSize) { return int(std::lround(fontSize * 1.35)); }

int fontSizeFor(int panelW) { return std::clamp(panelW / 20, 11, 18); }

/// OpenImageIO 2.4's render_text draws bytes, not UTF-8: spell out the symbols
/// captions use, so none turns into a box.
std::string asciiText(const std::string& s)
{
    static const std::pair<const char*, const char*> kReplace[] = {
        {"×", "x"}, {"β", "beta"}, {"δ", "delta"}, {"Δ", "Delta"}, {"γ", "gamma"}, {"–", "-"},
        {"—", "-"}, {"≥", ">="}, {"≤", "<="}, {"→", "->"}, {"·", "*"}, {"é", "e"}, {"ö", "o"}};
    std::string out = s;
    for (const auto& [from, to] : kReplace)
        for (size_t p = out.find(from); p != std::string::npos; p = out.find(from, p + std::strlen(to)))
            out.replace(p, std::strlen(from), to);
    for (char& c : out)
        if (static_cast<unsigned char>(c) >= 0x80) c = '?';
    return out;
}

class TextDrawer {
public:
    TextDrawer()
        : mFont(montageFont(false)), mBold(montageFont(true))
    {
    }
    int width(const std::string& text, int size, bool bold) const
    {
        const int w = oiioTextWidth(text, size, bold ? mBold : mFont);
        // Without a font, estimate: DejaVu Sans averages about 0.55 em per character.
        return w >= 0 ? w : int(text.size() * size * 0.55);
    }
    /// Greedy word wrap to `maxW` pixels.
    std::vector<std::string> wrap(const std::string& text, int size, int maxW) const
    {
        std::vector<std::string> lines;
        std::istringstream words(asciiText(text));
        std::string line;
        for (std::string w; words >> w;) {
            const std::string candidate = line.empty() ? w : line + " " + w;
            if (!line.empty() && width(candidate, size, false) > maxW) {
                lines.push_back(line);
                line = w;
            } else {
                line = candidate;
            }
        }
        if (!line.empty()) lines.push_back(line);
        return lines;
    }
    void draw(Image& dst, int x, int baseline, const std::string& text, int size, const float* colour, bool bold,
              TextAlign align = TextAlign::Left)
    {
        if (text.empty()) return;
        const std::string why = oiioDrawText(dst, x, baseline, asciiText(text), size, bold ? mBold : mFont, colour, align);
        if (!why.empty() && mWarning.empty()) mWarning = "montage text not drawn: " + why;
    }
    const std::string& warning() const { return mWarning; }

private:
    std::string mFont, mBold, mWarning;
};

void fill(Image& page, const float* colour, const Rect& r)
{
    for (int y = std::max(r.y, 0); y < std::min(r.y + r.h, page.height); ++y)
        for (int x = std::max(r.x, 0); x < std::min(r.x + r.w, page.width); ++x)
            for (int c = 0; c < 3; ++c) page.at(x, y, c) = colour[c];
}

/// Copies the RGB image @a src onto @a page with its top-left corner at (x, y), clipped.
void paste(Image& page, int x0, int y0, const Image& src)
{
    for (int y = 0; y < src.height; ++y)
        for (int x = 0; x < src.width; ++x) {
            const int px = x0 + x, py = y0 + y;
            if (px < 0 || py < 0 || px >= page.width || py >= page.height) continue;
            for (int c = 0; c < 3; ++c) page.at(px, py, c) = src.at(x, y, c);
        }
}

int panelHeightFor(int srcW, int srcH, int panelW) { return std::max(1, int(std::lround(double(srcH) * panelW / srcW))); }

/// The RGB image scaled to panelW × panelH.
Image panelPixels(const Image& image, int panelW, int panelH)
{
    Image rgb = toRgb(image);
    return rgb.width == panelW && rgb.height == panelH ? rgb : oiioResize(rgb, panelW, panelH);
}

}  // namespace

Image montagePanelImage(const Image& image, int panelWidth)
{
    if (image.width <= 0 || image.height <= 0) return Image();
    const int panelW = panelWidth > 0 ? panelWidth : image.width;
    return panelPixels(image, panelW, panelHeightFor(image.width, image.height, panelW));
}

std::string montageFont(bool bold)
{
    const char* kPaths[] = {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                            "/usr/share/fonts/truetype/dejavu/DejaVuSans-Bold.ttf"};
    const std::string path = kPaths[bold ? 1 : 0];
    std::error_code ec;
    return std::filesystem::exists(path, ec) ? path : std::string();
}

std::string panelLetter(int index)
{
    std::string s;
    for (int i = index + 1; i > 0; i = (i - 1) / 26) s.insert(s.begin(), char('A' + (i - 1) % 26));
    return s;
}

int montageColumns(int n, const MontageOptions& options)
{
    if (!options.columnHeaders.empty()) return int(options.columnHeaders.size());
    if (options.columns > 0) return std::min(options.columns, std::max(n, 1));
    if (n <= 6) return std::max(n, 1);
    return int(std::ceil(std::sqrt(double(n))));
}

MontageLayout layoutMontage(int n, int panelW, int panelH, int captionLines, int noteLines,
                            const MontageOptions& options)
{
    MontageLayout L;
    const bool grid = !options.columnHeaders.empty();
    L.fontSize = fontSizeFor(panelW);
    const int lineH = lineHeight(L.fontSize);
    L.columns = montageColumns(n, options);
    L.rows = grid ? int(options.rowHeaders.size()) : (n + L.columns - 1) / L.columns;
    const int captionH = captionLines > 0 ? captionLines * lineH + 4 : 0;
    const int rowHeaderW = grid ? 5 * L.fontSize : 0;

    int y = kMargin;
    const int contentW = (grid ? rowHeaderW + kGap : 0) + L.columns * panelW + (L.columns - 1) * kGap;
    L.width = 2 * kMargin + contentW;
    if (!options.title.empty()) {
        L.title = {kMargin, y, contentW, lineHeight(L.fontSize * 5 / 4)};
        y += L.title.h + kGap;
    }
    const int x0 = kMargin + (grid ? rowHeaderW + kGap : 0);
    if (grid) {
        L.axisLabel = {kMargin, y, contentW, lineH};
        y += lineH;
        for (int c = 0; c < L.columns; ++c) L.columnHeaders.push_back({x0 + c * (panelW + kGap), y, panelW, lineH});
        y += lineH;
    }
    for (int i = 0; i < n; ++i) {
        const int r = i / L.columns, c = i % L.columns;
        const int py = y + r * (panelH + captionH + kGap);
        L.panels.push_back({x0 + c * (panelW + kGap), py, panelW, panelH});
        L.captions.push_back({x0 + c * (panelW + kGap), py + panelH + 2, panelW, captionH > 0 ? captionH - 2 : 0});
    }
    for (int r = 0; grid && r < L.rows; ++r)
        L.rowHeaders.push_back({kMargin, y + r * (panelH + captionH + kGap), rowHeaderW, panelH});
    y += L.rows * (panelH + captionH) + std::max(0, L.rows - 1) * kGap;
    if (noteLines > 0) {
        y += kGap;
        L.note = {kMargin, y, contentW, noteLines * lineH};
        y += L.note.h;
    }
    L.height = y + kMargin;
    return L;
}

Image renderMontage(const std::vector<MontagePanel>& panels, const MontageOptions& options, std::string* warning)
{
    // --- panel size: the first non-empty panel's aspect at the requested width ---------
    int srcW = 0, srcH = 0;
    for (const auto& p : panels)
        if (p.image.width > 0) {
            srcW = p.image.width, srcH = p.image.height;
            break;
        }
    if (srcW == 0) srcW = srcH = std::max(options.panelWidth, 64);
    const int panelW = options.panelWidth > 0 ? options.panelWidth : srcW;
    const int panelH = panelHeightFor(srcW, srcH, panelW);

    // --- captions and note, wrapped, decide the layout ---------------------------------
    TextDrawer text;
    const int fontSize = fontSizeFor(panelW);
    std::vector<std::vector<std::string>> captions;
    int captionLines = 0;
    for (const auto& p : panels) {
        captions.push_back(text.wrap(p.caption, fontSize, panelW - 4));
        captionLines = std::max(captionLines, int(captions.back().size()));
    }
    const int n = int(panels.size());
    const int contentW = layoutMontage(n, panelW, panelH, 0, 0, options).width - 2 * kMargin;
    const auto noteLines = text.wrap(options.note, fontSize, contentW);
    const MontageLayout L = layoutMontage(n, panelW, panelH, captionLines, int(noteLines.size()), options);

    const float white[3] = {1, 1, 1}, black[3] = {0, 0, 0}, red[3] = {0.75f, 0, 0}, grey[3] = {0.85f, 0.85f, 0.85f};
    Image page(L.width, L.height, 3, 1.0f);
    const int lineH = lineHeight(L.fontSize);
    using Align = TextAlign;

    // --- panels, letters, captions -----------------------------------------------------
    for (int i = 0; i < n; ++i) {
        const Rect& r = L.panels[size_t(i)];
        const MontagePanel& p = panels[size_t(i)];
        if (p.image.width > 0 && p.thumbnail.width == panelW && p.thumbnail.height == panelH) {
            paste(page, r.x, r.y, p.thumbnail);
        } else if (p.image.width > 0) {
            paste(page, r.x, r.y, panelPixels(p.image, panelW, panelH));
        } else {
            fill(page, grey, r);
        }
        const int letterSize = std::clamp(panelW / 9, 14, 40);
        text.draw(page, r.x + letterSize / 3, r.y + letterSize * 6 / 5, p.letter, letterSize, white, true);
        const Rect& c = L.captions[size_t(i)];
        for (size_t k = 0; k < captions[size_t(i)].size(); ++k)
            text.draw(page, c.x + c.w / 2, c.y + int(k + 1) * lineH - lineH / 4, captions[size_t(i)][k], L.fontSize,
                      black, false, Align::Centre);
    }

    // --- title, grid headers, note -----------------------------------------------------
    if (!options.title.empty())
        text.draw(page, L.title.x, L.title.y + L.title.h * 3 / 4, options.title, L.fontSize * 5 / 4, black, true);
    if (!L.columnHeaders.empty()) {
        text.draw(page, L.axisLabel.x, L.axisLabel.y + lineH * 3 / 4,
                  "columns: " + options.xLabel + "    rows: " + options.yLabel, L.fontSize, black, false);
        for (size_t c = 0; c < L.columnHeaders.size(); ++c) {
            const Rect& h = L.columnHeaders[c];
            text.draw(page, h.x + h.w / 2, h.y + lineH * 3 / 4, options.columnHeaders[c], L.fontSize, black, true,
                      Align::Centre);
        }
        for (size_t r = 0; r < L.rowHeaders.size(); ++r) {
            const Rect& h = L.rowHeaders[r];
            text.draw(page, h.x + h.w - 4, h.y + h.h / 2 + L.fontSize / 3, options.rowHeaders[r], L.fontSize, black,
                      true, Align::Right);
        }
    }
    for (size_t k = 0; k < noteLines.size(); ++k)
        text.draw(page, L.note.x, L.note.y + int(k + 1) * lineH - lineH / 4, noteLines[k], L.fontSize, red, false);

    if (warning) *warning = text.warning();
    return page;
}

}  // namespace ibatm
