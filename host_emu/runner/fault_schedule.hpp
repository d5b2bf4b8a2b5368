#pragma once
// Random fault schedules for the fault campaign (docs/safety.md, "Fault campaign"): one to
// three faults of distinct kinds, each with arguments drawn within the campaign's ranges and a
// window anywhere in the task, written as `--fault` arguments so that the command line of a run
// reproduces it exactly.

#include <string>
#include <vector>

#include "plant/random.hpp"

namespace visforce::emu {

struct ScheduledFault {
  std::string kind;
  std::string arg;  ///< the --fault argument, e.g. "can_burst:frames=12,period_s=0.5@3.200-4.100"
  double from_s = 0.0;
  double to_s = -1.0;  ///< -1: to the end of the run
};

/// The range the campaign draws a parameter from: the documented range (fault_kinds()), with
/// the unbounded ones capped (docs/safety.md gives the caps and why), and whether it is whole.
struct CampaignRange {
  double lo, hi;
  bool integer;
};
CampaignRange campaign_range(const std::string& kind, const std::string& param);

/// `count` faults (1..3) of distinct kinds over a task of `task_time_s` seconds.
std::vector<ScheduledFault> random_fault_schedule(Xoshiro256& rng, int count, double task_time_s);

}  // namespace visforce::emu
