# isect::kernels — the header-only kernels (namespace isect). Includes no Embree.
add_library(isect_kernels INTERFACE)
add_library(isect::kernels ALIAS isect_kernels)
set_target_properties(isect_kernels PROPERTIES EXPORT_NAME kernels)
target_include_directories(isect_kernels INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(isect_kernels INTERFACE glm::glm)
target_compile_features(isect_kernels INTERFACE cxx_std_20)
target_compile_options(isect_kernels INTERFACE -ffp-contract=off)

# isect::dispatch — every variant instantiated once per ISA, one translation unit per ISA with
# that ISA's flags, plus run-time CPU detection and the registry.
set(ISECT_ISA_FLAGS_0 "")
set(ISECT_ISA_FLAGS_1 -march=x86-64-v2)
set(ISECT_ISA_FLAGS_2 -march=x86-64-v3)
# GCC 12 reports its own AVX-512 intrinsics (_mm512_undefined_*, the __Y = __Y idiom) as (maybe-)uninitialized.
set(ISECT_ISA_FLAGS_3 -march=x86-64-v4 -mprefer-vector-width=512 -Wno-uninitialized)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND ISECT_ISA_FLAGS_3 -Wno-maybe-uninitialized)
endif()
# GCC scalarizes a local aggregate (a precomputed ray, a broadcast primitive) into registers only
# up to a size that K = 8 and 16 lanes exceed; beyond it the structs go through memory, with a
# `rep movs` per packet of rays. The trace loops hold a handful of them, so the limit is raised.
set(ISECT_ISA_COMMON_FLAGS "")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(ISECT_ISA_COMMON_FLAGS --param=sra-max-scalarization-size-Ospeed=4096)
endif()
set(ISECT_FAMILIES box triangle quadric sphere_block shape_block)
set(isa_objects)
foreach(isa RANGE 0 3)
  foreach(family IN LISTS ISECT_FAMILIES)
    set(obj isect_dispatch_${family}_${isa})
    add_library(${obj} OBJECT dispatch/src/${family}_isa.cpp)
    target_compile_definitions(${obj} PRIVATE ISECT_TARGET_ISA=${isa})
    target_compile_options(${obj} PRIVATE ${ISECT_ISA_FLAGS_${isa}} ${ISECT_ISA_COMMON_FLAGS})
    target_include_directories(${obj} PRIVATE dispatch/include dispatch/src)
    target_link_libraries(${obj} PRIVATE isect_kernels)
    set_target_properties(${obj} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    if(family STREQUAL "triangle" AND CMAKE_CXX_FLAGS MATCHES "sanitize=[a-z,]*address")
      # ASan's use-after-scope marks on the many inlined locals of the trace loops make GCC 12's
      # register allocator take ~15 min per unit (2 min without); the loops keep no pointer to
      # a local beyond its scope, and the rest of ASan stays on.
      target_compile_options(${obj} PRIVATE -fno-sanitize-address-use-after-scope)
    endif()
    if(CMAKE_CXX_FLAGS MATCHES "sanitize=[a-z,-]*undefined")
      # UBSan's pointer-overflow check on every SIMD load and store address makes clang 14 take
      # about four times longer on these units (quadric, ISA 3: 97 s, 31 s without it). Their
      # addresses are a batch's base pointer plus a lane index below its padded size, and ASan
      # still checks every access they make; the rest of UBSan stays on (docs/reliability.md).
      target_compile_options(${obj} PRIVATE -fno-sanitize=pointer-overflow)
    endif()
    list(APPEND isa_objects $<TARGET_OBJECTS:${obj}>)
  endforeach()
endforeach()

add_library(isect_dispatch STATIC dispatch/src/dispatch.cpp ${isa_objects})
add_library(isect::dispatch ALIAS isect_dispatch)
set_target_properties(isect_dispatch PROPERTIES EXPORT_NAME dispatch POSITION_INDEPENDENT_CODE ON)
target_include_directories(isect_dispatch PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/dispatch/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE dispatch/src)
target_link_libraries(isect_dispatch PUBLIC isect_kernels)

install(TARGETS isect_kernels isect_dispatch EXPORT isectTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/isect dispatch/include/isect DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# The per-ISA flags, for the other per-ISA units (tests/CMakeLists.txt, perf/CMakeLists.txt).
foreach(isa RANGE 0 3)
  set(ISECT_ISA_FLAGS_${isa} "${ISECT_ISA_FLAGS_${isa}}" PARENT_SCOPE)
endforeach()
set(ISECT_ISA_COMMON_FLAGS "${ISECT_ISA_COMMON_FLAGS}" PARENT_SCOPE)
