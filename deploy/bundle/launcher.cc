// bin/chainlab of a bundle (deploy/bundle/README.md): runs the bundle's lib/chainlab with the
// bundle's own loader and libraries, whatever the machine's, so every node runs the same bits.
//
//   BUNDLE/bin/chainlab ARGS...  execs  BUNDLE/lib/ld-linux-x86-64.so.2 --library-path BUNDLE/lib
//                                       --argv0 ARGV0 BUNDLE/lib/chainlab ARGS...
// with CHAINLAB_SELF=BUNDLE/bin/chainlab in the environment, through which chainlab runs itself
// again (common/self_executable.h). --library-path reaches the loader only: the programs chainlab
// starts (python3 for the report) see the machine's own libraries.
//
// Linked statically (it must run where no loader is installed, e.g. a bare root): plain POSIX calls,
// no C++ library beyond what a static link of libc brings.
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

// The name of the loader in lib/: the one the bundle script copied (x86-64 glibc's).
constexpr const char* kLoader = "ld-linux-x86-64.so.2";

int Fail(const std::string& what) {
  std::fprintf(stderr, "chainlab (bundle launcher): %s\n", what.c_str());
  return 127;
}

}  // namespace

int main(int argc, char** argv) {
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) return Fail(std::string("cannot read /proc/self/exe (is /proc mounted?): ") + std::strerror(errno));
  self[n] = '\0';
  std::string root(self);
  for (int up = 0; up < 2; ++up) {  // BUNDLE/bin/chainlab -> BUNDLE
    const std::size_t slash = root.rfind('/');
    if (slash == std::string::npos) return Fail("cannot find the bundle's folder from " + std::string(self));
    root.erase(slash == 0 ? 1 : slash);
  }
  const std::string lib = root + "/lib", loader = lib + "/" + kLoader, program = lib + "/chainlab";
  if (setenv("CHAINLAB_SELF", self, 1) != 0) return Fail(std::string("cannot set CHAINLAB_SELF: ") + std::strerror(errno));
  std::vector<std::string> args = {loader, "--library-path", lib, "--argv0", argc > 0 ? argv[0] : "chainlab", program};
  for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
  std::vector<char*> pointers;
  for (std::string& a : args) pointers.push_back(a.data());
  pointers.push_back(nullptr);
  execv(loader.c_str(), pointers.data());
  return Fail("cannot execute " + loader + ": " + std::strerror(errno));
}
