// The suite in a build without Pinocchio: its side reports itself absent and registers nothing.

#include <stdexcept>

#include "suite.hpp"

namespace unidyn::bench {

bool pinocchioAvailable() { return false; }
std::string pinocchioVersion() { return ""; }
void registerPinocchio(const BenchModel&, const States&, Algorithm, const Options&) {
  throw std::logic_error("this build of unidyn's benchmarks has no Pinocchio (configure with UNIDYN_PINOCCHIO_PREFIX)");
}

void registerPinocchioClosedChain(const std::shared_ptr<const ClosedChainCase>&, const Options&) {
  throw std::logic_error("this build of unidyn's benchmarks has no Pinocchio (configure with UNIDYN_PINOCCHIO_PREFIX)");
}

}  // namespace unidyn::bench
