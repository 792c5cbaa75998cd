// Helpers shared by the GoogleTest translation units.
#pragma once

#include <meshseq.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <sys/stat.h>

namespace meshseq_test {

inline bool under_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

// The folder with the shared sequences ($MESHSEQ_DATA_DIR, which ctest sets);
// false with the reason when it has no elastic-cow/ folder.
inline bool data_dir(std::string& dir, std::string& why) {
  const char* env = std::getenv("MESHSEQ_DATA_DIR");
  if (env == nullptr || *env == '\0') {
    why = "MESHSEQ_DATA_DIR is not set";
    return false;
  }
  dir = env;
  struct stat st {};
  if (stat((dir + "/elastic-cow").c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    why = "shared data not found at " + dir + " (set MESHSEQ_DATA_DIR)";
    return false;
  }
  return true;
}

inline std::string frame_path(const std::string& sequence_dir, int k) {
  char name[32];
  std::snprintf(name, sizeof name, "/frame-%03d.obj", k);
  return sequence_dir + name;
}

struct SequenceDeleter {
  void operator()(meshseq_sequence* s) const { meshseq_sequence_free(s); }
};
using Sequence = std::unique_ptr<meshseq_sequence, SequenceDeleter>;

inline std::string last_error() { return meshseq_last_error_message(); }

}  // namespace meshseq_test

// Declares `std::string var` holding the data folder, or skips the test
// (fails it under CI=true, so CI can never pass by skipping).
#define MESHSEQ_REQUIRE_DATA(var)                                       \
  std::string var;                                                      \
  do {                                                                  \
    std::string why_;                                                   \
    if (!meshseq_test::data_dir(var, why_)) {                           \
      if (meshseq_test::under_ci()) {                                   \
        FAIL() << "CI=true but " << why_;                               \
      }                                                                 \
      GTEST_SKIP() << "skipping: " << why_;                             \
    }                                                                   \
  } while (0)
