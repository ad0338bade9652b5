// The options `ibatm run` and `ibatm slurm` share (experiments/run/run_args.h).
#include "experiments/run/run_args.h"

#include "core/errors.h"

#include <gtest/gtest.h>

using namespace ibatm;

TEST(RunArgs, SharedOptionsAreReadWithTheirValues)
{
    const Args args = {"--set", "a.b=1", "--set=c=2", "--only", "x*", "--jobs", "3", "--data-root", "d",
                       "--out", "o",     "--no-plots", "--force"};
    RunOptions o;
    size_t i = 0;
    for (; i < args.size() && parseSharedRunOption(args, i, o); ++i) {
    }
    EXPECT_EQ(i, args.size() - 1);  // --force is not shared: left to the caller
    EXPECT_EQ(o.overrides, (std::vector<std::string>{"a.b=1", "c=2"}));
    EXPECT_EQ(o.only, "x*");
    EXPECT_EQ(o.jobs, 3);
    EXPECT_EQ(o.dataRoot, "d");
    EXPECT_EQ(o.outRoot, "o");
    EXPECT_FALSE(o.plots);
}

TEST(RunArgs, BadValuesNameTheOption)
{
    RunOptions o;
    for (const Args& bad : {Args{"--jobs", "0"}, Args{"--jobs", "x"}, Args{"--jobs", "9999999"}, Args{"--jobs"},
                            Args{"--set"}, Args{"--out"}}) {
        size_t i = 0;
        try {
            parseSharedRunOption(bad, i, o);
            ADD_FAILURE() << bad[0] << " accepted";
        } catch (const UsageError& e) {
            EXPECT_NE(std::string(e.what()).find(bad[0]), std::string::npos) << e.what();
        }
    }
    EXPECT_EQ(positiveOption("--tasks", "12"), 12);
    EXPECT_THROW(positiveOption("--tasks", "-1"), UsageError);
}
