// Must not compile: provenance/run/ sits below provenance/batch/.
#include "provenance/batch/sweep.hpp"
