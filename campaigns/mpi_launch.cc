// --backend mpi without MPI in rotorsweep: the execv into rotorsweep-mpi.
#include "campaigns/mpi_launch.h"

#include <unistd.h>

#include <fmt/core.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "campaigns/executor.h"

namespace rotorsweep::campaigns {

void ExecMpiLauncher() {
  const std::filesystem::path self = SelfExecutable();
  const std::filesystem::path launcher = self.parent_path() / "rotorsweep-mpi";
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  for (std::size_t begin = 0, end; begin < text.size(); begin = end + 1) {
    end = text.find('\0', begin);
    if (end == std::string::npos) end = text.size();
    args.push_back(text.substr(begin, end - begin));
  }
  if (args.empty()) throw std::runtime_error("--backend mpi: cannot read this process's arguments");
  args[0] = launcher.string();
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(argv[0], argv.data());
  throw std::runtime_error(fmt::format(
      "--backend mpi: cannot start {}: {} (it is built with rotorsweep when Open MPI is installed: "
      "libopenmpi-dev)", launcher.string(), std::strerror(errno)));
}

}  // namespace rotorsweep::campaigns
