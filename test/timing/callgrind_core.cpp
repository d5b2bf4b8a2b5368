// Fixed-count driver for instruction counts of the kinematics kernels under callgrind:
//   valgrind --tool=callgrind --toggle-collect='visforce::robot::Kuka361::fk(*'
//            build/host/bin/callgrind_core fk 1000
// then Ir per call = the "summary" of callgrind.out.<pid> / 1000. Kernels: fk, kinematics,
// solve (well-conditioned twist -> joint solve), solve_damped (near the wrist singularity).
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "robot/joint_velocity.hpp"
#include "robot/kuka361.hpp"

int main(int argc, char** argv) {
  using namespace visforce;
  if (argc != 3) {
    std::fprintf(stderr, "usage: callgrind_core fk|kinematics|solve|solve_damped N\n");
    return 2;
  }
  const char* kernel = argv[1];
  const int n = std::atoi(argv[2]);
  const robot::Kuka361 model;
  JointVec q;
  q << 0.3, 0.4, 1.0, -0.2, 0.6, 0.5;
  Twist V;
  V << 10, -5, 2, 0.01, 0.02, 0.05;
  double acc = 0.0;
  if (std::strcmp(kernel, "fk") == 0) {
    for (int i = 0; i < n; ++i, q[0] += 1e-6) acc += model.fk(q).translation().x();
  } else if (std::strcmp(kernel, "kinematics") == 0) {
    for (int i = 0; i < n; ++i, q[0] += 1e-6) acc += model.kinematics(q).J_ee(0, 0);
  } else if (std::strcmp(kernel, "solve") == 0 || std::strcmp(kernel, "solve_damped") == 0) {
    if (std::strcmp(kernel, "solve_damped") == 0) q[4] = 0.01;
    const Mat6 J = model.jacobian_ee(q);
    for (int i = 0; i < n; ++i, V[0] += 1e-6) {
      acc += robot::twist_to_joint_velocities(J, V, JointVec::Ones()).qdot[0];
    }
  } else {
    std::fprintf(stderr, "unknown kernel %s\n", kernel);
    return 2;
  }
  std::printf("%s x %d: checksum %.6g\n", kernel, n, acc);
  return 0;
}
