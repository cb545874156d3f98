// Must not compile: experiments/ does no I/O, so it cannot see storage/.
#include "storage/checkpoint.hpp"
