// vol2: the command-line front end over the library (DESIGN.md §3).
#include <cstring>
#include <iostream>

#include "app/commands.h"
#include "transport/mpi/world.h"
#include "vol2/error.h"

namespace vol2::app {

int runCommand(const CommandLine& cl) {
  if (cl.command == "info") return runInfo(cl);
  if (cl.command == "render") return runRender(cl);
  if (cl.command == "serve") return runServe(cl);
  return runBench(cl);
}

}  // namespace vol2::app

int main(int argc, char** argv) {
  using namespace vol2::app;
  if (argc > 1 && (!std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "--help"))) {
    std::cout << usage();
    return 0;
  }
  try {
    CommandLine cl = parseCommandLine(argc, argv);
    if (vol2::mpi::launched()) return runDistributed(cl);
    readGeometryFiles(cl);
    return runCommand(cl);
  } catch (const vol2::InputError& e) {
    std::cerr << "vol2: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    std::cerr << "vol2: not enough memory for this input\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "vol2: internal error: " << e.what() << "\n";
    return 1;
  }
}
