// Montage layout (experiments/montage.h): rows like the paper's figures, grid headers,
// nothing overlapping, everything on the page; and the drawn page has that size.
#include "experiments/montage.h"

#include <gtest/gtest.h>

#include <random>

namespace ibatm {
namespace {

bool overlap(const Rect& a, const Rect& b)
{
    return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

bool inside(const Rect& r, const MontageLayout& L)
{
    return r.x >= 0 && r.y >= 0 && r.x + r.w <= L.width && r.y + r.h <= L.height;
}

void expectClean(const MontageLayout& L)
{
    std::vector<Rect> all = L.panels;
    all.insert(all.end(), L.captions.begin(), L.captions.end());
    all.insert(all.end(), L.columnHeaders.begin(), L.columnHeaders.end());
    all.insert(all.end(), L.rowHeaders.begin(), L.rowHeaders.end());
    if (L.title.h > 0) all.push_back(L.title);
    if (L.note.h > 0) all.push_back(L.note);
    for (size_t i = 0; i < all.size(); ++i) {
        EXPECT_TRUE(inside(all[i], L)) << "rect " << i;
        for (size_t j = i + 1; j < all.size(); ++j) {
            if (all[i].h > 0 && all[j].h > 0) {
                EXPECT_FALSE(overlap(all[i], all[j])) << i << " vs " << j;
            }
        }
    }
}

TEST(Montage, FivePanelsSitInOneRowLikeFigure1)
{
    MontageOptions o;
    o.title = "Figure 1";
    const MontageLayout L = layoutMontage(5, 256, 256, 2, 0, o);
    EXPECT_EQ(L.columns, 5);
    EXPECT_EQ(L.rows, 1);
    for (int i = 1; i < 5; ++i) {
        EXPECT_EQ(L.panels[size_t(i)].y, L.panels[0].y);
        EXPECT_GT(L.panels[size_t(i)].x, L.panels[size_t(i - 1)].x);
    }
    EXPECT_GT(L.captions[0].y, L.panels[0].y + L.panels[0].h - 1);
    expectClean(L);
}

TEST(Montage, NinePanelsMakeThreeRowsAndColumnsAreHonoured)
{
    MontageOptions o;
    EXPECT_EQ(montageColumns(9, o), 3);
    EXPECT_EQ(montageColumns(6, o), 6);
    o.columns = 4;
    EXPECT_EQ(montageColumns(9, o), 4);
    o.note = "data missing";
    const MontageLayout L = layoutMontage(9, 128, 96, 1, 2, o);
    EXPECT_EQ(L.rows, 3);
    EXPECT_EQ(L.panels[4].y, L.panels[5].y);  // row-major
    EXPECT_GT(L.panels[8].y, L.panels[3].y);
    EXPECT_GT(L.note.y, L.captions[8].y);
    expectClean(L);
}

TEST(Montage, GridLayoutHasOneHeaderPerValue)
{
    MontageOptions o;
    o.columnHeaders = {"0", "0.5", "1"};
    o.rowHeaders = {"3", "1.5", "0"};
    const MontageLayout L = layoutMontage(9, 100, 100, 0, 0, o);
    EXPECT_EQ(L.columns, 3);
    EXPECT_EQ(L.rows, 3);
    ASSERT_EQ(L.columnHeaders.size(), 3u);
    ASSERT_EQ(L.rowHeaders.size(), 3u);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(L.columnHeaders[size_t(c)].x, L.panels[size_t(c)].x);
    for (int r = 0; r < 3; ++r) EXPECT_EQ(L.rowHeaders[size_t(r)].y, L.panels[size_t(3 * r)].y);
    expectClean(L);
}

TEST(Montage, LettersFollowThePaper)
{
    EXPECT_EQ(panelLetter(0), "A");
    EXPECT_EQ(panelLetter(8), "I");
    EXPECT_EQ(panelLetter(25), "Z");
    EXPECT_EQ(panelLetter(26), "AA");
}

TEST(Montage, DrawnPageMatchesTheLayoutAndKeepsThePanels)
{
    std::vector<MontagePanel> panels;
    for (int i = 0; i < 3; ++i) panels.push_back({Image(40, 30, 3, 0.25f * float(i + 1)), panelLetter(i), "", Image()});
    MontageOptions o;
    o.panelWidth = 80;
    const Image page = renderMontage(panels, o);
    const MontageLayout L = layoutMontage(3, 80, 60, 0, 0, o);
    EXPECT_EQ(page.width, L.width);
    EXPECT_EQ(page.height, L.height);
    // The centre of panel C is its (scaled) grey, away from the letter in its corner.
    const Rect& c = L.panels[2];
    EXPECT_NEAR(page.at(c.x + c.w / 2, c.y + c.h - 5, 0), 0.75f, 1e-3f);
    EXPECT_EQ(page.at(1, 1, 0), 1.0f);  // white page
}

TEST(Montage, PanelsScaledBeforehandGiveTheSamePage)
{
    // A run's writers scale each panel while it renders (montagePanelImage); pasted, they
    // give the page renderMontage draws from the images, pixel for pixel. A thumbnail of
    // another size is not used.
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    std::vector<MontagePanel> plain, scaled;
    for (int i = 0; i < 4; ++i) {
        Image img(40, 30, 3);
        for (float& v : img.pixels) v = unit(rng);
        plain.push_back({img, panelLetter(i), "", Image()});
        scaled.push_back({img, panelLetter(i), "", montagePanelImage(img, i == 3 ? 20 : 24)});
    }
    MontageOptions o;
    o.panelWidth = 24;
    const Image a = renderMontage(plain, o), b = renderMontage(scaled, o);
    EXPECT_EQ(scaled[0].thumbnail.width, 24);
    EXPECT_EQ(scaled[0].thumbnail.height, 18);
    EXPECT_EQ(a.pixels, b.pixels);
    EXPECT_EQ(montagePanelImage(Image(), 24).width, 0);
    EXPECT_EQ(montagePanelImage(plain[0].image, 0).width, 40);  // 0: the image's own width
}

TEST(Montage, TextIsDrawnThroughTheOpenImageIoModule)
{
    if (montageFont(false).empty()) GTEST_SKIP() << "no DejaVu Sans (fonts-dejavu-core)";
    std::vector<MontagePanel> panels;
    for (int i = 0; i < 2; ++i) panels.push_back({Image(60, 40, 3, 0.0f), panelLetter(i), "cap" + std::to_string(i), Image()});
    MontageOptions o;
    o.title = "A title";
    std::string warning = "unset";
    const Image page = renderMontage(panels, o, &warning);
    EXPECT_EQ(warning, "");
    const MontageLayout L = layoutMontage(2, 60, 40, 1, 0, o);
    ASSERT_EQ(page.width, L.width);
    ASSERT_EQ(page.height, L.height);
    // Black text on the white page under each panel and in the title; a white letter on
    // each black panel.
    auto darkPixels = [&](const Rect& r) {
        int n = 0;
        for (int y = r.y; y < r.y + r.h; ++y)
            for (int x = r.x; x < r.x + r.w; ++x) n += page.at(x, y, 0) < 0.5f;
        return n;
    };
    auto lightPixels = [&](const Rect& r) { return r.w * r.h - darkPixels(r); };
    EXPECT_GT(darkPixels(L.title), 20);
    for (int i = 0; i < 2; ++i) {
        EXPECT_GT(darkPixels(L.captions[size_t(i)]), 20) << i;
        EXPECT_GT(lightPixels(L.panels[size_t(i)]), 10) << i;
    }
}

}  // namespace
}  // namespace ibatm
