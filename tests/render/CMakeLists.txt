# The drawing module (label "envs", beside the tasks it draws).
rlsf_add_test(render_test SOURCES render_test.cpp DEPS rlsf_render LABELS envs)
