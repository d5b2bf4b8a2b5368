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

SkillId skill_for(const tff::SubtaskSpec& s) {
  if (!s.skill.empty()) return skill_from_name(s.skill.c_str());
  if (s.relation == tff::TaskFrameRelation::variable_visual_servoing) return SkillId::contour_following;
  return SkillId::none;
}

}  // namespace visforce::partitions
