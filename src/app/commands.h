#pragma once
#include "app/options.h"

namespace vol2::app {

int runInfo(const CommandLine& cl);
int runRender(const CommandLine& cl);
int runBench(const CommandLine& cl);
int runServe(const CommandLine& cl);

// Peak resident memory of this process so far, in MiB.
double peakMemoryMiB();

}  // namespace vol2::app
