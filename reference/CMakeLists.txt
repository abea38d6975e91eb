# isect::reference — exact ground truth (GMP rationals, MPFR rounding). Owned by reference/.
file(GLOB ISECT_REFERENCE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(isect_reference STATIC ${ISECT_REFERENCE_SOURCES})
target_include_directories(isect_reference PUBLIC include)
target_link_libraries(isect_reference PUBLIC isect_kernels PkgConfig::GMP PkgConfig::MPFR)
