# cli/embed_samples.cmake -- cmake -DSAMPLES=DIR -DFILES=a,b,... -DOUT=FILE -P this: write
# FILE, a C source holding the text of each samples/ file named (the stages.ini and
# params.ini of every figure), so that `granwave figure` runs without samples/ at hand.
string(REPLACE "," ";" FILES "${FILES}")
set(body "/* generated from samples/ by cli/embed_samples.cmake: do not edit */\n")
string(APPEND body "#include \"figure.h\"\n\n")
set(table "")
set(k 0)
foreach(f IN LISTS FILES)
  file(READ "${SAMPLES}/${f}" hex HEX)
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," hex "${hex}")
  string(APPEND body "static const unsigned char file${k}[] = {${hex}0};\n")
  string(APPEND table "    {\"${f}\", (const char *)file${k}},\n")
  math(EXPR k "${k} + 1")
endforeach()
string(APPEND body "\nconst fig_builtin fig_builtins[] = {\n${table}    {NULL, NULL}};\n")
file(WRITE "${OUT}.tmp" "${body}")
file(RENAME "${OUT}.tmp" "${OUT}")
