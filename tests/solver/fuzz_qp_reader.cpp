// libFuzzer target over the QP text reader and the structure recogniser: any input ends in
// instances or one error message, never a crash, a hang or unbounded memory.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "cmpc_qp/qp_text_format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream is(std::string(reinterpret_cast<const char*>(data), size));
  std::vector<cmpc::qpio::SparseQp> out;
  std::string error;
  if (!cmpc::qpio::read_qp_text(is, out, &error)) return 0;
  for (const auto& qp : out) {
    cmpc::qpio::CondensedDescription d;
    (void)cmpc::qpio::recognise(qp, d, &error);
  }
  return 0;
}
