// Must not compile: provenance/manifest/ sits below provenance/run/.
#include "provenance/run/run_driver.hpp"
