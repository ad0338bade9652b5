/// @file montage.h
/// @brief The labelled montage of an experiment, laid out like the paper's figures.
///
/// Panels sit in rows on a white page, each with its letter (A, B, ...) in white in its
/// top-left corner, as in the paper, and its caption below it; a title above and, when
/// the data was missing, a red note below. A grid layout (Figure 7, the weight-space
/// ablation) replaces letters by column and row headers with the two weights' values.
///
/// Text is drawn with OpenImageIO's ImageBufAlgo::render_text (FreeType) in DejaVu Sans
/// from Debian's fonts-dejavu-core (scripts/setup.sh installs it); OpenImageIO is loaded
/// for it on the first montage (core/oiio_on_demand.h). Layout is separate from
/// drawing (layoutMontage), so its geometry is tested without fonts.
#pragma once

#include "core/image.h"

#include <string>
#include <vector>

namespace ibatm {

struct MontagePanel {
    Image image;          ///< RGB display image; empty (0 × 0) leaves the slot blank
    std::string letter;   ///< "A" (list layout) or ""
    std::string caption;  ///< wrapped to the panel width
    /// montagePanelImage(image, …) made beforehand (a run's writers make them while it
    /// renders); used when its size is the montage's panel size, else `image` is scaled.
    Image thumbnail;
};

struct MontageOptions {
    std::string title;
    std::string note;            ///< red line at the bottom ("" = none)
    int columns = 0;             ///< 0: one row up to 6 panels, else ceil(sqrt(n))
    int panelWidth = 0;          ///< 0: the first panel's width
    /// Grid layout: panels are row-major, one column per header; rows top to bottom.
    std::vector<std::string> columnHeaders, rowHeaders;
    std::string xLabel, yLabel;  ///< what the columns and rows vary
};

struct Rect {
    int x = 0, y = 0, w = 0, h = 0;
};

/// Where everything goes. Sizes in pixels.
struct MontageLayout {
    int width = 0, height = 0;
    int columns = 0, rows = 0;
    Rect title;
    std::vector<Rect> panels;    ///< row-major
    std::vector<Rect> captions;  ///< under each panel (h = 0 without captions)
    std::vector<Rect> columnHeaders, rowHeaders;
    Rect axisLabel;  ///< grid: "columns: X, rows: Y"
    Rect note;
    int fontSize = 14;
};

/// The columns `options` asks for n panels (grid: the headers' count).
int montageColumns(int n, const MontageOptions& options);

/// Computes the layout of n panels of panelW × panelH with `captionLines` lines of
/// caption under each and `noteLines` lines of note at the bottom.
MontageLayout layoutMontage(int n, int panelW, int panelH, int captionLines, int noteLines,
                            const MontageOptions& options);

/// Draws the montage. Panels are scaled to options.panelWidth (or the first panel's
/// width) keeping their aspect ratio. If no font can be loaded the text is left out
/// and `warning` says why (the montage is still written).
Image renderMontage(const std::vector<MontagePanel>& panels, const MontageOptions& options,
                    std::string* warning = nullptr);

/// What a montage whose panels are @a panelWidth wide (0: the image's width) pastes for
/// @a image when its panel size comes from this image: the RGB image scaled to that
/// width, keeping its aspect ratio.
Image montagePanelImage(const Image& image, int panelWidth);

/// The font file used for captions (the first of DejaVu Sans' Debian paths that exists,
/// or "" to let OpenImageIO search its font path).
std::string montageFont(bool bold);

/// Panel letters: A … Z, then AA, AB, ...
std::string panelLetter(int index);

}  // namespace ibatm
