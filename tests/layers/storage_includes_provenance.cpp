// Must not compile: storage/ sits below provenance/.
#include "provenance/manifest/keys.hpp"
