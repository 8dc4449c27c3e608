# Writes OUT: a C++ file defining bisnav::http::openApiDocument() with the bytes of IN.
file(READ ${IN} hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
file(WRITE ${OUT} "// Generated from openapi.json by embed_openapi.cmake. Do not edit.\n"
  "#include \"server/http/api_routes.hpp\"\n"
  "namespace bisnav::http {\nnamespace {\nconst unsigned char kDoc[] = {${bytes}};\n}\n"
  "const std::string& openApiDocument() {\n"
  "  static const std::string doc(reinterpret_cast<const char*>(kDoc), sizeof kDoc);\n"
  "  return doc;\n}\n}  // namespace bisnav::http\n")
