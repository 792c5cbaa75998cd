# A consumer of an installed meshseq:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build-examples && ./build-examples/quickstart
cmake_minimum_required(VERSION 3.20)
project(meshseq_examples LANGUAGES C)

find_package(meshseq 0.1 CONFIG REQUIRED)

add_executable(quickstart quickstart.c)
set_target_properties(quickstart PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_compile_options(quickstart PRIVATE -Wall -Wextra -Werror -pedantic)
target_link_libraries(quickstart PRIVATE meshseq::meshseq)

# The same program linked statically.
add_executable(quickstart_static quickstart.c)
set_target_properties(quickstart_static PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_link_libraries(quickstart_static PRIVATE meshseq::meshseq_static)
