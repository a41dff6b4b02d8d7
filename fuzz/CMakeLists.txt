# libFuzzer targets (docs/reliability.md). Each links libFuzzer's main; the library code they
# call is instrumented by the top-level AUVTRACK_FUZZ flags. scripts/fuzz.sh builds and runs them.
set(AUVTRACK_FUZZ_TARGETS scenario_fuzz train_config_fuzz cli_args_fuzz)
if(TARGET auvtrack_rl)
  list(APPEND AUVTRACK_FUZZ_TARGETS checkpoint_header_fuzz)
endif()

foreach(name ${AUVTRACK_FUZZ_TARGETS})
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${AUVTRACK_WARNINGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE auvtrack_core)
endforeach()

# The command-line target registers the real commands: every CLI source except main().
file(GLOB AUVTRACK_FUZZ_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cpp)
list(FILTER AUVTRACK_FUZZ_CLI_SOURCES EXCLUDE REGEX "/main\\.cpp$")
target_sources(cli_args_fuzz PRIVATE ${AUVTRACK_FUZZ_CLI_SOURCES})
target_link_libraries(cli_args_fuzz PRIVATE CLI11::CLI11)
if(TARGET auvtrack_rl)
  # LibTorch only where the code under test needs it (train/eval commands, checkpoint files).
  target_link_libraries(cli_args_fuzz PRIVATE auvtrack_rl)
  target_compile_options(cli_args_fuzz PRIVATE -Wno-pedantic)
  target_link_libraries(checkpoint_header_fuzz PRIVATE auvtrack_rl)
  target_compile_options(checkpoint_header_fuzz PRIVATE -Wno-pedantic)
endif()

# Write the seed corpora into a folder: presets as TOML and command lines (no LibTorch needed, so
# the other targets can run before LibTorch code is built), and checkpoint headers.
add_executable(fuzz_make_corpus make_corpus.cpp)
target_compile_options(fuzz_make_corpus PRIVATE ${AUVTRACK_WARNINGS})
target_link_libraries(fuzz_make_corpus PRIVATE auvtrack_core)
if(TARGET auvtrack_rl)
  add_executable(fuzz_make_checkpoint_corpus make_checkpoint_corpus.cpp)
  target_compile_options(fuzz_make_checkpoint_corpus PRIVATE ${AUVTRACK_WARNINGS} -Wno-pedantic)
  target_link_libraries(fuzz_make_checkpoint_corpus PRIVATE auvtrack_rl)
endif()

# The targets of this configuration, one a line, for scripts/fuzz.sh.
string(REPLACE ";" "\n" AUVTRACK_FUZZ_TARGET_LINES "${AUVTRACK_FUZZ_TARGETS}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/targets.txt "${AUVTRACK_FUZZ_TARGET_LINES}\n")
