// Must compile: the control case, so that a failing probe fails for its include and not
// for a broken probe build. storage/ may use core/ and experiments/.
#include "core/state.hpp"
#include "experiments/observables.hpp"
#include "storage/checkpoint.hpp"
