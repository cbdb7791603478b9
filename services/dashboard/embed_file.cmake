# cmake -DINPUT=file -DOUTPUT=file.cpp -DSYMBOL=name -P embed_file.cmake
# Writes a C++ file defining `const std::string& nadine::dashboard::SYMBOL()` with INPUT's bytes,
# so the page ships inside the executable (nothing to find at run time, nothing from the internet).
file(READ "${INPUT}" content HEX)
string(LENGTH "${content}" hex_length)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${content}")
math(EXPR length "${hex_length} / 2")
file(WRITE "${OUTPUT}.tmp"
  "// Generated from ${INPUT} by embed_file.cmake; do not edit.\n"
  "#include <string>\n"
  "namespace nadine::dashboard {\n"
  "namespace { const char kBytes[] = {${bytes} 0}; }\n"
  "const std::string& ${SYMBOL}() {\n"
  "  static const std::string text(kBytes, ${length});\n"
  "  return text;\n"
  "}\n"
  "}  // namespace nadine::dashboard\n")
file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
