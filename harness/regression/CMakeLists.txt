# hil_regression: CI firmware regression: a scenario's expectations, suites of scenarios.
add_library(hil_regression STATIC
  src/expectations.cpp
  src/suite.cpp
  src/streams.cpp
  src/golden.cpp)
target_include_directories(hil_regression PUBLIC include)
target_link_libraries(hil_regression PUBLIC hil_run hil_radio hil_report yaml-cpp nlohmann_json::nlohmann_json)
