#pragma once
#include "app/options.h"

namespace vol2::app {

int runInfo(const CommandLine& cl);
int runRender(const CommandLine& cl);
int runBench(const CommandLine& cl);
int runServe(const CommandLine& cl);
// The command named on the command line.
int runCommand(const CommandLine& cl);
// Under an MPI launcher: rank 0 runs the command, the other ranks the nodes
// it gives them (after every rank has read the input).
int runDistributed(const CommandLine& cl);

// Peak resident memory of this process so far, in MiB.
double peakMemoryMiB();

}  // namespace vol2::app
