// Must compile: the control case for the provenance layers. provenance/batch/ may use the
// run and manifest layers and everything under provenance/.
#include "provenance/batch/sweep.hpp"
#include "provenance/manifest/keys.hpp"
#include "provenance/run/run_driver.hpp"
#include "storage/run_store.hpp"
