// Helpers shared by the C++ unit tests. Test-only.
#pragma once

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cstdlib>
#include <initializer_list>
#include <string>

namespace dpsym_test {

// DPSYM_KERNEL set (null: unset) for one scope, the DPS kernel the calls in it run.
struct KernelEnv {
    explicit KernelEnv(const char* value) {
        if (value) setenv("DPSYM_KERNEL", value, 1);
        else unsetenv("DPSYM_KERNEL");
    }
    explicit KernelEnv(const std::string& value) : KernelEnv(value.c_str()) {}
    ~KernelEnv() { unsetenv("DPSYM_KERNEL"); }
    KernelEnv(const KernelEnv&) = delete;
    KernelEnv& operator=(const KernelEnv&) = delete;
};

// Expects f() to throw a cv::Exception whose code is one of `codes` and whose
// message contains every one of `words` (or, with anyWord, at least one: for
// arguments that have several accepted spellings).
template <typename F>
void expectCvError(F&& f, std::initializer_list<int> codes, std::initializer_list<const char*> words,
                   const std::string& what, bool anyWord = false) {
  SCOPED_TRACE(what);
  try {
    f();
    ADD_FAILURE() << what << ": no exception thrown";
  } catch (const cv::Exception& e) {
    bool codeOk = false;
    for (int c : codes) codeOk = codeOk || e.code == c;
    EXPECT_TRUE(codeOk) << what << ": unexpected code " << e.code << " (" << e.err << ")";
    int found = 0;
    for (const char* w : words) {
      const bool has = e.err.find(w) != std::string::npos;
      found += has;
      if (!anyWord) {
        EXPECT_TRUE(has) << what << ": message lacks '" << w << "': '" << e.err << "'";
      }
    }
    if (anyWord) {
      EXPECT_GT(found, 0) << what << ": message names none of the words: '" << e.err << "'";
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": threw a non-cv exception: " << e.what();
  } catch (...) {
    ADD_FAILURE() << what << ": threw an unknown exception";
  }
}

// The same for one code and one word.
template <typename F>
void expectCvError(F&& f, int code, const std::string& fragment) {
  expectCvError(std::forward<F>(f), {code}, {fragment.c_str()}, fragment);
}

// `p` written as the node `name` of an in-memory YAML file.
template <class P>
std::string yamlNode(const char* name, const P& p) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << name << "{";
  p.write(fs);
  fs << "}";
  return fs.releaseAndGetString();
}

}  // namespace dpsym_test
