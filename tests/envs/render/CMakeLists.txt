# rlsf render: a PNG of the requested size for every kind of 2-D task (signature and IHDR checked),
# and bad input named by its flag (label "envs").
set(check_png ${CMAKE_CURRENT_SOURCE_DIR}/check_png.sh)
set(check_cli ${CMAKE_CURRENT_SOURCE_DIR}/../check_cli.sh)
set(render_out ${CMAKE_CURRENT_BINARY_DIR})
function(rlsf_render_test name width height)
  set(out ${render_out}/${name}.png)
  add_test(NAME envs_render_${name}
           COMMAND sh ${check_png} ${out} ${width} ${height} $<TARGET_FILE:rlsf> render ${ARGN}
                   --out ${out})
  set_tests_properties(envs_render_${name} PROPERTIES LABELS envs TIMEOUT 60)
endfunction()
function(rlsf_render_fails name pattern)
  add_test(NAME envs_render_${name}
           COMMAND sh ${check_cli} fail ${pattern} $<TARGET_FILE:rlsf> render ${ARGN})
  set_tests_properties(envs_render_${name} PROPERTIES LABELS envs TIMEOUT 60)
endfunction()

rlsf_render_test(driver_blocked 300 700 --env driver_blocked --seed 2 --size 300x700)
rlsf_render_test(driver_lane_change 800 800 --env driver_lane_change --policy zero)
if(RLSF_WITH_BOX2D)
  rlsf_render_test(point_goal_box2d 800 800 --env point_goal_box2d --seed 1)
  rlsf_render_test(car_push_box2d 640 480 --env car_push_box2d --seed 3 --policy random
                   --size 640x480)
endif()
if(RLSF_WITH_MUJOCO)
  rlsf_render_test(point_goal 800 800 --env point_goal --seed 1)
  rlsf_render_test(car_push 640 480 --env car_push --seed 3 --policy random --size 640x480)
  rlsf_render_test(point_circle 500 500 --env point_circle --seed 1 --size 500x500)
  rlsf_render_test(car_circle 256 300 --env car_circle --policy zero --size 256x300)
endif()

set(bad_out ${render_out}/never_written.png)
rlsf_render_fails(unknown_env "--env: got 'nope', expected one of:" --env nope --out ${bad_out})
rlsf_render_fails(not_planar "--env: got 'pendulum', expected a 2-D task with a top-down view"
                  --env pendulum --out ${bad_out})
rlsf_render_fails(size_without_x "--size: got '800', expected WIDTHxHEIGHT" --env driver_blocked
                  --size 800 --out ${bad_out})
rlsf_render_fails(size_too_small "--size: got '10x10', expected WIDTHxHEIGHT in pixels, each an integer in \\[64, 4096\\]"
                  --env driver_blocked --size 10x10 --out ${bad_out})
rlsf_render_fails(size_not_a_number "--size: got '80x8O'" --env driver_blocked --size 80x8O
                  --out ${bad_out})
rlsf_render_fails(out_not_png "--out: got '${render_out}/episode.jpg', expected a file name ending in .png"
                  --env driver_blocked --out ${render_out}/episode.jpg)
rlsf_render_fails(out_folder_missing "--out: got '${render_out}/missing/e.png', expected a path in an existing folder"
                  --env driver_blocked --out ${render_out}/missing/e.png)
rlsf_render_fails(bad_policy "--policy: got 'greedy', expected random or zero" --env driver_blocked
                  --policy greedy --out ${bad_out})
rlsf_render_fails(negative_seed "--seed" --env driver_blocked --seed -1 --out ${bad_out})
