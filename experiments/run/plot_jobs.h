/// @file plot_jobs.h
/// @brief The plot script's processes of a run (experiments/plot_experiment.py, one per
///        plot): started before the renders when their plot will be drawn, so Python and
///        matplotlib load while the run renders; not run at all when the plot's inputs
///        are those of the PNG already there.
///
/// A plot's inputs are the interpreter, the script, the plot's spec and metrics.csv
/// without its time columns (render_ms, batch_ms; unless the spec names one); their
/// hash is kept beside the PNG in plots/.NAME.inputs, written after the PNG.
#pragma once

#include "experiments/experiment.h"

#include <string>
#include <sys/types.h>
#include <vector>

namespace ibatm {

class PlotJobs {
public:
    /// Starts, waiting for go() (the csv's path on their stdin), the plot processes whose PNG or inputs file is missing.
    /// Nothing when !enabled.
    PlotJobs(const ExperimentSpec& spec, const std::string& outDir, bool enabled);
    ~PlotJobs();  ///< closes what was not told to go: those processes exit without plotting
    PlotJobs(const PlotJobs&) = delete;
    PlotJobs& operator=(const PlotJobs&) = delete;

    /// metrics.csv is written: each plot whose inputs changed draws (its waiting process,
    /// or one started now); the others are left as they are.
    /// @param csv        metrics.csv's path
    /// @param csvText    its text
    /// @param stableCsv  its text with the time columns empty
    void go(const std::string& csv, const std::string& csvText, const std::string& stableCsv);

    struct Outcome {
        std::string name;
        std::string error;   ///< "" when the PNG is there
        bool reused = false; ///< inputs unchanged: the PNG of an earlier run
    };
    /// Waits for the plots told to go. One outcome per plot of the spec.
    std::vector<Outcome> finish();

private:
    struct Job {
        PlotSpec plot;
        std::string png, inputsFile, inputsHash, error;
        pid_t pid = -1;
        int goFd = -1;  ///< the waiting process's stdin
        bool reused = false;
        bool told = false;  ///< asked to draw (by go())
    };
    std::string spawn(Job& job, const std::string& csv, bool wait);
    std::string mPython, mScript;
    std::vector<Job> mJobs;
    bool mEnabled;
};

}  // namespace ibatm
