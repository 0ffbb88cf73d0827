# Fails unless README.md quotes the part of examples/stm_program/main.cpp between the markers
# `// README-BEGIN` and `// README-END` verbatim (as a ```cpp block, without the indentation of
# main()'s body). -DSOURCE_DIR=<repository>
file(READ "${SOURCE_DIR}/README.md" readme)
file(READ "${SOURCE_DIR}/examples/stm_program/main.cpp" program)
string(FIND "${program}" "  // README-BEGIN\n" begin)
string(FIND "${program}" "  // README-END\n" end)
if(begin EQUAL -1 OR end EQUAL -1)
  message(FATAL_ERROR "examples/stm_program/main.cpp has no README-BEGIN/END markers")
endif()
math(EXPR begin "${begin} + 18")
math(EXPR length "${end} - ${begin}")
string(SUBSTRING "${program}" ${begin} ${length} quote)
# main()'s body is indented by two spaces; the README shows it flush left.
string(REPLACE "\n  " "\n" quote "\n${quote}")
string(SUBSTRING "${quote}" 1 -1 quote)
string(FIND "${readme}" "```cpp\n${quote}```" found)
if(found EQUAL -1)
  message(FATAL_ERROR "README.md does not quote examples/stm_program/main.cpp (between README-BEGIN and README-END) "
                      "verbatim; update the README:\n${quote}")
endif()
message(STATUS "README quotes examples/stm_program/main.cpp")
