#include "experiments/cluster/slurm_submit.h"

#include "core/errors.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

extern char** environ;

namespace ibatm {

std::string submitSbatch(const std::vector<std::string>& args, const std::string& script)
{
    const char* env = std::getenv("IBATM_SBATCH");
    std::vector<std::string> argv = {env && *env ? env : "sbatch", "--parsable"};
    argv.insert(argv.end(), args.begin(), args.end());
    argv.push_back(script);
    std::vector<char*> cargv;
    for (auto& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);

    int out[2];
    if (::pipe(out) != 0) throw IoError(script, "cannot make a pipe for sbatch");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
    posix_spawn_file_actions_addclose(&actions, out[0]);
    posix_spawn_file_actions_addclose(&actions, out[1]);
    pid_t pid = 0;
    const int spawned = ::posix_spawnp(&pid, cargv[0], &actions, nullptr, cargv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(out[1]);
    std::string text;
    if (spawned == 0) {
        char buf[256];
        for (ssize_t n; (n = ::read(out[0], buf, sizeof buf)) > 0;) text.append(buf, size_t(n));
    }
    ::close(out[0]);
    if (spawned != 0) throw IoError(script, "cannot run " + argv[0] + " (is Slurm installed here?)");
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw IoError(script, argv[0] + " refused it (exit " +
                                  std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "; its message is above)");
    // --parsable prints "jobid" or "jobid;cluster".
    const std::string id = text.substr(0, text.find_first_of(";\n"));
    if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
        throw IoError(script, argv[0] + " printed no job id (\"" + text + "\")");
    return id;
}

}  // namespace ibatm
