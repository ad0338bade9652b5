// `ibatm slurm`'s scripts (experiments/cluster/slurm_script.h) run by bash with a
// stand-in ibatm that prints its arguments: task I runs shard I/N with every option
// quoted through; the collect job runs the plain run; sbatch's job id is read back.
#include "core/errors.h"
#include "experiments/cluster/slurm_script.h"
#include "experiments/cluster/slurm_submit.h"

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ibatm {
namespace {

namespace fs = std::filesystem;

class SlurmScript : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("ibatm_slurm_script_test_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }

    fs::path executable(const std::string& name, const std::string& body)
    {
        const fs::path p = mDir / name;
        std::ofstream(p) << "#!/bin/bash\n" << body;
        ::chmod(p.c_str(), 0755);
        return p;
    }
    /// Runs `script` with bash in `env` and returns what it printed.
    std::string runScript(const std::string& script, const std::string& env)
    {
        const fs::path file = mDir / "job.sbatch", out = mDir / "job.out";
        std::ofstream(file) << script;
        const std::string cmd = "env " + env + " bash " + file.string() + " > " + out.string() + " 2>&1";
        EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
        std::ifstream in(out);
        return std::string(std::istreambuf_iterator<char>(in), {});
    }
    SlurmJobOptions options()
    {
        SlurmJobOptions o;
        o.experiment = "weights";
        o.experimentFile = (mDir / "my experiments" / "it's.yaml").string();
        o.ibatm = executable("ibatm", "for a in \"$@\"; do echo \"[$a]\"; done\n").string();
        o.outRoot = (mDir / "results").string();
        o.dataRoot = (mDir / "data $HOME").string();
        o.overrides = {"camera.width=64", "transfer_function.points=[[0, 0], [1, 1]]", "note='quoted' \"twice\""};
        o.only = "atm+*";
        o.tasks = 4;
        o.cpus = 3;
        o.jobs = 2;
        o.partition = "short";
        o.time = "0:30:00";
        return o;
    }

    fs::path mDir;
};

TEST_F(SlurmScript, TaskIRunsShardIOfNWithEveryArgumentIntact)
{
    const SlurmJobOptions o = options();
    const SlurmScripts s = slurmScripts(o);
    for (const char* line : {"#SBATCH --array=0-3\n", "#SBATCH --cpus-per-task=3\n", "#SBATCH --partition=short\n",
                             "#SBATCH --time=0:30:00\n"})
        EXPECT_NE(s.array.find(line), std::string::npos) << line << " in\n" << s.array;
    EXPECT_NE(s.array.find("#SBATCH --output=" + o.outRoot + "/weights/slurm/logs/run_%A_%a.out\n"), std::string::npos);

    const std::string common = "[" + o.experimentFile + "]\n[--out]\n[" + o.outRoot + "]\n[--data-root]\n[" +
                               o.dataRoot + "]\n[--set]\n[camera.width=64]\n[--set]\n[" + o.overrides[1] +
                               "]\n[--set]\n[" + o.overrides[2] + "]\n[--only]\n[atm+*]\n";
    // The task index is the shard, whatever SLURM_ARRAY_TASK_COUNT says (a task
    // resubmitted alone is an array of one).
    EXPECT_EQ(runScript(s.array, "SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=1"),
              "[run]\n" + common + "[--shard]\n[2/4]\n[--jobs]\n[2]\n");
    EXPECT_EQ(runScript(s.collect, ""), "[run]\n" + common + "[--jobs]\n[2]\n");
    EXPECT_EQ(s.collect.find("--array"), std::string::npos);
    EXPECT_NE(s.collect.find("#SBATCH --output=" + o.outRoot + "/weights/slurm/logs/collect_%j.out\n"), std::string::npos);
}

TEST_F(SlurmScript, DefaultsLeaveOutWhatWasNotAskedFor)
{
    SlurmJobOptions o = options();
    o.partition.clear();
    o.time.clear();
    o.dataRoot.clear();
    o.only.clear();
    o.overrides.clear();
    o.plots = false;
    const SlurmScripts s = slurmScripts(o);
    for (const std::string& text : {s.array, s.collect})
        for (const char* absent : {"--partition", "--time", "--data-root", "--only", "--set"})
            EXPECT_EQ(text.find(absent), std::string::npos) << absent;
    EXPECT_NE(s.collect.find("--no-plots"), std::string::npos);
    EXPECT_EQ(s.array.find("--no-plots"), std::string::npos);  // shards draw no plots anyway
}

TEST_F(SlurmScript, RefusesValuesAnSbatchLineCannotHold)
{
    for (const char* bad : {"a b", "x\n#SBATCH --mem=1", "'q'", ""}) {
        SlurmJobOptions o = options();
        o.partition = bad;
        if (std::string(bad).empty()) continue;  // "" means the default partition
        EXPECT_THROW(slurmScripts(o), UsageError) << bad;
        o = options();
        o.time = bad;
        EXPECT_THROW(slurmScripts(o), UsageError) << bad;
    }
    SlurmJobOptions o = options();
    o.outRoot = (mDir / "with space").string();
    EXPECT_THROW(slurmScripts(o), UsageError);
    o = options();
    o.tasks = 0;
    EXPECT_THROW(slurmScripts(o), UsageError);
}

TEST_F(SlurmScript, SubmitReadsTheParsableJobId)
{
    const fs::path args = mDir / "args";
    const fs::path fake = executable("sbatch", "printf '%s\\n' \"$@\" > " + args.string() + "\necho '4711;cluster'\n");
    ::setenv("IBATM_SBATCH", fake.c_str(), 1);
    EXPECT_EQ(submitSbatch({"--dependency=afterok:12"}, "/x/collect.sbatch"), "4711");
    std::ifstream in(args);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), "--parsable\n--dependency=afterok:12\n/x/collect.sbatch\n");

    ::setenv("IBATM_SBATCH", executable("refuses", "echo 'sbatch: error: invalid partition' >&2\nexit 1\n").c_str(), 1);
    EXPECT_THROW(submitSbatch({}, "/x/run.sbatch"), IoError);
    ::setenv("IBATM_SBATCH", executable("silent", "echo 'Submitted batch job'\n").c_str(), 1);
    EXPECT_THROW(submitSbatch({}, "/x/run.sbatch"), IoError);
    ::setenv("IBATM_SBATCH", (mDir / "missing").c_str(), 1);
    EXPECT_THROW(submitSbatch({}, "/x/run.sbatch"), IoError);
    ::unsetenv("IBATM_SBATCH");
}

}  // namespace
}  // namespace ibatm
