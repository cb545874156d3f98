// Must not compile: core/ is the bottom layer.
#include "experiments/chute_setup.hpp"
