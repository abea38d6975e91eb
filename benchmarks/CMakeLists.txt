# Google Benchmark suite of the box and triangle kernels (isect_benchmarks). Timing helpers,
# baselines and the workloads come from isect::perf; the box and triangle kernels are instantiated
# here once per ISA, one translation unit per family and ISA compiled with that ISA's flags (the
# same flags as kernels/CMakeLists.txt).
set(ISECT_BENCH_ISA_FLAGS_0 "")
set(ISECT_BENCH_ISA_FLAGS_1 -march=x86-64-v2)
set(ISECT_BENCH_ISA_FLAGS_2 -march=x86-64-v3)
set(ISECT_BENCH_ISA_FLAGS_3 -march=x86-64-v4 -mprefer-vector-width=512 -Wno-uninitialized)
set(bench_isa_objects)
foreach(isa RANGE 0 3)
  foreach(family box triangle)
    add_library(isect_bench_${family}_${isa} OBJECT ${family}_isa.cpp)
    target_compile_definitions(isect_bench_${family}_${isa} PRIVATE ISECT_BENCH_ISA=${isa})
    # -Wno-(maybe-)uninitialized: GCC 12's avx512fintrin.h passes _mm512_undefined_ps() to the masked
    # min/max builtins and then warns about it (GCC bug 105593); the warning says nothing about our code.
    target_compile_options(isect_bench_${family}_${isa} PRIVATE ${ISECT_BENCH_ISA_FLAGS_${isa}} -Wno-maybe-uninitialized)
    target_link_libraries(isect_bench_${family}_${isa} PRIVATE isect_perf)
    list(APPEND bench_isa_objects $<TARGET_OBJECTS:isect_bench_${family}_${isa}>)
  endforeach()
endforeach()

add_executable(isect_benchmarks main.cpp ${bench_isa_objects})
target_link_libraries(isect_benchmarks PRIVATE isect_perf isect_dispatch benchmark::benchmark)
