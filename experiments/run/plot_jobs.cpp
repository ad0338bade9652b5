#include "experiments/run/plot_jobs.h"

#include "core/checksum.h"
#include "experiments/provenance.h"
#include "experiments/stats_file.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

extern char** environ;

namespace ibatm {

namespace {

namespace fs = std::filesystem;

std::string fileText(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

/// Writes the line to a waiting process; a process that already died is not our death (SIGPIPE).
bool sendLine(int fd, const std::string& line)
{
    sigset_t pipe, old;
    sigemptyset(&pipe);
    sigaddset(&pipe, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe, &old);
    const bool ok = ::write(fd, line.data(), line.size()) == ssize_t(line.size());
    if (!ok && errno == EPIPE) {
        const timespec none{0, 0};
        sigtimedwait(&pipe, nullptr, &none);  // the pending SIGPIPE, consumed
    }
    pthread_sigmask(SIG_SETMASK, &old, nullptr);
    return ok;
}

std::string waitFor(pid_t pid, const std::string& what)
{
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return what + " failed (exit " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
    return "";
}

}  // namespace

PlotJobs::PlotJobs(const ExperimentSpec& spec, const std::string& outDir, bool enabled)
    : mEnabled(enabled && !spec.plots.empty())
{
    if (!mEnabled) return;
    // Debian's python3, with matplotlib; IBATM_PYTHON overrides.
    const char* env = std::getenv("IBATM_PYTHON");
    mPython = env && *env ? env : "/usr/bin/python3";
    mScript = (fs::path(sourceDir()) / "experiments" / "plot_experiment.py").string();
    const fs::path dir = fs::path(outDir) / "plots";
    std::error_code ec;
    const bool haveScript = fs::exists(mScript, ec);
    for (const auto& plot : spec.plots) {
        Job job;
        job.plot = plot;
        job.png = (dir / (plot.name + ".png")).string();
        job.inputsFile = (dir / ("." + plot.name + ".inputs")).string();
        if (!haveScript) job.error = "plot script " + mScript + " not found";
        mJobs.push_back(std::move(job));
    }
    fs::create_directories(dir);
    for (Job& job : mJobs)
        if (job.error.empty() && (!fs::exists(job.png, ec) || !fs::exists(job.inputsFile, ec)))
            job.error = spawn(job, "", true);  // csv given on go
}

PlotJobs::~PlotJobs()
{
    for (Job& job : mJobs) {
        if (job.goFd >= 0) ::close(job.goFd);
        if (job.pid > 0) waitFor(job.pid, "");
    }
}

std::string PlotJobs::spawn(Job& job, const std::string& csv, bool wait)
{
    std::vector<std::string> args = {mPython, mScript, "--spec", job.plot.json, "--out", job.png};
    if (wait) args.push_back("--wait");  // reads the csv's path from stdin
    else args.insert(args.end(), {"--csv", csv});
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    int fds[2] = {-1, -1};
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (wait) {
        if (::pipe2(fds, O_CLOEXEC) != 0) return "cannot make a pipe for " + mPython;
        posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
    }
    const int rc = ::posix_spawn(&job.pid, mPython.c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (wait) ::close(fds[0]);
    if (rc != 0) {
        job.pid = -1;
        if (wait) ::close(fds[1]);
        return "cannot start " + mPython;
    }
    job.goFd = wait ? fds[1] : -1;
    return "";
}

void PlotJobs::go(const std::string& csv, const std::string& csvText, const std::string& stableCsv)
{
    if (!mEnabled) return;
    const std::string script = fileText(mScript);
    for (Job& job : mJobs) {
        if (!job.error.empty()) continue;
        const bool timed = job.plot.json.find("render_ms") != std::string::npos ||
                           job.plot.json.find("batch_ms") != std::string::npos;
        job.inputsHash = fnv1a64(mPython + "\n" + script + "\n" + job.plot.json + "\n" + (timed ? csvText : stableCsv));
        std::error_code ec;
        if (job.pid < 0 && fs::exists(job.png, ec) && fileText(job.inputsFile) == job.inputsHash + "\n") {
            job.reused = true;
            continue;
        }
        job.told = true;
        fs::remove(job.inputsFile, ec);  // no inputs file may name a PNG being replaced
        if (job.pid < 0) {
            job.error = spawn(job, csv, false);
        } else {
            const bool sent = sendLine(job.goFd, csv + "\n");  // the waiting process's go
            ::close(job.goFd);
            job.goFd = -1;
            if (!sent) job.error = mPython + " " + mScript + " exited before plotting";
        }
    }
}

std::vector<PlotJobs::Outcome> PlotJobs::finish()
{
    std::vector<Outcome> out;
    for (Job& job : mJobs) {
        if (job.goFd >= 0) {  // never told to go: it exits without plotting
            ::close(job.goFd);
            job.goFd = -1;
        }
        if (job.pid > 0) {
            const std::string err = waitFor(job.pid, mPython + " " + mScript);
            job.pid = -1;
            if (job.error.empty()) job.error = err;
            // Not told: it exited at its stdin's end, without plotting.
            if (job.told && job.error.empty()) writeTextAtomic(job.inputsFile, job.inputsHash + "\n");
        }
        if (!job.told && !job.reused && job.error.empty()) job.error = "not drawn: metrics.csv was not written";
        out.push_back({job.plot.name, job.error, job.reused});
    }
    return out;
}

}  // namespace ibatm
