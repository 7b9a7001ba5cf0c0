# Checks the include rules of docs/architecture.md: a module's sources may include the public headers of
# the modules below it, never of a module above it or beside it.
#   cmake -DROOT=<source tree> -P scripts/cmake/check_layers.cmake
# Fails (non-zero exit) naming every file, line and include that breaks a rule.

cmake_minimum_required(VERSION 3.25)

if(NOT ROOT)
  message(FATAL_ERROR "check_layers: pass -DROOT=<source tree>")
endif()

# Where each module's sources live (first match wins, so the firmware's host HAL comes before the firmware).
set(module_dirs
  "proto=proto"
  "rig=motion-rig-sim"
  "device=virtual-device"
  "firmware_host=firmware-under-test/hal/host"
  "firmware=firmware-under-test"
  "report=harness/report"
  "radio=harness/radio"
  "reconstruction=harness/analysis/reconstruction"
  "analysis=harness/analysis"
  "run=harness/run"
  "calibrate=harness/calibrate"
  "faults=harness/faults"
  "campaign=harness/campaign"
  "regression=harness/regression"
  "cli=harness/cli")

# Which module owns an include path "hil/<prefix>/...".
set(header_owner
  "v1=proto" "transport=proto"
  "rig=rig" "device=device" "firmware_host=firmware_host"
  "report=report" "radio=radio" "reconstruction=reconstruction" "analysis=analysis"
  "run=run" "calibrate=calibrate" "faults=faults" "campaign=campaign" "regression=regression")

# What each module may include besides itself: the modules below it.
set(allowed_proto "")
set(allowed_device "proto")
set(allowed_rig "proto;device")            # the rig draws its random numbers from the device's seeded rng
set(allowed_firmware "")                   # C11: its own headers and hal.h only (no hil/ header at all)
set(allowed_firmware_host "proto")
set(allowed_report "proto")                # a leftover's owner is alive: the transport's process check
set(allowed_radio "report;device;proto")
set(allowed_reconstruction "")
set(allowed_analysis "reconstruction;radio;report;rig;device;proto")
set(allowed_run "analysis;reconstruction;radio;report;rig;device;firmware_host;proto")
set(allowed_calibrate "run;analysis;reconstruction;radio;report;rig;device;proto")
set(allowed_faults "calibrate;run;analysis;reconstruction;radio;report;rig;device;proto")
set(allowed_campaign "faults;calibrate;run;analysis;reconstruction;radio;report;rig;device;proto")
set(allowed_regression "campaign;faults;calibrate;run;analysis;reconstruction;radio;report;rig;device;proto")
set(allowed_cli "regression;campaign;faults;calibrate;run;analysis;reconstruction;radio;report;rig;device;firmware_host;proto")

function(lookup list key out)
  set(value "")
  foreach(pair IN LISTS ${list})
    string(REPLACE "=" ";" kv "${pair}")
    list(GET kv 0 k)
    list(GET kv 1 v)
    if(k STREQUAL key)
      set(value "${v}")
      break()
    endif()
  endforeach()
  set(${out} "${value}" PARENT_SCOPE)
endfunction()

function(module_of file out)
  file(RELATIVE_PATH rel "${ROOT}" "${file}")
  set(found "")
  foreach(pair IN LISTS module_dirs)
    string(REPLACE "=" ";" kv "${pair}")
    list(GET kv 0 module)
    list(GET kv 1 dir)
    string(LENGTH "${dir}/" n)
    string(SUBSTRING "${rel}" 0 ${n} head)
    if(head STREQUAL "${dir}/")
      set(found "${module}")
      break()
    endif()
  endforeach()
  set(${out} "${found}" PARENT_SCOPE)
endfunction()

set(violations 0)
set(checked 0)
foreach(pair IN LISTS module_dirs)
  string(REPLACE "=" ";" kv "${pair}")
  list(GET kv 1 dir)
  file(GLOB_RECURSE sources "${ROOT}/${dir}/*.cpp" "${ROOT}/${dir}/*.hpp" "${ROOT}/${dir}/*.c" "${ROOT}/${dir}/*.h")
  foreach(file IN LISTS sources)
    module_of("${file}" module)
    list(GET kv 0 dir_module)
    if(NOT module STREQUAL dir_module)
      continue()  # a nested module's file is checked under its own entry
    endif()
    math(EXPR checked "${checked} + 1")
    file(STRINGS "${file}" lines)
    set(line_number 0)
    foreach(line IN LISTS lines)
      math(EXPR line_number "${line_number} + 1")
      if(NOT line MATCHES "^[ \t]*#[ \t]*include[ \t]*\"([^\"]+)\"")
        continue()
      endif()
      set(included "${CMAKE_MATCH_1}")
      file(RELATIVE_PATH rel "${ROOT}" "${file}")
      if(included MATCHES "^hil/([a-z0-9_]+)/")
        lookup(header_owner "${CMAKE_MATCH_1}" owner)
        if(owner STREQUAL "")
          message(SEND_ERROR "${rel}:${line_number}: includes \"${included}\", a header no module owns")
          math(EXPR violations "${violations} + 1")
        elseif(NOT owner STREQUAL module AND NOT owner IN_LIST allowed_${module})
          message(SEND_ERROR "${rel}:${line_number}: module '${module}' includes \"${included}\" of module "
                             "'${owner}', which is not below it (docs/architecture.md)")
          math(EXPR violations "${violations} + 1")
        endif()
      elseif(NOT included MATCHES "^hil/" AND module MATCHES "^(report|radio|analysis|run|calibrate|campaign|cli)$"
             AND NOT included MATCHES "^\\.\\./")
        # a harness library's own private header sits beside its sources; anything else must be hil/<job>/
        get_filename_component(here "${file}" DIRECTORY)
        if(NOT EXISTS "${here}/${included}")
          message(SEND_ERROR "${rel}:${line_number}: includes \"${included}\", which is neither beside it nor a "
                             "module's public header")
          math(EXPR violations "${violations} + 1")
        endif()
      endif()
    endforeach()
  endforeach()
endforeach()

if(checked EQUAL 0)
  message(FATAL_ERROR "check_layers: no source found under ${ROOT}")
endif()
if(violations GREATER 0)
  message(FATAL_ERROR "check_layers: ${violations} include(s) break the layering, in ${checked} files")
endif()
message(STATUS "check_layers: ${checked} files, every include points downward")
