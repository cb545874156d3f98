// How fast a run has been going, from its event log alone: what `chute campaign status`
// turns into a time left. Each Advanced record closes a segment, the steps one process
// computed since the record before it (the previous checkpoint, or the start); its pace is
// those steps over the wall time between the two appends. A segment that spans a stop and a
// later resume has the pause in its wall time; the median of the last few ignores it.
#pragma once

#include <cstddef>
#include <vector>

#include "storage/events.hpp"

namespace chute::provenance {

// The median steps per wall second of the last `segments` Advanced records (fewer if the
// log has fewer); NaN without one whose wall time is positive. The rate a run got, on
// whatever machine and beside whatever else ran: the next segment's only if nothing changes.
double recent_steps_per_second(const std::vector<storage::Event>& events, std::size_t segments = 5);

}  // namespace chute::provenance
