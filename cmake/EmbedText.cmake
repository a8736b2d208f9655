# cmake -DINPUT=file -DOUTPUT=file.cpp -DSYMBOL=name -P EmbedText.cmake
# Writes a C++ source defining `extern const char* const mimic::SYMBOL` with INPUT's text.
file(READ "${INPUT}" hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${hex}")
string(REGEX REPLACE "(('\\\\x[0-9a-f][0-9a-f]',){32})" "\\1\n" bytes "${bytes}")
file(WRITE "${OUTPUT}.tmp"
  "// Generated from ${INPUT} by cmake/EmbedText.cmake. Do not edit.\n"
  "namespace mimic {\nstatic const char kData[] = {\n${bytes}'\\0'};\n"
  "extern const char* const ${SYMBOL};\nconst char* const ${SYMBOL} = kData;\n}\n")
file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
