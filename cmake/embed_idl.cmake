# cmake -DIN=saegt_msgs.idl -DOUT=idl_text.cpp -P embed_idl.cmake: the IDL text as a C++ string
# (the schema that Foxglove clients and MCAP readers decode our CDR with).
file(READ "${IN}" text)
file(WRITE "${OUT}.tmp" "// Generated from ${IN} by cmake/embed_idl.cmake. Do not edit.\n"
     "#include \"idl_text.hpp\"\n"
     "namespace saegt::msg {\n"
     "const char* idl_text() {\n  return R\"saegt_idl(${text})saegt_idl\";\n}\n"
     "}  // namespace saegt::msg\n")
file(RENAME "${OUT}.tmp" "${OUT}")
