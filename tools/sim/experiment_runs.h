// The train runs of one experiment as planned, before any starts: their command lines, the reuse
// of an identical run from another experiment under the same work folder (a symlink in place of
// the run's directory), and the command lists for other schedulers (GNU parallel, a Slurm array).
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace rls::tools::sim {

struct ExperimentRun {
  std::string curve;
  int seed = 0;
  std::string dir;                // absolute: DIR/<curve>/seed<k> (a symlink when reused)
  std::vector<std::string> argv;  // the whole train command, the program first
  std::string identity;           // run_identity() of its options
  std::string reused_from;        // the run DIR/<curve>/seed<k> links to; empty if its own
  int64_t owner_epochs = 0;       // the epochs the reused run's own experiment asks for
};

std::string shell_quote(const std::string& text);
std::string command_line(const ExperimentRun& run);

// Links run.dir to an identical run of another experiment in DIR's parent folder (if `reuse` and
// run.dir does not exist yet), or records the link already there. Prints what it reused.
void resolve_reuse(const std::string& dir, bool reuse, std::FILE* report, ExperimentRun* run);
// DIR/reused.txt: one line per reused run ("curve/seedK -> ../experiment/curve/seedK", the target
// named from DIR), removed when there is none.
bool write_reuse_list(const std::string& dir, const std::vector<ExperimentRun>& runs);

// --emit-commands / --emit-slurm: the lines (absolute paths, --resume-or-start) to stdout and
// DIR/commands.txt, and with `slurm_path` an sbatch file whose array task N runs line N. A reused
// run is left to its own experiment's lines unless this one asks for more epochs.
int emit_commands(const std::string& dir, const std::string& job_name,
                  const std::vector<ExperimentRun>& runs, int64_t epochs, int threads,
                  const std::string& slurm_path);

}  // namespace rls::tools::sim
