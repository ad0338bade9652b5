// The plot script's processes of `ibatm run` (experiments/run/plot_jobs.h): started
// before metrics.csv exists, told to draw once it does, skipped when the plot's inputs
// are unchanged. Needs Debian's python3 with matplotlib (skipped without).
#include "experiments/run/plot_jobs.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

using namespace ibatm;
namespace fs = std::filesystem;

namespace {

const char* kHeader = "name,role,a,b,render_ms,m\n";

std::string table(double m, double ms)
{
    std::string t = kHeader;
    for (int i = 0; i < 4; ++i)
        t += "v" + std::to_string(i) + ",variant," + std::to_string(i % 2) + "," + std::to_string(i / 2) + "," +
             std::to_string(ms) + "," + std::to_string(m + 0.1 * i) + "\n";
    return t;
}
std::string stable(double m) { return table(m, 0); }

/// Writes the csv and runs one round of plots, as a run's reports do.
std::vector<PlotJobs::Outcome> round(const ExperimentSpec& spec, const fs::path& dir, const std::string& csvText,
                                     const std::string& stableText)
{
    PlotJobs jobs(spec, dir.string(), true);
    const std::string csv = (dir / "metrics.csv").string();
    std::ofstream(csv) << csvText;
    jobs.go(csv, csvText, stableText);
    return jobs.finish();
}

}  // namespace

TEST(PlotJobs, DrawsOnceThenOnlyWhenItsInputsChange)
{
    if (!fs::exists("/usr/bin/python3") ||
        std::system("/usr/bin/python3 -c 'import matplotlib' > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "no python3 with matplotlib";
    const fs::path dir = fs::temp_directory_path() / ("ibatm_plot_jobs_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    ExperimentSpec spec;
    spec.plots = {{"h", R"({"kind": "heatmap", "x": "a", "y": "b", "metrics": ["m"]})"},
                  {"bad", R"({"kind": "heatmap", "x": "nope", "y": "b", "metrics": ["m"]})"}};
    const fs::path png = dir / "plots" / "h.png";

    auto o = round(spec, dir, table(0.2, 5), stable(0.2));  // processes started before the csv
    ASSERT_EQ(o.size(), 2u);
    EXPECT_EQ(o[0].error, "");
    EXPECT_FALSE(o[0].reused);
    EXPECT_NE(o[1].error, "");  // a column the csv lacks: the script fails, the run says so
    ASSERT_TRUE(fs::exists(png));
    const auto drawn = fs::last_write_time(png);

    o = round(spec, dir, table(0.2, 7), stable(0.2));  // only the time column changed
    EXPECT_EQ(o[0].error, "");
    EXPECT_TRUE(o[0].reused);
    EXPECT_EQ(fs::last_write_time(png), drawn);
    EXPECT_NE(o[1].error, "");  // a failed plot is tried again

    o = round(spec, dir, table(0.3, 7), stable(0.3));  // a metric changed: drawn again
    EXPECT_EQ(o[0].error, "");
    EXPECT_FALSE(o[0].reused);

    fs::remove(png);  // the PNG gone: drawn again, whatever the inputs
    o = round(spec, dir, table(0.3, 7), stable(0.3));
    EXPECT_FALSE(o[0].reused);
    EXPECT_TRUE(fs::exists(png));

    {  // never told to draw: the waiting processes end, no PNG is touched
        fs::remove(png);
        PlotJobs jobs(spec, dir.string(), true);
    }
    EXPECT_FALSE(fs::exists(png));
    fs::remove_all(dir);
}
