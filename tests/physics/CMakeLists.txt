rods_add_gtest(NAME physics_contact_tests
  SOURCES collision_test.cpp conservation_test.cpp overdamped_test.cpp sphere_chain_test.cpp
  LABELS physics LIBS rods::engine TIMEOUT 600)
rods_add_gtest(NAME physics_channel_tests
  SOURCES channel_test.cpp determinism_test.cpp aspect_ratio_order_test.cpp growth_scaling_test.cpp
  LABELS physics LIBS rods::engine TIMEOUT 900 WHOLE)
