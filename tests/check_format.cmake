# Fails unless every C++ file git tracks is formatted as the shipped .clang-format says (CI runs
# this through ctest; `clang-format -i FILE` fixes a file). Arguments: SOURCE_DIR, CLANG_FORMAT.
execute_process(COMMAND git -C "${SOURCE_DIR}" ls-files -- "*.cpp" "*.hpp" "*.h" "*.cuh" "*.cu"
                OUTPUT_VARIABLE files RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "git ls-files failed in ${SOURCE_DIR}")
endif()
string(REPLACE "\n" ";" files "${files}")
set(bad "")
foreach(f IN LISTS files)
  execute_process(COMMAND "${CLANG_FORMAT}" --dry-run -Werror --style=file "${SOURCE_DIR}/${f}"
                  RESULT_VARIABLE r OUTPUT_QUIET ERROR_QUIET)
  if(NOT r EQUAL 0)
    list(APPEND bad "${f}")
  endif()
endforeach()
list(LENGTH files count)
if(bad)
  list(JOIN bad "\n  " text)
  message(FATAL_ERROR "these files differ from .clang-format (run clang-format -i on them):\n  ${text}")
endif()
message(STATUS "${count} C++ files match .clang-format")
