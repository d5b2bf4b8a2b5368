# The skills' scenario acceptance tests (issue 8): each runs `visforce-emu run` in lockstep on a
# seeded scenario and checks the Done-when numbers with skill_check.py. Labelled `scenario`.
# Included from test/CMakeLists.txt (or test/scenario/CMakeLists.txt once it exists).
set(_skill_dir ${CMAKE_CURRENT_LIST_DIR})
set(_emu_scenarios ${PROJECT_SOURCE_DIR}/host_emu/scenarios)

function(visforce_skill_scenario name)
  cmake_parse_arguments(S "" "SCENARIO;COMPARE" "SET;EXPECT;SPECIAL" ${ARGN})
  set(args --emu $<TARGET_FILE:visforce-emu> --scenario ${S_SCENARIO}
           --out ${CMAKE_BINARY_DIR}/scenario-runs/${name})
  if(S_COMPARE)
    list(APPEND args --compare ${S_COMPARE})
  endif()
  foreach(s IN LISTS S_SET)
    list(APPEND args --set ${s})
  endforeach()
  foreach(e IN LISTS S_EXPECT)
    list(APPEND args --expect ${e})
  endforeach()
  foreach(e IN LISTS S_SPECIAL)
    list(APPEND args --special ${e})
  endforeach()
  add_test(NAME scenario.${name} COMMAND /usr/bin/python3 ${_skill_dir}/skill_check.py ${args})
  set_tests_properties(scenario.${name} PROPERTIES LABELS "scenario" TIMEOUT 300)
endfunction()

