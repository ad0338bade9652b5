// The reports of every run, in the order they are written.
#include "experiments/run/report.h"

namespace ibatm {

std::vector<Report> standardReports()
{
    return {{"sequences", writeSequencesReport},
            {"metrics.csv", writeMetricsCsv},
            {"plots", startPlotsReport},
            {"montage", writeMontageReport},
            {"plots_finish", finishPlotsReport},
            {"provenance", writeProvenanceReport},
            {"index.html", writeHtmlReport}};
}

}  // namespace ibatm
