// spt db index | query | eval: the FLANN index of a structure database, nearest records of a
// structure, retrieval accuracy on held-out samples (docs/estimator.md).
#include "app/spt/cmd_db.h"

namespace spt::cli {

void addDbQueryCommands(CLI::App& db, Globals& g) {}

}  // namespace spt::cli
