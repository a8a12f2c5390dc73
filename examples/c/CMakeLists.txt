# The C examples built against an installed omnismc through find_package (capi/install.sh):
#   cmake -S examples/c -B build -DCMAKE_PREFIX_PATH=/usr/local && cmake --build build && ctest --test-dir build
#   -DOMNISMC_SETTINGS_DIR=DIR  compiles firmware_sil against DIR/settings.h (from omnismc export c)
cmake_minimum_required(VERSION 3.16)
project(omnismc_examples LANGUAGES C)

find_package(omnismc 0.1 REQUIRED)
enable_testing()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(OMNISMC_SETTINGS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/exported" CACHE PATH "folder of the exported settings.h")

function(omnismc_example name source library)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror -pedantic)
  # The examples' own maths (fabs, lround, remainder) come from the C library's libm.
  target_link_libraries(${name} PRIVATE ${library} m)
  add_test(NAME ${name} COMMAND ${name})
endfunction()

# The paper's loop on the shared library, and on the static one.
omnismc_example(paper paper.c omnismc::omnismc)
omnismc_example(paper_static paper.c omnismc::static)
# Every preset of the sliding-mode family, in double and float.
omnismc_example(family family.c omnismc::omnismc)
# The exported controller against its scenario's robot (software in the loop).
omnismc_example(firmware_sil firmware_sil.c omnismc::omnismc)
target_include_directories(firmware_sil PRIVATE "${OMNISMC_SETTINGS_DIR}")
# The paper's loop on the lean no_std archive, when installed.
if(TARGET omnismc::firmware)
  omnismc_example(paper_firmware paper.c omnismc::firmware)
endif()
