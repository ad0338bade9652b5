// plots/*.png: experiments/plot_experiment.py over metrics.csv (run/plot_jobs.h), when
// the experiment asks: started once metrics.csv is written, collected after the montage.
#include "experiments/run/report.h"

namespace ibatm {

void startPlotsReport(ReportContext& ctx)
{
    if (ctx.plots && !ctx.csvPath.empty()) ctx.plots->go(ctx.csvPath, ctx.csvText, ctx.csvStable);
}

void finishPlotsReport(ReportContext& ctx)
{
    if (!ctx.plots) return;
    std::string body;
    for (const PlotJobs::Outcome& o : ctx.plots->finish()) {
        if (o.error.empty()) {
            body += "<img class=\"wide\" src=\"" + htmlEscape("plots/" + o.name + ".png") + "\">\n";
        } else {
            ctx.summary.failures.push_back("plot " + o.name + ": " + o.error);
            ctx.out << "FAILED plot " << o.name << ": " << o.error << "\n";
        }
    }
    if (!body.empty()) ctx.html.push_back({"Plots", body, 2});
}

}  // namespace ibatm
