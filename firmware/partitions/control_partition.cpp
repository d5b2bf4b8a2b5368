#include "partitions/control_partition.hpp"

namespace visforce::partitions {

void ControlPartition::step(TimeUs now_us) {
  ++steps_;
  last_step_us_ = now_us;
}

}  // namespace visforce::partitions
