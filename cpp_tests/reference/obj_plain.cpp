#include "reference.hpp"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace meshseq_ref {

namespace {

[[noreturn]] void fail(const std::string& path, std::size_t line, const std::string& what) {
  throw std::runtime_error(path + ":" + std::to_string(line) + ": " + what);
}

double parse_double(const std::string& token, const std::string& path, std::size_t line) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(token.c_str(), &end);
  if (end == token.c_str() || *end != '\0' || errno == ERANGE) {
    fail(path, line, "bad coordinate '" + token + "'");
  }
  return value;
}

std::uint32_t parse_index(const std::string& token, std::size_t n_vertices,
                          const std::string& path, std::size_t line) {
  const std::string first = token.substr(0, token.find('/'));
  char* end = nullptr;
  const long value = std::strtol(first.c_str(), &end, 10);
  if (end == first.c_str() || *end != '\0' || value == 0) {
    fail(path, line, "bad face index '" + token + "'");
  }
  const long index = value > 0 ? value - 1 : static_cast<long>(n_vertices) + value;
  if (index < 0 || static_cast<std::size_t>(index) >= n_vertices) {
    fail(path, line, "face index '" + token + "' out of range");
  }
  return static_cast<std::uint32_t>(index);
}

}  // namespace

TriangleMesh read_obj_plain(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error("cannot open " + path);
  }
  TriangleMesh mesh;
  std::string text;
  std::size_t line = 0;
  while (std::getline(in, text)) {
    ++line;
    std::istringstream fields(text);
    std::string tag;
    if (!(fields >> tag) || tag[0] == '#') {
      continue;
    }
    if (tag == "v") {
      std::string x, y, z;
      if (!(fields >> x >> y >> z)) {
        fail(path, line, "a vertex needs 3 coordinates");
      }
      for (const std::string* c : {&x, &y, &z}) {
        mesh.positions.push_back(parse_double(*c, path, line));
      }
    } else if (tag == "f") {
      std::vector<std::uint32_t> face;
      std::string token;
      while (fields >> token) {
        face.push_back(parse_index(token, mesh.n_vertices(), path, line));
      }
      if (face.size() != 3) {
        fail(path, line, "only triangles are supported");
      }
      mesh.triangles.insert(mesh.triangles.end(), face.begin(), face.end());
    }
  }
  return mesh;
}

}  // namespace meshseq_ref
