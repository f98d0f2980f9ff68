cmake_minimum_required(VERSION 3.25)
project(bridgelb VERSION 0.1.0 DESCRIPTION "LCM fracture-plugging simulator (LBM + DEM)" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# The executable lands at build/bridgelb, as the README and the scripts expect.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

option(BRIDGELB_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(BRIDGELB_NATIVE "Tune for the build machine (-march=native)" ON)

find_package(OpenMP REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
# FiltersCore: vtkImplicitPolyDataDistance and the mesh checks of geometry/surface; IOGeometry: STL;
# FiltersSources: the validation's generated sphere and box.
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML FiltersCore FiltersSources IOGeometry)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
# MPI (domain decomposition of the fluid, src/parallel): on by default when found; without it
# the build runs one rank and `mpirun` cannot split a run.
find_package(MPI COMPONENTS CXX)
option(BRIDGELB_MPI "Build with MPI (domain decomposition; needs MPI, e.g. Debian's libopenmpi-dev)" ${MPI_CXX_FOUND})
if(BRIDGELB_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "BRIDGELB_MPI=ON but no MPI C++ library was found: install libopenmpi-dev or configure with -DBRIDGELB_MPI=OFF")
endif()

add_compile_options(-Wall -Wextra)
# vec8 (simd.hpp) is a 64-byte GCC vector: without AVX-512 (the sanitizer build) GCC notes that
# returning one changes the ABI. Every object of the project is built with the same flags, so
# the note says nothing here.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-psabi)
endif()
if(BRIDGELB_NATIVE AND NOT BRIDGELB_SANITIZE)
  add_compile_options(-march=native)
endif()
if(BRIDGELB_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_definitions(BRIDGELB_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Git version, stored in every output file.
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE BRIDGELB_GIT_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT BRIDGELB_GIT_VERSION)
  set(BRIDGELB_GIT_VERSION "unknown")
endif()
configure_file(cmake/version.hpp.in ${CMAKE_BINARY_DIR}/generated/bridgelb/version.hpp @ONLY)

# ---- Modules ---------------------------------------------------------------------------------
# One static library per folder under src/ (bridgelb_<module>), its sources globbed (adding a
# file needs no edit here; re-run cmake). A module sees the headers of itself and of the
# modules it depends on, nothing else: its include path is build/module_include/<module>, which
# holds only bridgelb/<module> (a link to include/bridgelb/<module>), and the include paths of
# its dependencies come with them (PUBLIC). An include of a module above it (or beside it, not
# in DEPS) is a compile error, "No such file or directory" (docs/architecture.md, "Layers";
# ctest layering.upward_include_fails). The graph, bottom up (docs/architecture.md shows it):
set(BRIDGELB_MODULES core config units lbm geometry rheology dem parallel ibm io study unresolved coupling app bench
                     validation)
set(BRIDGELB_DEPS_core)
set(BRIDGELB_DEPS_config core)
set(BRIDGELB_DEPS_units core)
set(BRIDGELB_DEPS_lbm core)
set(BRIDGELB_DEPS_parallel lbm dem)
set(BRIDGELB_DEPS_geometry config lbm)
set(BRIDGELB_DEPS_rheology config lbm)
set(BRIDGELB_DEPS_dem config geometry)
set(BRIDGELB_DEPS_ibm dem lbm)
set(BRIDGELB_DEPS_io dem lbm)
set(BRIDGELB_DEPS_study dem geometry)
set(BRIDGELB_DEPS_unresolved config dem lbm units)
set(BRIDGELB_DEPS_coupling config geometry ibm io parallel rheology units unresolved)
set(BRIDGELB_DEPS_app coupling io study)
set(BRIDGELB_DEPS_bench ibm rheology units unresolved coupling app)
set(BRIDGELB_DEPS_validation app coupling ibm rheology units unresolved geometry)

# The command line (src/app/cli.cpp: run/check/validate/bench) and the entry point are the
# executable's, above validation and bench, whose registries it reads; the rest of app/ is the
# library the validations drive.
set(BRIDGELB_EXE_SOURCES ${CMAKE_SOURCE_DIR}/src/app/main.cpp ${CMAKE_SOURCE_DIR}/src/app/cli.cpp)

foreach(m ${BRIDGELB_MODULES})
  set(inc ${CMAKE_BINARY_DIR}/module_include/${m})
  file(MAKE_DIRECTORY ${inc}/bridgelb)
  if(EXISTS ${CMAKE_SOURCE_DIR}/include/bridgelb/${m} AND NOT EXISTS ${inc}/bridgelb/${m})
    file(CREATE_LINK ${CMAKE_SOURCE_DIR}/include/bridgelb/${m} ${inc}/bridgelb/${m} SYMBOLIC)
  endif()
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${m}/*.cpp)
  list(REMOVE_ITEM srcs ${BRIDGELB_EXE_SOURCES})
  set(deps)
  foreach(d ${BRIDGELB_DEPS_${m}})
    list(APPEND deps bridgelb_${d})
  endforeach()
  if(srcs)
    add_library(bridgelb_${m} STATIC ${srcs})
    target_include_directories(bridgelb_${m} PUBLIC ${inc})
    target_link_libraries(bridgelb_${m} PUBLIC ${deps})
  else()  # header only
    add_library(bridgelb_${m} INTERFACE)
    target_include_directories(bridgelb_${m} INTERFACE ${inc})
    target_link_libraries(bridgelb_${m} INTERFACE ${deps})
  endif()
endforeach()
# The enclosed-fluid sums (src/ibm/coupling.cpp) are made by one lattice in one loop and, on
# ranks, for a grain straddling a cut, from per-cell terms in another: they give the same bits
# only if every operation is rounded as written, so that file is compiled without contracting
# a·b + c into fused multiply-adds (the compiler contracted the two loops differently).
set_source_files_properties(${CMAKE_SOURCE_DIR}/src/ibm/coupling.cpp PROPERTIES COMPILE_OPTIONS
                            -ffp-contract=off)
# Third-party libraries come with core, so every module may use them.
target_link_libraries(bridgelb_core INTERFACE
  OpenMP::OpenMP_CXX Eigen3::Eigen hdf5::hdf5
  VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::FiltersCore VTK::FiltersSources VTK::IOGeometry
  tomlplusplus::tomlplusplus CLI11::CLI11 spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json)
# MPI is parallel/'s alone: its headers carry no MPI type, its sources test BRIDGELB_HAVE_MPI.
if(BRIDGELB_MPI)
  target_link_libraries(bridgelb_parallel PRIVATE MPI::MPI_CXX)
  target_compile_definitions(bridgelb_parallel PRIVATE BRIDGELB_HAVE_MPI=1)
else()
  target_compile_definitions(bridgelb_parallel PRIVATE BRIDGELB_HAVE_MPI=0)
endif()
# The build's git version (bridgelb/version.hpp) is for what writes output files.
target_include_directories(bridgelb_app PRIVATE ${CMAKE_BINARY_DIR}/generated)

# Validation cases, benchmarks, couplers and schema sections register themselves from static
# initialisers; every module library is linked whole-archive (as the one library was before),
# so the linker keeps them and a module may register something without an edit here.
# Top module first, so that each library follows every library that uses it and the link line
# needs none of them twice (a whole archive given twice defines its symbols twice).
set(BRIDGELB_LIBRARIES)
set(modules_top_down ${BRIDGELB_MODULES})
list(REVERSE modules_top_down)
foreach(m ${modules_top_down})
  get_target_property(type bridgelb_${m} TYPE)
  if(type STREQUAL "STATIC_LIBRARY")
    list(APPEND BRIDGELB_LIBRARIES bridgelb_${m})
  endif()
endforeach()
function(bridgelb_link_whole target)
  target_link_libraries(${target} PRIVATE ${BRIDGELB_LIBRARIES})
  list(JOIN BRIDGELB_LIBRARIES "," libs)
  set_property(TARGET ${target} PROPERTY LINK_LIBRARY_OVERRIDE "WHOLE_ARCHIVE,${libs}")
endfunction()

add_executable(bridgelb ${BRIDGELB_EXE_SOURCES})
target_include_directories(bridgelb PRIVATE ${CMAKE_BINARY_DIR}/generated)
bridgelb_link_whole(bridgelb)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
