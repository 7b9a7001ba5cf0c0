# hil_faults: the outcome of a faulty run against its golden twin (docs/fault-injection.md, "Outcomes").
add_library(hil_faults STATIC
  src/outcome.cpp
  src/golden_twin.cpp)
target_include_directories(hil_faults PUBLIC include)
target_link_libraries(hil_faults PUBLIC hil_run hil_report nlohmann_json::nlohmann_json)