if(TARGET visforce-emu)
  # §6.5: feedback only at 25 mm/s — contact loss or forces far from 30 N (the book: both, and
  # up to about 60 N).
  visforce_skill_scenario(skill_sine_feedback_25
    SCENARIO ${_emu_scenarios}/sine_feedback.toml
    EXPECT "force.max_abs_error_N>=20")
  # §6.3 program with feedforward at 25 mm/s: max error ≤ 10 N, no contact loss, the logged
  # path on the actual tool path within 1 mm (Fig. 6.10 bottom).
  visforce_skill_scenario(skill_sine_feedforward_25
    SCENARIO ${_emu_scenarios}/sine_feedforward.toml
    EXPECT "outcome==\"completed\"" "force.max_abs_error_N<=10" "force.contact_lost_s==0"
           "truth.contact_lost_s==0" "path.match_max_error_mm<=1" "distance_mm>=549")
  # ... and at 75 mm/s: no contact loss.
  visforce_skill_scenario(skill_sine_feedforward_75
    SCENARIO ${_emu_scenarios}/sine_feedforward.toml
    SET "task.x.velocity=75"
    EXPECT "outcome==\"completed\"" "force.contact_lost_s==0" "truth.contact_lost_s==0")
  # The same on the seeds that stopped with sensor_overload before (issue 16: 3, 6 and 8 of 1-8;
  # 20 of 20 seeds complete now), and never the task speed limit: the true speed stays below it.
  foreach(seed 3 6 8)
    visforce_skill_scenario(skill_sine_feedforward_75_seed_${seed}
      SCENARIO ${_emu_scenarios}/sine_feedforward.toml
      SET "task.x.velocity=75" "scenario.seed=${seed}"
      EXPECT "outcome==\"completed\"" "force.contact_lost_s==0" "truth.contact_lost_s==0"
             "speed.max_mm_s<=100")
  endforeach()
  # Beyond the book (issue 16, item 3): the adaptive cruise speed on E.1, a seeded sample of the
  # 20-seed campaign (tools/scripts/adaptive_speed.py, docs/skills.md): within 10 N, no contact
  # loss, faster than the best constant set-point within the same bound (45 mm/s: 44.1 mm/s mean,
  # 12.5 s).
  foreach(seed 2 11 17)
    visforce_skill_scenario(skill_sine_adaptive_seed_${seed}
      SCENARIO ${_emu_scenarios}/sine_adaptive.toml
      SET "scenario.seed=${seed}"
      EXPECT "outcome==\"completed\"" "force.contact_lost_s==0" "truth.contact_lost_s==0"
             "force.max_abs_error_N<=10" "speed.mean_mm_s>=50" "force.following_s<=11.5" "distance_mm>=549")
  endforeach()
  # §7.4, Fig. 7.7: force only round the 90° corner: acceptable at 10 mm/s, not at 20 mm/s.
  visforce_skill_scenario(skill_corner_force_only_10
    SCENARIO ${_emu_scenarios}/corner_force_only.toml
    SET "task.x.velocity=10"
    EXPECT "outcome==\"completed\"" "force.contact_lost_s==0" "force.max_abs_error_N<=20")
  visforce_skill_scenario(skill_corner_force_only_20
    SCENARIO ${_emu_scenarios}/corner_force_only.toml
    SET "task.x.velocity=20"
    EXPECT "force.max_abs_error_N>20")
  # §7.2-§7.4: the corner detected, taken and left at 50 mm/s normal speed, no contact loss,
  # normal force within 15-45 N.
  visforce_skill_scenario(skill_corner_vision_50
    SCENARIO ${_emu_scenarios}/corner_vision.toml
    EXPECT "outcome==\"completed\"" "force.contact_lost_s==0" "truth.contact_lost_s==0"
           "force.min_N>=15" "force.max_N<=45"
    SPECIAL corner_taken)
  # Beyond the book (§7.4): the look-ahead on the top lines lets the normal speed exceed the
  # centre-lines limit (50 mm/s): at 80 mm/s the corner is still caught and taken.
  visforce_skill_scenario(skill_corner_vision_lookahead_80
    SCENARIO ${_emu_scenarios}/corner_vision.toml
    SET "task.x.velocity=80"
    EXPECT "outcome==\"completed\"" "force.contact_lost_s==0" "force.min_N>=15" "force.max_N<=45"
    SPECIAL corner_taken)
  # §4.5.1 / §8.2: the global traded task 1.1-1.11, each subtask ending by its until-condition.
  visforce_skill_scenario(skill_traded_eol
    SCENARIO ${_emu_scenarios}/traded_eol.toml
    EXPECT "outcome==\"completed\"" "force.contact_lost_s==0"
    SPECIAL subtasks_in_order)
  # §8.3: guarded approach with shared force + vision: contact without the force overshooting by
  # more than 20 % of |F_d|, at least three times faster than force only from the same start.
  visforce_skill_scenario(skill_guarded_approach
    SCENARIO ${_emu_scenarios}/guarded_approach.toml
    COMPARE ${_emu_scenarios}/guarded_approach_force_only.toml
    EXPECT "outcome==\"completed\""
    SPECIAL guarded_faster)
  # Appendix C: the curvature of the logged path on the constant-curvature plate E.2 at 40 mm/s,
  # for m = 15, 11, 9, 5 (plot: scenario-runs/skill_constant_curved_40/curvature.png); within
  # 5 % on the arcs for m >= 9. (45, 70, 110 mm/s: tools/scripts/skill_curvature.py, see
  # docs/skills.md.)
  visforce_skill_scenario(skill_constant_curved_40
    SCENARIO ${_emu_scenarios}/constant_curved.toml
    EXPECT "outcome==\"completed\"" "force.contact_lost_s==0"
    SPECIAL curvature_m9)
  # §8.4, TASK 5b: the door edge followed for 250 mm at 10 mm/s with the lateral camera (E.4),
  # contact kept throughout, the tool normal within 2° of the surface normal (zero torques
  # about tx and ty); the force's mean and oscillation are reported.
  visforce_skill_scenario(skill_door_polishing
    SCENARIO ${_emu_scenarios}/door_polishing.toml
    EXPECT "outcome==\"completed\"" "distance_mm>=249" "force.contact_lost_s==0" "truth.contact_lost_s==0"
    SPECIAL door_normal)
  # §5.1.3, §5.2, §5.3.5: rectangle alignment from 21.6 mm off-centre, 10° about z, 10° tilt:
  # the four steps of Fig. 5.5 end in order, the camera ends centred within 1 px and its optical
  # axis within 0.5° of the marker's normal (truth from world.csv).
  visforce_skill_scenario(skill_alignment_rectangle
    SCENARIO ${_emu_scenarios}/alignment_rectangle.toml
    EXPECT "outcome==\"completed\""
    SPECIAL alignment_steps)
endif()
