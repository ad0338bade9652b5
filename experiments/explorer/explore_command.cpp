// `ibatm explore CONFIG [--port N] [--host H] [--save-dir DIR] [--data-root DIR]`: loads
// the config's volume once and serves the explorer page and its API (explorer_server.h).
#include "experiments/commands.h"

#include "core/errors.h"
#include "experiments/explorer/explorer_server.h"

#include <iostream>
#include <limits>
#include <random>

#include <malloc.h>

namespace ibatm {

namespace {

const char* kExploreUsage = R"(Usage: ibatm explore CONFIG.yaml [options]

Loads the config's volume once and serves a page to explore it: a slider per
registered measure's weight, mode, thresholds, tone map, camera. Open the URL it
prints in a browser; the page works offline. Save, Add to experiment and Export write
into the save folder only; `ibatm render` of a saved config reproduces its frame.

Options:
  --port N           port to listen on (default 8765; 0 = any free port)
  --host H           address to bind (default 127.0.0.1, this machine only); any other
                     address also requires the random token printed in the URL
  --save-dir DIR     where Save, Add to experiment and Export write (default explorer)
  --data-root DIR    where `data:` volume paths point (as for ibatm render)
  --help             this text
)";

struct ExploreArgs {
    std::string config, dataRoot;
    ServerOptions server;
};

int portNumber(const std::string& n)
{
    try {
        size_t used = 0;
        const int p = std::stoi(n, &used);
        if (used == n.size() && p >= 0 && p <= 65535) return p;
    } catch (const std::exception&) {
    }
    throw UsageError("--port expects a number in [0, 65535], got \"" + n + "\"");
}

ExploreArgs parseArgs(const Args& args)
{
    ExploreArgs r;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto next = [&](const char* what) -> const std::string& {
            if (i + 1 >= args.size()) throw UsageError(a + " expects " + what);
            return args[++i];
        };
        if (a == "--port") r.server.port = portNumber(next("a number"));
        else if (a == "--host") r.server.host = next("an address");
        else if (a == "--save-dir") r.server.saveDir = next("a folder");
        else if (a == "--data-root") r.dataRoot = next("a folder");
        else if (!a.empty() && a[0] == '-') throw UsageError("unknown option \"" + a + "\" for explore; see ibatm explore --help");
        else if (r.config.empty()) r.config = a;
        else throw UsageError("explore takes one config file; got also \"" + a + "\"");
    }
    if (r.config.empty()) throw UsageError("explore needs a CONFIG.yaml; see ibatm explore --help");
    return r;
}

/// 128 random bits as hex, from the system's entropy source.
std::string randomToken()
{
    std::random_device rd;
    std::string t;
    for (int i = 0; i < 4; ++i) {
        char buf[9];
        std::snprintf(buf, sizeof buf, "%08x", unsigned(rd()));
        t += buf;
    }
    return t;
}

}  // namespace

int runExploreCommand(const Args& args)
{
    for (const auto& a : args)
        if (a == "--help" || a == "-h") {
            std::cout << kExploreUsage;
            return kExitOk;
        }
    ExploreArgs ea = parseArgs(args);
    const bool loopback = ea.server.host == "127.0.0.1" || ea.server.host == "localhost" || ea.server.host == "::1";
    if (!loopback) ea.server.token = randomToken();
    // Every frame allocates images and recorded runs of the sizes the last one freed: keep
    // freed memory in the process (from the heap, never trimmed), as first touching fresh
    // pages costs more than compositing them on VMs that back memory lazily (~17 µs a page).
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
    ExplorerSession session(ea.config, ea.dataRoot);
    ExplorerServer server(session, ea.server);
    const int port = server.bind();
    const std::string shown = ea.server.host.find(':') != std::string::npos ? "[" + ea.server.host + "]" : ea.server.host;
    std::cout << "ibatm explore: " << ea.config << " at http://" << shown << ":" << port << "/"
              << (ea.server.token.empty() ? "" : "?token=" + ea.server.token) << "\n"
              << "ibatm explore: saving into " << ea.server.saveDir << "/; Ctrl-C stops" << std::endl;
    server.serve();
    return kExitOk;
}

}  // namespace ibatm
