# A project that generates its dynamics header at build time with
# symdyn_generate() from an installed symdyn (tests/packaging.cmake).
cmake_minimum_required(VERSION 3.20)
project(symdyn_generate_consumer LANGUAGES C)
find_package(symdyn CONFIG REQUIRED)
add_executable(gen main.c)
symdyn_generate(TARGET gen MODEL pendulum.sdm PREFIX robot)
symdyn_generate(TARGET gen MODEL pendulum.sdm PREFIX robotf FLOAT)
