// Fixed-count driver for instruction counts of the kinematics kernels under callgrind:
//   valgrind --tool=callgrind --toggle-collect='visforce::robot::Kuka361::fk(*'
//            build/host/bin/callgrind_core fk 1000
// then Ir per call = the "summary" of callgrind.out.<pid> / 1000. Kernels: fk, kinematics,
// solve (well-conditioned twist -> joint solve), solve_damped (near the wrist singularity).
// The kernels are those of step_kernels.hpp (callgrind_steps runs every step of both partitions).
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "step_kernels.hpp"

int main(int argc, char** argv) {
  using visforce::timing::StepKernel;
  if (argc != 3) {
    std::fprintf(stderr, "usage: callgrind_core fk|kinematics|solve|solve_damped N\n");
    return 2;
  }
  const char* kernel = argv[1];
  StepKernel k = visforce::timing::kernel_named(kernel);
  if (std::strcmp(kernel, "solve") == 0) k = StepKernel::dls_solve;
  if (std::strcmp(kernel, "solve_damped") == 0) k = StepKernel::dls_solve_damped;
  if (k != StepKernel::fk && k != StepKernel::kinematics && k != StepKernel::dls_solve &&
      k != StepKernel::dls_solve_damped) {
    std::fprintf(stderr, "unknown kernel %s\n", kernel);
    return 2;
  }
  const int n = std::atoi(argv[2]);
  std::printf("%s x %d: checksum %.6g\n", kernel, n, visforce::timing::run_kernel(k, n));
  return 0;
}
