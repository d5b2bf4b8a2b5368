#include "partitions/skill_hooks.hpp"

// The skills layer registers its skills by providing this header (docs/architecture.md,
// "Partitions and skills"); until it exists every skill is "not available".
#if __has_include("skills/registry.hpp")
#include "skills/registry.hpp"
#define VISFORCE_HAVE_SKILL_REGISTRY 1
#else
#define VISFORCE_HAVE_SKILL_REGISTRY 0
#endif

namespace visforce::partitions {

namespace {
bool is_entry(SkillId id) { return id != SkillId::none && id != SkillId::unknown; }

bool same(const char* a, const char* b) {
  for (; *a != '\0' && *b != '\0'; ++a, ++b) {
    if (*a != *b) return false;
  }
  return *a == *b;
}
}  // namespace

bool SkillRegistry::set(SkillId id, const SkillHooks* hooks) {
  if (!is_entry(id)) return false;
  hooks_[static_cast<int>(id)] = hooks;
  return true;
}

const SkillHooks* SkillRegistry::find(SkillId id) const {
  return is_entry(id) ? hooks_[static_cast<int>(id)] : nullptr;
}

int SkillRegistry::size() const {
  int n = 0;
  for (const SkillHooks* h : hooks_) n += h != nullptr ? 1 : 0;
  return n;
}

SkillRegistry builtin_skills() {
  SkillRegistry r;
#if VISFORCE_HAVE_SKILL_REGISTRY
  for (int i = 1; i < kSkillCount; ++i) {
    const auto id = static_cast<SkillId>(i);
    r.set(id, visforce::skills::find_skill(id));
  }
#endif
  return r;
}

SkillId skill_from_name(const char* name) {
  if (name == nullptr || *name == '\0') return SkillId::none;
  for (int i = 1; i < kSkillCount; ++i) {
    const auto id = static_cast<SkillId>(i);
    if (same(name, to_string(id))) return id;
  }
  return SkillId::unknown;
}

namespace {
// A condition on a vision feature measured in the camera frame.
bool reads_camera_feature(const tff::Condition& c) {
  for (int i = 0; i < c.count; ++i) {
    const tff::Comparison& k = c.items[i];
    if (k.in_camera_frame &&
        (k.subject == tff::Subject::feature_distance || k.subject == tff::Subject::feature_angle)) {
      return true;
    }
  }
  return false;
}
}  // namespace

SkillId skill_for(const tff::SubtaskSpec& s) {
  if (!s.skill.empty()) return skill_from_name(s.skill.c_str());
  if (s.relation == tff::TaskFrameRelation::variable_visual_servoing) return SkillId::contour_following;
  // SUBTASK 1.8 of §4.5.1 as printed: a variable relation whose subtask ends on a camera-frame
  // feature uses the free rotation about the tool axis to put the camera over the contour.
  if (s.relation == tff::TaskFrameRelation::variable && reads_camera_feature(s.until)) return SkillId::camera_positioning;
  return SkillId::none;
}

}  // namespace visforce::partitions
