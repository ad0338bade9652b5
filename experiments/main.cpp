// The `ibatm` command line: dispatches to a sub-command and turns every ibatm::Error
// into one line on stderr and its documented exit code.
#include "experiments/commands.h"
#include "core/errors.h"

#include <cstdio>
#include <exception>
#include <iostream>
#include <map>

int main(int argc, char** argv)
{
    using namespace ibatm;
    const Args all(argv + 1, argv + argc);
    if (all.empty() || all[0] == "--help" || all[0] == "-h" || all[0] == "help") {
        std::cout << mainUsage();
        return all.empty() ? kExitUsage : kExitOk;
    }
    const std::map<std::string, int (*)(const Args&)> commands = {
        {"render", runRenderCommand},
        {"measures", runMeasuresCommand},
        {"compare", runCompareCommand},
        {"run", runRunCommand},
        {"slurm", runSlurmCommand},
        {"explore", runExploreCommand},
    };
    const auto it = commands.find(all[0]);
    try {
        if (it == commands.end()) throw UsageError("unknown command \"" + all[0] + "\"; see ibatm --help");
        return it->second(Args(all.begin() + 1, all.end()));
    } catch (const Error& e) {
        std::cerr << "ibatm: error: " << e.what() << "\n";
        return e.exitCode();
    } catch (const std::exception& e) {
        std::cerr << "ibatm: internal error: " << e.what() << "\n";
        return kExitFailure;
    }
}
