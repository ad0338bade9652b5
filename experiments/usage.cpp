#include "experiments/commands.h"

namespace ibatm {

std::string mainUsage()
{
    return R"(ibatm — Importance-Based Accumulated Transparency Modulation (Wan & Hansen 2010)

Usage:
  ibatm render CONFIG.yaml [--set KEY=VALUE]... [--stats FILE.json] [--threads N]
  ibatm compare A B [--json] [--error-map OUT.png]
  ibatm run EXPERIMENT.yaml [--set KEY=VALUE]... [--only PATTERN] [--jobs N] [--data-root DIR]
            [--shard I/N | --shard slurm]
  ibatm slurm EXPERIMENT.yaml [--tasks N] [--partition P] [--time T] [--cpus C] [--submit]
  ibatm explore CONFIG.yaml [--port N] [--host H] [--save-dir DIR]
  ibatm measures
  ibatm --help | ibatm COMMAND --help

Commands:
  render     render one config (SPEC §8) to HDR EXR and tone-mapped PNG
  compare    print image metrics (MSE, RMSE, max abs error, PSNR, SSIM, MS-SSIM, FLIP)
  run        render an experiment's variants into results/<experiment>/ (resumable;
             --shard: one share of them, for many processes or machines)
  slurm      write (and submit) a Slurm job array over an experiment's shards
  explore    serve a page to explore a config's volume with sliders (paper §6)
  measures   list the registered importance measures

Exit codes:
  0 success, 1 internal error, 2 bad command line, 3 bad config or --set value,
  4 unreadable/invalid input file or unwritable output, 5 value out of range,
  6 run: some variants failed (the others were written), 130 interrupted
)";
}

}  // namespace ibatm
