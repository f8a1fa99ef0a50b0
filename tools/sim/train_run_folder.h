// The files of a training run's folder that `rlshape-sim train` reads back: whether a folder may
// hold a new run, the saved arguments a resumed run merges under the ones given now, and the
// scores a resumed run cuts back to its checkpoint.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "runtime/status.h"
#include "tools/common/flags.h"

namespace rls::tools::sim {

// Whether `path` may hold a new run: missing, empty, or (with `allow_stale`) holding only the files
// of a run that stopped before its first checkpoint, which cannot be resumed. *exists says
// whether anything is at `path`.
bool directory_is_free(const std::string& path, bool allow_stale, bool* exists);

// The run's flags, one "name=value" a line, so --resume can take them back; `recorded` replaces
// or adds flags whose values the run settled (the demonstrations' folder, pairs and CRCs).
Status save_arguments(const Flags& flags,
                      const std::vector<std::pair<std::string, std::string>>& recorded,
                      const std::string& path);

// Rebuilds argv from the saved arguments plus those given now (which win: e.g. more --epochs).
std::vector<std::string> merged_arguments(const std::string& path, int argc, char** argv);

// Keeps the rows of epochs 1..epochs of an existing scores.csv (a resumed run rewrites later ones);
// kDataLoss when the file holds fewer whole rows than that.
Status truncate_scores(const std::string& path, int64_t epochs);

}  // namespace rls::tools::sim
