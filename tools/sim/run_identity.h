// Which runs are the same run: a configuration's identity, and the search for a run with the same
// identity in another experiment, so that an experiment reuses it instead of training it again.
#pragma once

#include <string>
#include <vector>

#include "tools/common/run_options.h"

namespace rls::tools::sim {

// A configuration's identity: every option that can change a run's scores, as canonical text,
// with defaults filled in (so `--eps-start 1.0` and no flag are the same run). Leaves out what
// cannot (threads, the output options) and the epoch count (a longer run's first epochs are the
// shorter one's).
std::string run_identity(const RunOptions& options);
// The identity of the run saved in DIR's args file; false if it has none or it does not parse.
bool read_run_identity(const std::string& run_dir, std::string* identity);

// Runs of other experiments under ROOT (ROOT/<experiment>/<curve>/seed*, a directory that is not
// a symlink, in an experiment directory, i.e. one holding a manifest) with this identity;
// `exclude` (an experiment directory) is skipped. The one with the most recorded epochs first.
std::vector<std::string> find_identical_runs(const std::string& root, const std::string& exclude,
                                             const std::string& identity);

}  // namespace rls::tools::sim
