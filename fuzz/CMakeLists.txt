# libFuzzer harnesses (docs/reliability.md). Configure with clang and CF_BUILD_FUZZERS=ON; scripts/fuzz.sh
# does that in build-fuzz/ with -fsanitize=fuzzer-no-link,address,undefined on every cfgen library.
set(CF_FUZZ_IO fuzz_scene_json fuzz_trajectory_json fuzz_opendrive fuzz_bench2drive_frame fuzz_bench2drive_gzip
  fuzz_commonroad fuzz_map_cache)
set(CF_FUZZ_CORE fuzz_thresholds_json fuzz_tuple_jsonl)
set(CF_FUZZ_OTHER fuzz_sumo_net)
foreach(h ${CF_FUZZ_IO} ${CF_FUZZ_CORE} ${CF_FUZZ_OTHER})
  add_executable(${h} ${h}.cpp)
  target_compile_options(${h} PRIVATE -fsanitize=fuzzer)
  target_link_options(${h} PRIVATE -fsanitize=fuzzer)
endforeach()
foreach(h ${CF_FUZZ_IO})
  target_link_libraries(${h} PRIVATE cf::io)
endforeach()
target_link_libraries(fuzz_bench2drive_gzip PRIVATE ZLIB::ZLIB)
target_link_libraries(fuzz_thresholds_json PRIVATE cf::rules)
target_link_libraries(fuzz_tuple_jsonl PRIVATE cf::core)
# cfgen's own SUMO network reader is private to cf_synth (which links libsumo): compile just that reader in.
target_sources(fuzz_sumo_net PRIVATE ${PROJECT_SOURCE_DIR}/libcf/synth/src/sumo_net.cpp)
target_include_directories(fuzz_sumo_net PRIVATE ${PROJECT_SOURCE_DIR}/libcf/synth/src)
target_link_libraries(fuzz_sumo_net PRIVATE cf::base pugixml::pugixml)
add_custom_target(fuzzers DEPENDS ${CF_FUZZ_IO} ${CF_FUZZ_CORE} ${CF_FUZZ_OTHER})
