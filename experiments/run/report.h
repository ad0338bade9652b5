/// @file report.h
/// @brief The reports of a run, written from its plan and records once the renders
///        are done: metrics.csv, montage.png, plots/, provenance.json, index.html.
///
/// A report is a function of the run's outcome; standardReports() lists them in the
/// order they are written (the plots read metrics.csv, index.html shows what the
/// others made). A new report (a turntable video, say) is one more entry: it adds
/// its files to `html` to be shown on the page.
#pragma once

#include "experiments/provenance.h"
#include "experiments/run/plot_jobs.h"
#include "experiments/run/run_executor.h"
#include "experiments/run/run_images.h"
#include "experiments/run/run_plan.h"
#include "experiments/run/run_text.h"

#include <functional>
#include <ostream>
#include <set>
#include <utility>
#include <string>
#include <vector>

namespace ibatm {

/// A part of index.html a report made: a heading and its HTML. Sections are shown by
/// rank (montage 0, sequences 1, plots 2), then in the order they were made.
struct HtmlSection {
    std::string heading;
    std::string body;
    int rank = 0;
};

struct ReportContext {
    const RunPlan& plan;
    const RunOptions& options;
    RunExecution& run;
    RenderImages& images;
    RunSummary& summary;
    std::ostream& out;
    std::string started;            ///< UTC time the run started
    RunClock::time_point startTime;
    double planMs = 0;
    GitState git;
    std::set<std::string> notes;    ///< fallback volumes used (plan and records)
    std::string csvPath;            ///< metrics.csv, once written
    std::string csvText, csvStable; ///< its text, and the same with the time columns empty
    PlotJobs* plots = nullptr;      ///< the plot processes, started before the renders
    std::vector<HtmlSection> html;  ///< figures for index.html, in order
    std::vector<std::pair<std::string, double>> reportMs;  ///< each report written so far, its wall time
};

struct Report {
    std::string name;
    std::function<void(ReportContext&)> write;
};

/// sequences, metrics.csv, plots (started), montage, plots (finished), provenance.json,
/// index.html: in this order.
std::vector<Report> standardReports();

// The reports, one file each.
void writeSequencesReport(ReportContext& ctx);  ///< also adds flicker metrics to the records
void writeMetricsCsv(ReportContext& ctx);
void writeMontageReport(ReportContext& ctx);
void startPlotsReport(ReportContext& ctx);   ///< the plots draw while the montage is made
void finishPlotsReport(ReportContext& ctx);
void writeProvenanceReport(ReportContext& ctx);
void writeHtmlReport(ReportContext& ctx);

/// metrics.csv's columns and one render's row (index.html shows the same table).
std::vector<std::string> csvHeader(const ExperimentSpec& spec);
std::vector<std::string> csvRow(const ExperimentSpec& spec, const PlannedRender& p, const Record& r);

/// The hash of the inputs of the montage.png beside it (report_montage.cpp).
std::string montageInputsFile(const std::string& outDir);

/// Text with <, >, & and " escaped for HTML.
std::string htmlEscape(const std::string& s);

}  // namespace ibatm
