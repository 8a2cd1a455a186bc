// testing::runInProcess: the command line without a process.

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <sstream>

#include "cli/cli.h"
#include "helpers.h"

namespace testing {

RunResult runInProcess(const std::string& args) {
    std::vector<std::string> words = {"texbake"};
    std::istringstream in(args);
    for (std::string w; in >> w;) words.push_back(w);
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);

    static int counter = 0;
    auto dir = std::filesystem::temp_directory_path();
    std::string tag = std::to_string(::getpid()) + "_ip" + std::to_string(counter++);
    auto o = dir / ("tb_out_" + tag), e = dir / ("tb_err_" + tag);
    std::fflush(stdout);
    std::fflush(stderr);
    const int savedOut = ::dup(1), savedErr = ::dup(2);
    const int fo = ::open(o.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int fe = ::open(e.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ::dup2(fo, 1);
    ::dup2(fe, 2);
    int status = texbake::cli::main(int(words.size()), argv.data());
    std::fflush(stdout);
    std::fflush(stderr);
    std::cout.flush();
    std::cerr.flush();
    ::dup2(savedOut, 1);
    ::dup2(savedErr, 2);
    for (int fd : {fo, fe, savedOut, savedErr}) ::close(fd);
    RunResult r{status, slurp(o), slurp(e)};
    std::filesystem::remove(o);
    std::filesystem::remove(e);
    return r;
}

}  // namespace testing
