#include "experiments/run/run_args.h"

#include "core/errors.h"

namespace ibatm {

int positiveOption(const std::string& option, const std::string& n)
{
    if (!n.empty() && n.size() <= 6 && n.find_first_not_of("0123456789") == std::string::npos && std::stoi(n) >= 1)
        return std::stoi(n);
    throw UsageError(option + " expects a positive integer, got \"" + n + "\"");
}

bool parseSharedRunOption(const Args& args, size_t& i, RunOptions& o)
{
    const std::string& a = args[i];
    const auto next = [&](const char* what) -> const std::string& {
        if (i + 1 >= args.size()) throw UsageError(a + " expects " + what);
        return args[++i];
    };
    if (a == "--set") o.overrides.push_back(next("KEY=VALUE"));
    else if (a.rfind("--set=", 0) == 0) o.overrides.push_back(a.substr(6));
    else if (a == "--only") o.only = next("a pattern");
    else if (a == "--jobs") o.jobs = positiveOption(a, next("a number"));
    else if (a == "--data-root") o.dataRoot = next("a folder");
    else if (a == "--out") o.outRoot = next("a folder");
    else if (a == "--no-plots") o.plots = false;
    else return false;
    return true;
}

}  // namespace ibatm
