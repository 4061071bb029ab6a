cmake_minimum_required(VERSION 3.16)
project(fragmesh VERSION 0.1.0 LANGUAGES C CXX)

# The core and its tests need only a C compiler and GMP; the VTK face is optional.
option(FRAGMESH_WITH_VTK "Build the VTK module, the fragmesh CLI and the Python wrapping" OFF)
option(FRAGMESH_WITH_PARAVIEW "Build against ParaView's VTK and make the ParaView plugin" OFF)
option(FRAGMESH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# The Python wrapping cannot be tested in a sanitized build (python3 itself is not
# instrumented), so CI's sanitized VTK build turns it off.
option(FRAGMESH_PYTHON "Build the Python package `fragmesh` (with the VTK module)" ON)
option(FRAGMESH_TESTS "Build the tests" ON)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

if(FRAGMESH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(Mesher)

if(FRAGMESH_WITH_VTK OR FRAGMESH_WITH_PARAVIEW)
  add_subdirectory(Filter)
endif()

if(FRAGMESH_TESTS)
  enable_testing()
  add_subdirectory(Testing)
endif()
