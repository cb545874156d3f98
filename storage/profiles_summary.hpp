// The /summary group of a profile file (internal to storage/): the end-of-run products
// of experiments/observables_summary.hpp. Its scalars and columns are described by one
// table per struct, which both the writer and the reader walk, so a field is spelt once.
#pragma once

#include <hdf5.h>

#include "experiments/observables.hpp"
#include "storage/profiles_h5.hpp"

namespace chute::storage::h5 {

void write_summary_group(hid_t file, const experiments::RunSummary& s);
experiments::RunSummary read_summary_group(hid_t file, const ProfilesMeta& m);

// Whether the /summary of a file holds the steady-state test (files of format_version 1
// do not); false without a summary.
bool summary_has_steady(hid_t file);

}  // namespace chute::storage::h5
