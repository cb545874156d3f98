// Must not compile: storage/ sits below provenance/.
#include "provenance/keys.hpp"
