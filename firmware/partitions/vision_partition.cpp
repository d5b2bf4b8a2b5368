#include "partitions/vision_partition.hpp"

namespace visforce::partitions {

void VisionPartition::step(TimeUs now_us) {
  ++steps_;
  last_step_us_ = now_us;
}

}  // namespace visforce::partitions
