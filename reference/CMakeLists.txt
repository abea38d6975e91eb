# isect::reference — exact ground truth (GMP rationals, MPFR rounding). Owned by reference/.
add_library(isect_reference STATIC src/reference.cpp)
target_include_directories(isect_reference PUBLIC include)
target_link_libraries(isect_reference PUBLIC isect_kernels PkgConfig::GMP PkgConfig::MPFR)
