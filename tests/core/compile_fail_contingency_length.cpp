// Compiled twice by CMakeLists.txt: with COUPLED = N it must build, with COUPLED = N + 1 it must
// stop at ContingencyMpc's static_assert (a contingency longer than the horizon is a type error).
#include "cmpc/mpc_formulation.hpp"

#ifndef COUPLED
#error "define COUPLED"
#endif

int main() {
  cmpc::ContingencyMpc<double, 4, COUPLED> controller;
  return controller.configured() ? 1 : 0;
}
