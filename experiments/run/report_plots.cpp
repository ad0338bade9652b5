// plots/*.png: experiments/plot_experiment.py over metrics.csv, when the experiment asks.
#include "experiments/run/report.h"

#include <spawn.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>

extern char** environ;

namespace ibatm {

namespace {

namespace fs = std::filesystem;

/// Runs /usr/bin/python3 (Debian's, with matplotlib; IBATM_PYTHON overrides) on
/// experiments/plot_experiment.py. Returns "" or what went wrong.
std::string runPlot(const std::string& csv, const PlotSpec& plot, const std::string& outPng)
{
    const char* env = std::getenv("IBATM_PYTHON");
    const std::string python = env && *env ? env : "/usr/bin/python3";
    const std::string script = (fs::path(sourceDir()) / "experiments" / "plot_experiment.py").string();
    std::error_code ec;
    if (!fs::exists(script, ec)) return "plot script " + script + " not found";
    std::vector<std::string> args = {python, script, "--csv", csv, "--spec", plot.json, "--out", outPng};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = 0;
    if (::posix_spawn(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
        return "cannot start " + python;
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return python + " " + script + " failed (exit " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
               ")";
    return "";
}

}  // namespace

void writePlotsReport(ReportContext& ctx)
{
    const ExperimentSpec& spec = ctx.plan.spec;
    if (!ctx.options.plots || spec.plots.empty()) return;
    fs::create_directories(fs::path(ctx.summary.outDir) / "plots");
    std::string body;
    for (const auto& plot : spec.plots) {
        const std::string png = (fs::path(ctx.summary.outDir) / "plots" / (plot.name + ".png")).string();
        const std::string err = runPlot(ctx.csvPath, plot, png);
        if (err.empty()) {
            body += "<img class=\"wide\" src=\"" + htmlEscape("plots/" + plot.name + ".png") + "\">\n";
        } else {
            ctx.summary.failures.push_back("plot " + plot.name + ": " + err);
            ctx.out << "FAILED plot " << plot.name << ": " << err << "\n";
        }
    }
    if (!body.empty()) ctx.html.push_back({"Plots", body, 2});
}

}  // namespace ibatm
