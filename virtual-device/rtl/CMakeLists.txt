# The SAR ADC: SystemVerilog RTL Verilated into its own static library (hil_adc_rtl) and a C++
# wrapper (hil_sar_adc) that owns the model and the analog half (sample-and-hold, comparator,
# reference DAC). Users link hil_sar_adc only; Verilator headers stay private to it.
# verilate() comes from the verilator package found in scripts/cmake/HilDependencies.cmake.

add_library(hil_adc_rtl STATIC)
verilate(hil_adc_rtl
  PREFIX Vsar_adc
  TOP_MODULE sar_adc
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sar_adc.sv
  # The model is clocked ~20k times per simulated second: optimise, and take the X shortcuts
  # (the RTL resets every register, so X handling never shows).
  VERILATOR_ARGS -Wall -O3 --x-assign fast --x-initial fast --noassert)
# Generated code and Verilator's runtime are not ours to fix: their warnings must not fail a
# build that promotes warnings to errors.
target_compile_options(hil_adc_rtl PRIVATE -w)
# Consumers include the Verilator runtime headers as system headers (no warnings from them).
set_target_properties(hil_adc_rtl PROPERTIES SYSTEM ON)
# The runtime's thread support needs pthreads even in a single-threaded model.
target_link_libraries(hil_adc_rtl PUBLIC Threads::Threads)

add_library(hil_sar_adc STATIC src/sar_adc.cpp)
target_include_directories(hil_sar_adc PUBLIC include)
# PRIVATE: the public header has no Verilator types; static linking still carries the library.
target_link_libraries(hil_sar_adc PRIVATE hil_adc_rtl hil_analog)
# verilate() defines these only for its own target; verilated.h tests them.
target_compile_definitions(hil_sar_adc PRIVATE
  VM_COVERAGE=0 VM_SC=0 VM_TRACE=0 VM_TRACE_VCD=0 VM_TRACE_FST=0)

# Verilator spreads one eval() over several translation units (scheduler, triggers, logic), so
# the per-clock cost is mostly call overhead; link-time optimisation inlines it together with
# the wrapper's clock loop (about a third fewer instructions per clock). GCC only: its linker
# plugin resolves the LTO objects even when the final executable is linked without -flto.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  include(CheckIPOSupported)
  check_ipo_supported(RESULT hil_adc_ipo_supported OUTPUT hil_adc_ipo_output LANGUAGES CXX)
  if(hil_adc_ipo_supported)
    set_target_properties(hil_adc_rtl hil_sar_adc PROPERTIES INTERPROCEDURAL_OPTIMIZATION ON)
  endif()
endif()

# The traced model, for `hil run --trace` (docs/waveforms.md): the same RTL under a wrapper that adds
# the analog voltages as real-valued ports, Verilated a second time with Verilator's FST writer. It is
# its own target so that the untraced model above keeps its speed (no trace code in its eval) and its
# bits; hil_adc_waveform drives it as a copy of the untraced model, with the same inputs.
add_library(hil_adc_rtl_waveform STATIC)
verilate(hil_adc_rtl_waveform
  PREFIX Vsar_adc_waveform
  TOP_MODULE sar_adc_waveform
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sar_adc_waveform.vlt
          ${CMAKE_CURRENT_SOURCE_DIR}/sar_adc.sv
          ${CMAKE_CURRENT_SOURCE_DIR}/sar_adc_waveform.sv
  TRACE_FST
  VERILATOR_ARGS -Wall -O3 --x-assign fast --x-initial fast --noassert --timescale 1ns/1ns)
target_compile_options(hil_adc_rtl_waveform PRIVATE -w)
# Verilator's bundled FST writer (gtkwave's fstapi.c, compiled into this target) stores through
# misaligned pointers on purpose; UBSan's alignment check would stop every traced run of a sanitized build.
if(HIL_SANITIZE)
  target_compile_options(hil_adc_rtl_waveform PRIVATE -fno-sanitize=alignment)
endif()
set_target_properties(hil_adc_rtl_waveform PROPERTIES SYSTEM ON)
target_link_libraries(hil_adc_rtl_waveform PUBLIC Threads::Threads)

add_library(hil_adc_waveform STATIC src/adc_waveform.cpp)
target_include_directories(hil_adc_waveform PUBLIC include)
target_link_libraries(hil_adc_waveform PUBLIC hil_sar_adc PRIVATE hil_adc_rtl_waveform)
target_compile_definitions(hil_adc_waveform PRIVATE
  VM_COVERAGE=0 VM_SC=0 VM_TRACE=1 VM_TRACE_VCD=0 VM_TRACE_FST=1)
