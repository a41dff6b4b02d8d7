# libFuzzer targets (docs/reliability.md). Each links libFuzzer's main; the library code they
# call is instrumented by the top-level AUVTRACK_FUZZ flags. scripts/fuzz.sh builds and runs them.
#
# The checkpoint target needs LibTorch compiled by clang. Clang 14 (Debian 12) cannot compile
# LibTorch's headers in C++20 mode against libstdc++ 12 (std::vector's constexpr members meet
# the incomplete c10::IValue: "arithmetic on a pointer to an incomplete type"); C++17 works but
# our code is C++20. So the target is built only on request, with a clang that can.
option(AUVTRACK_FUZZ_TORCH "Also build checkpoint_header_fuzz (LibTorch with clang >= 15)" OFF)
set(AUVTRACK_FUZZ_TARGETS scenario_fuzz train_config_fuzz cli_args_fuzz)
if(AUVTRACK_FUZZ_TORCH AND TARGET auvtrack_rl)
  list(APPEND AUVTRACK_FUZZ_TARGETS checkpoint_header_fuzz)
endif()

foreach(name ${AUVTRACK_FUZZ_TARGETS})
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${AUVTRACK_WARNINGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE auvtrack_core)
endforeach()

# The command-line target registers the real commands: every CLI source except main(). Built
# without LibTorch, `train` and `eval` register the same options (only their callbacks, no-ops
# here, differ).
file(GLOB AUVTRACK_FUZZ_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cpp)
list(FILTER AUVTRACK_FUZZ_CLI_SOURCES EXCLUDE REGEX "/main\\.cpp$")
target_sources(cli_args_fuzz PRIVATE ${AUVTRACK_FUZZ_CLI_SOURCES})
target_link_libraries(cli_args_fuzz PRIVATE CLI11::CLI11)
target_compile_definitions(cli_args_fuzz PRIVATE AUVTRACK_VERSION="${PROJECT_VERSION}")
if(TARGET checkpoint_header_fuzz)
  # LibTorch only where the code under test needs it (checkpoint files).
  target_link_libraries(checkpoint_header_fuzz PRIVATE auvtrack_rl)
  target_compile_options(checkpoint_header_fuzz PRIVATE -Wno-pedantic)
endif()

# Write the seed corpora into a folder: presets as TOML and command lines (no LibTorch needed, so
# the other targets can run before LibTorch code is built), and checkpoint headers.
add_executable(fuzz_make_corpus make_corpus.cpp)
target_compile_options(fuzz_make_corpus PRIVATE ${AUVTRACK_WARNINGS})
target_link_libraries(fuzz_make_corpus PRIVATE auvtrack_core)
if(TARGET checkpoint_header_fuzz)
  add_executable(fuzz_make_checkpoint_corpus make_checkpoint_corpus.cpp)
  target_compile_options(fuzz_make_checkpoint_corpus PRIVATE ${AUVTRACK_WARNINGS} -Wno-pedantic)
  target_link_libraries(fuzz_make_checkpoint_corpus PRIVATE auvtrack_rl)
endif()

# The targets of this configuration, one a line, for scripts/fuzz.sh.
string(REPLACE ";" "\n" AUVTRACK_FUZZ_TARGET_LINES "${AUVTRACK_FUZZ_TARGETS}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/targets.txt "${AUVTRACK_FUZZ_TARGET_LINES}\n")

# The TOML parser (toml++ compiled in) is emitted in the config loaders' objects. There it is
# built as Debian's libtomlplusplus.so is, without toml++'s internal assertions (TOML_ASSERT, on
# whenever NDEBUG is not defined): toml++ 3.3's parse_key() asserts a precondition that its
# parse_table_header() breaks for "[." (upstream marzer/tomlplusplus pull request #301), and a
# known toml++ bug is excluded from UBSan (sanitizers/toml-unicode.ignorelist).
file(GLOB AUVTRACK_FUZZ_TOML_PARSER_SOURCES ${PROJECT_SOURCE_DIR}/src/config/*.cpp)
set_source_files_properties(${AUVTRACK_FUZZ_TOML_PARSER_SOURCES} TARGET_DIRECTORY auvtrack_core
  PROPERTIES COMPILE_OPTIONS
  "-fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/sanitizers/toml-unicode.ignorelist;-DTOML_ASSERT(expr)=((void)0)")
