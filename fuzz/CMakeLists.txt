# libFuzzer targets (clang only): configure a separate build with
#   CXX=clang++ cmake -B build-fuzz -DSINTERDEM_FUZZ=ON -DSINTERDEM_WERROR=OFF
#   cmake --build build-fuzz --target case_parser_fuzz mesh_loader_fuzz mesh_structure_fuzz particle_file_fuzz
#   build-fuzz/fuzz/case_parser_fuzz fuzz/corpus/case -max_total_time=600
# Every library is then built with -fsanitize=fuzzer-no-link,address,undefined.
foreach(target case_parser_fuzz mesh_loader_fuzz mesh_structure_fuzz particle_file_fuzz)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE sinterdem_case sinterdem_mesh)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
