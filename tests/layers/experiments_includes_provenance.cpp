// Must not compile: experiments/ sits below provenance/ (tests/layers/check_layers.cmake).
#include "provenance/manifest/manifest.hpp"
