/// @file commands.h
/// @brief The sub-commands of the `ibatm` command line, one file each.
///
/// Each takes the arguments after its name and returns an exit code (errors.h);
/// bad input is thrown as an ibatm::Error and turned into one line by main().
#pragma once

#include <string>
#include <vector>

namespace ibatm {

using Args = std::vector<std::string>;

int runRenderCommand(const Args& args);    ///< ibatm render CONFIG [--set K=V]... [--stats F]
int runMeasuresCommand(const Args& args);  ///< ibatm measures
int runCompareCommand(const Args& args);   ///< ibatm compare A B [--json] [--error-map OUT]
int runRunCommand(const Args& args);       ///< ibatm run EXPERIMENT [--set K=V]... [--only P] [--jobs N]
int runSlurmCommand(const Args& args);     ///< ibatm slurm EXPERIMENT [--tasks N] [--submit] (cluster/)
int runExploreCommand(const Args& args);   ///< ibatm explore CONFIG [--port N] [--host H] [--save-dir DIR]

/// The top-level usage text (ibatm --help).
std::string mainUsage();

}  // namespace ibatm
