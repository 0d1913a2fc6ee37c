# A plain C program that closes the loop on the paper's omnidirectional robot with a
# controller exported by `funnelras export` (README.md beside this file).
#   cmake -S examples/deploy -B build-deploy && cmake --build build-deploy && build-deploy/deploy
cmake_minimum_required(VERSION 3.16)
project(funnelras_deploy LANGUAGES C)

set(FUNNELRAS_CONTROLLER_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE PATH
    "the folder of the exported controller.h (default: the one committed beside main.c)")
option(FUNNELRAS_FLOAT32 "build the controller and the simulation in float" OFF)

add_executable(deploy main.c)
target_include_directories(deploy PRIVATE ${FUNNELRAS_CONTROLLER_DIR})
set_target_properties(deploy PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(deploy PRIVATE -Wall -Wextra -Werror -pedantic)
if(FUNNELRAS_FLOAT32)
  target_compile_definitions(deploy PRIVATE FUNNELRAS_FLOAT32)
endif()
find_library(FUNNELRAS_LIBM m)
if(FUNNELRAS_LIBM)
  target_link_libraries(deploy PRIVATE ${FUNNELRAS_LIBM})
endif()
