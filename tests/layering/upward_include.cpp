// Must not compile (ctest layering.upward_include_fails): unresolved/ sits below the coupling
// layer, so bridgelb/coupling/… is not on its include path (CMakeLists.txt, "Modules").
#include "bridgelb/coupling/coupler.hpp"     // a module above it: "No such file or directory"
#include "bridgelb/unresolved/coupling.hpp"  // its own module: found

int bridgelb_layering_probe() {
    return 0;
}
