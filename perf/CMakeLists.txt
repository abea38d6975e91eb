# isect::perf — the timing harness (`isect bench`, benchmarks/): perf::measure, the bandwidth
# probe, the plain compiler-vectorized baselines, run_bench, run_crossover, run_obligations and run_roof (the compute-roof probe).
add_library(isect_perf STATIC src/timer.cpp src/workload.cpp src/bench.cpp src/crossover.cpp src/embree_column.cpp
            src/native.cpp src/native_double.cpp src/obligations.cpp src/roof.cpp)
add_library(isect::perf ALIAS isect_perf)
target_include_directories(isect_perf PUBLIC include)
target_link_libraries(isect_perf PUBLIC isect_dispatch nlohmann_json::nlohmann_json PRIVATE isect_embree_ref)

# The compute-roof probe (roof.h) times the SIMD layer's operations at each width: one translation
# unit per ISA with the kernels' flags for it (kernels/CMakeLists.txt), as the kernels are built.
foreach(isa RANGE 0 3)
  add_library(isect_perf_roof_${isa} OBJECT src/roof_isa.cpp)
  target_compile_definitions(isect_perf_roof_${isa} PRIVATE ISECT_ROOF_ISA=${isa})
  target_compile_options(isect_perf_roof_${isa} PRIVATE ${ISECT_ISA_FLAGS_${isa}} ${ISECT_ISA_COMMON_FLAGS})
  target_include_directories(isect_perf_roof_${isa} PRIVATE include)
  target_link_libraries(isect_perf_roof_${isa} PRIVATE isect::kernels nlohmann_json::nlohmann_json isect_dispatch)
  target_sources(isect_perf PRIVATE $<TARGET_OBJECTS:isect_perf_roof_${isa}>)
endforeach()

# The baselines are "what the compiler does on its own": -O3 and every instruction this CPU has.
# -ffp-contract=off comes from the global options and is repeated here because it must hold.
# -fno-math-errno: without it GCC guards every sqrt with a call that may set errno, which is control
# flow and keeps the sphere loops scalar; sqrt's result is the same IEEE square root either way.
set_source_files_properties(src/native.cpp PROPERTIES COMPILE_OPTIONS
                            "-O3;-march=native;-ffp-contract=off;-fno-math-errno")
# The double Möller bar also needs -fno-trapping-math to be vectorized at all (native_double.cpp).
set_source_files_properties(src/native_double.cpp PROPERTIES COMPILE_OPTIONS
                            "-O3;-march=native;-ffp-contract=off;-fno-math-errno;-fno-trapping-math")

# tests/perf_test.cpp is built by tests/CMakeLists.txt, which is read after this directory and
# does not know isect_perf; link it once the top-level directory has created every target.
function(isect_perf_link_test)
  if(TARGET perf_test)
    target_link_libraries(perf_test PRIVATE isect_perf)
  endif()
endfunction()
if(TARGET perf_test)
  isect_perf_link_test()
else()
  cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL isect_perf_link_test)
endif()

# Command-line front end of run_bench (the same library `isect bench` calls).
add_executable(isect_perf_bench tools/perf_bench.cpp)
target_link_libraries(isect_perf_bench PRIVATE isect_perf)
